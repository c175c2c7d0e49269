#include "harness/vulkan/vulkan_effect.h"

#include <glm/vec4.hpp>

namespace tsao::harness {

Status VulkanEffect::create(VulkanDevice& device, std::unique_ptr<VulkanEffect>& out, bool fusedBlur, bool fold,
                            bool bentNormals, bool secondLayer) {
  std::unique_ptr<VulkanEffect> e(new VulkanEffect(device));
  e->fold_ = fold;
  vk::ContextCreateInfo info;
  info.instance = device.instance();
  info.physicalDevice = device.physicalDevice();
  info.device = device.device();
  info.queueFamilyIndex = device.queueFamily();
  info.fusedBlur = fusedBlur;
  info.prepareQualityLevels = fold;
  info.bentNormals = bentNormals;
  info.secondLayer = secondLayer;
  if (Status st = vk::createContext(info, &e->ctx_); !st) {
    return st;
  }
  out = std::move(e);
  return {};
}

VulkanEffect::~VulkanEffect() {
  for (DeviceImage* im : {&depth_, &motion_, &mask_, &normals_, &output_, &terms_, &bent_, &second_}) {
    if (im->image) {
      device_.destroyImage(*im);
    }
  }
  vk::destroyContext(ctx_);
}

vk::Context& VulkanEffect::context() { return *ctx_; }

Status VulkanEffect::ensureSize(std::uint32_t w, std::uint32_t h, Resolution resolution, const OutputRect& rect) {
  if (w == w_ && h == h_ && resolution == resolution_ && rect == rect_) {
    return {};
  }
  FrameExtents layout;
  if (Status st = frameExtents(static_cast<int>(w), static_cast<int>(h), rect, resolution, layout); !st) {
    return st;
  }
  for (DeviceImage* im : {&depth_, &motion_, &mask_, &normals_, &output_, &terms_, &bent_, &second_}) {
    if (im->image) {
      device_.destroyImage(*im);
    }
  }
  const VkImageLayout ro = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  const VkImageLayout gen = VK_IMAGE_LAYOUT_GENERAL;
  struct Spec {
    DeviceImage* image;
    VkFormat format;
    VkImageUsageFlags usage;
    VkImageLayout layout;
  };
  const Spec specs[] = {
      {&depth_, VK_FORMAT_R32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT, ro},
      {&second_, VK_FORMAT_R32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT, ro},
      {&motion_, VK_FORMAT_R32G32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT, ro},
      {&mask_, VK_FORMAT_R8_UINT, VK_IMAGE_USAGE_SAMPLED_BIT, ro},
      {&normals_, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT, ro},
      {&output_, VK_FORMAT_R32_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT, gen},
      {&terms_, VK_FORMAT_R16G16B16A16_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT, gen},
      {&bent_, VK_FORMAT_R16G16_SNORM, VK_IMAGE_USAGE_STORAGE_BIT, gen},
  };
  // The debug terms have the pipeline's size, the output and bent normals the output rect's, the
  // inputs the inputs' (tsao/vulkan.h).
  const auto pw = static_cast<std::uint32_t>(layout.pipelineWidth);
  const auto ph = static_cast<std::uint32_t>(layout.pipelineHeight);
  const auto ow = static_cast<std::uint32_t>(layout.outputWidth);
  const auto oh = static_cast<std::uint32_t>(layout.outputHeight);
  for (const Spec& s : specs) {
    const bool pipelineSized = s.image == &terms_;
    const bool outputSized = s.image == &output_ || s.image == &bent_;
    const std::uint32_t iw = pipelineSized ? pw : (outputSized ? ow : w);
    const std::uint32_t ih = pipelineSized ? ph : (outputSized ? oh : h);
    if (Status st = device_.createImage(iw, ih, s.format, s.usage, s.layout, *s.image); !st) {
      return st;
    }
  }
  if (Status st = ctx_->resize(w, h, resolution, rect); !st) {
    return st;
  }
  w_ = w;
  h_ = h;
  resolution_ = resolution;
  rect_ = rect;
  extents_ = layout;
  return {};
}

namespace {

vk::ImageRef ref(const DeviceImage& im) { return {im.view, im.format, im.width, im.height}; }

// A view's pixels row after row: its own memory where it has no stride, else a copy into
// `scratch` without it (a narrower band is a part of the rendered one).
template <class T>
const T* packed(const ImageView<T>& v, std::vector<T>& scratch) {
  if (v.stride == 0 || v.stride == v.width) {
    return v.data;
  }
  scratch.clear();
  scratch.reserve(static_cast<std::size_t>(v.width) * static_cast<std::size_t>(v.height));
  for (int y = 0; y < v.height; ++y) {
    scratch.insert(scratch.end(), &v.at(0, y), &v.at(0, y) + v.width);
  }
  return scratch.data();
}

Image channel(const std::vector<float>& data, int channels, int c, int w, int h) {
  Image im;
  im.resize(w, h);
  for (std::size_t i = 0; i < im.pixels.size(); ++i) {
    im.pixels[i] = data[i * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c)];
  }
  return im;
}

}  // namespace

Status VulkanEffect::render(const Settings& settings, const GBuffer& gb, bool withNormals, bool withMask,
                            VulkanFrameResult& out, bool debugImages, int band, bool withLayer) {
  // The effect's inputs: the guard band's where the G-buffer has one (GBuffer::inputs).
  const CpuFrameInputs in = gb.inputs(withNormals, withMask, band, withLayer);
  const auto w = static_cast<std::uint32_t>(in.depth.width);
  const auto h = static_cast<std::uint32_t>(in.depth.height);
  if (Status st = ensureSize(w, h, settings.resolution, in.output); !st) {
    return st;
  }
  const std::size_t n = static_cast<std::size_t>(w) * h;
  // As an application would: pipelines folded for the settings, built before recording (once
  // per set of code-choosing values; a no-op after).
  if (fold_) {
    if (Status st = ctx_->prepare(settings); !st) {
      return st;
    }
  }
  const VkImageLayout ro = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  const VkImageLayout gen = VK_IMAGE_LAYOUT_GENERAL;
  std::vector<float> floats;
  if (Status st = device_.upload(depth_, packed(in.depth, floats), n * sizeof(float), ro); !st) {
    return st;
  }
  std::vector<glm::vec2> motion;
  if (Status st = device_.upload(motion_, packed(in.motion, motion), n * sizeof(glm::vec2), ro); !st) {
    return st;
  }
  vk::FrameImages images;
  images.depth = ref(depth_);
  images.motion = ref(motion_);
  images.output = ref(output_);
  if (debugImages) {
    images.terms = ref(terms_);
  }
  if (settings.bentNormals) {
    images.bentNormals = ref(bent_);
  }
  if (!in.secondDepth.empty()) {
    if (Status st = device_.upload(second_, packed(in.secondDepth, floats), n * sizeof(float), ro); !st) {
      return st;
    }
    images.secondDepth = ref(second_);
  }
  if (withMask) {
    std::vector<std::uint8_t> maskBytes;
    if (Status st = device_.upload(mask_, packed(in.movingMask, maskBytes), n, ro); !st) {
      return st;
    }
    images.movingMask = ref(mask_);
  }
  if (withNormals) {
    std::vector<glm::vec3> scratch;
    const glm::vec3* given = packed(in.normals, scratch);
    std::vector<glm::vec4> normals(n);
    for (std::size_t i = 0; i < n; ++i) {
      normals[i] = glm::vec4(given[i], 0.0f);
    }
    if (Status st = device_.upload(normals_, normals.data(), n * sizeof(glm::vec4), ro); !st) {
      return st;
    }
    images.normals = ref(normals_);
  }
  Status recorded;
  Status submitted =
      device_.submit([&](VkCommandBuffer cmd) { recorded = ctx_->record(cmd, settings, in.camera, images); });
  if (!recorded) {
    return recorded;
  }
  if (!submitted) {
    return submitted;
  }
  const int iw = output_.width;  // the output rect's size
  const int ih = output_.height;
  std::vector<float> data;
  if (Status st = device_.readback(output_.image, VK_FORMAT_R32_SFLOAT, output_.width, output_.height, gen, data);
      !st) {
    return st;
  }
  out.ao = channel(data, 1, 0, iw, ih);
  if (settings.bentNormals) {
    if (Status st = device_.readback(bent_.image, VK_FORMAT_R16G16_SNORM, bent_.width, bent_.height, gen, data); !st) {
      return st;
    }
    out.bentNormals.resize(iw, ih);
    for (std::size_t i = 0; i < out.bentNormals.pixels.size(); ++i) {
      out.bentNormals.pixels[i] = decodeBentNormal(glm::vec2(data[2 * i], data[2 * i + 1]));
    }
  } else {
    out.bentNormals = {};
  }
  if (!debugImages) {
    out.haveTimes = ctx_->latestTimes(out.times);
    return {};
  }
  if (Status st = readDebugImages(out, settings.temporal); !st) {
    return st;
  }
  out.haveTimes = ctx_->latestTimes(out.times);
  return {};
}

Status VulkanEffect::readDebugImages(VulkanFrameResult& out, bool temporal) {
  const VkImageLayout gen = VK_IMAGE_LAYOUT_GENERAL;
  std::vector<float> data;
  // The debug images have the pipeline's size.
  const std::uint32_t pw = terms_.width;
  const std::uint32_t ph = terms_.height;
  const int piw = static_cast<int>(pw);
  const int pih = static_cast<int>(ph);
  if (Status st = device_.readback(ctx_->rawAoImage(), VK_FORMAT_R16G16B16A16_SFLOAT, pw, ph, gen, data); !st) {
    return st;
  }
  out.accumulationInput = channel(data, 4, 0, piw, pih);
  out.movingTaps = channel(data, 4, 1, piw, pih);
  out.mipLevel = channel(data, 4, 2, piw, pih);
  out.rawAo = channel(data, 4, 3, piw, pih);
  if (Status st = device_.readback(terms_.image, VK_FORMAT_R16G16B16A16_SFLOAT, pw, ph, gen, data); !st) {
    return st;
  }
  out.depthSimilarity = channel(data, 4, 0, piw, pih);
  out.velocitySimilarity = channel(data, 4, 1, piw, pih);
  out.samplesSimilarity = channel(data, 4, 2, piw, pih);
  out.similarity = channel(data, 4, 3, piw, pih);
  out.historyFrames = {};
  if (temporal) {
    if (Status st = device_.readback(ctx_->historyImage(), VK_FORMAT_R16G16B16A16_SFLOAT, pw, ph, gen, data); !st) {
      return st;
    }
    out.historyFrames = channel(data, 4, 2, piw, pih);
  }
  // CSZ level 0 covers the guard band too: the frame's part of it.
  const auto cw = static_cast<std::uint32_t>(extents_.chainWidth);
  const auto ch = static_cast<std::uint32_t>(extents_.chainHeight);
  if (Status st = device_.readback(ctx_->cszImage(), VK_FORMAT_R32_SFLOAT, cw, ch, gen, data); !st) {
    return st;
  }
  out.csz.resize(piw, pih);
  for (int y = 0; y < pih; ++y) {
    for (int x = 0; x < piw; ++x) {
      out.csz.at(x, y) =
          data[static_cast<std::size_t>(y + extents_.chainY) * cw + static_cast<std::size_t>(x + extents_.chainX)];
    }
  }
  return {};
}

}  // namespace tsao::harness
