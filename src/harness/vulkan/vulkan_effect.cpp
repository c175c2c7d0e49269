#include "harness/vulkan/vulkan_effect.h"

#include <glm/vec4.hpp>

namespace tsao::harness {

Status VulkanEffect::create(VulkanDevice& device, std::unique_ptr<VulkanEffect>& out, bool fusedBlur, bool fold,
                            bool bentNormals) {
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
  if (Status st = vk::createContext(info, &e->ctx_); !st) {
    return st;
  }
  out = std::move(e);
  return {};
}

VulkanEffect::~VulkanEffect() {
  for (DeviceImage* im : {&depth_, &motion_, &mask_, &normals_, &output_, &terms_, &bent_}) {
    if (im->image) {
      device_.destroyImage(*im);
    }
  }
  vk::destroyContext(ctx_);
}

vk::Context& VulkanEffect::context() { return *ctx_; }

Status VulkanEffect::ensureSize(std::uint32_t w, std::uint32_t h, Resolution resolution) {
  if (w == w_ && h == h_ && resolution == resolution_) {
    return {};
  }
  for (DeviceImage* im : {&depth_, &motion_, &mask_, &normals_, &output_, &terms_, &bent_}) {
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
      {&motion_, VK_FORMAT_R32G32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT, ro},
      {&mask_, VK_FORMAT_R8_UINT, VK_IMAGE_USAGE_SAMPLED_BIT, ro},
      {&normals_, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT, ro},
      {&output_, VK_FORMAT_R32_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT, gen},
      {&terms_, VK_FORMAT_R16G16B16A16_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT, gen},
      {&bent_, VK_FORMAT_R16G16_SNORM, VK_IMAGE_USAGE_STORAGE_BIT, gen},
  };
  // The debug terms have the pipeline's size (tsao/vulkan.h).
  const bool half = resolution == Resolution::Half;
  const auto pw = half ? static_cast<std::uint32_t>((w + 1) / 2) : w;
  const auto ph = half ? static_cast<std::uint32_t>((h + 1) / 2) : h;
  for (const Spec& s : specs) {
    const bool pipelineSized = s.image == &terms_;
    if (Status st =
            device_.createImage(pipelineSized ? pw : w, pipelineSized ? ph : h, s.format, s.usage, s.layout, *s.image);
        !st) {
      return st;
    }
  }
  if (Status st = ctx_->resize(w, h, resolution); !st) {
    return st;
  }
  w_ = w;
  h_ = h;
  resolution_ = resolution;
  return {};
}

namespace {

vk::ImageRef ref(const DeviceImage& im) { return {im.view, im.format, im.width, im.height}; }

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
                            VulkanFrameResult& out, bool debugImages) {
  const auto w = static_cast<std::uint32_t>(gb.width);
  const auto h = static_cast<std::uint32_t>(gb.height);
  if (Status st = ensureSize(w, h, settings.resolution); !st) {
    return st;
  }
  // As an application would: pipelines folded for the settings, built before recording (once
  // per set of code-choosing values; a no-op after).
  if (fold_) {
    if (Status st = ctx_->prepare(settings); !st) {
      return st;
    }
  }
  const VkImageLayout ro = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  const VkImageLayout gen = VK_IMAGE_LAYOUT_GENERAL;
  if (Status st = device_.upload(depth_, gb.depth.data(), gb.depth.size() * sizeof(float), ro); !st) {
    return st;
  }
  if (Status st = device_.upload(motion_, gb.motion.data(), gb.motion.size() * sizeof(glm::vec2), ro); !st) {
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
  if (withMask) {
    if (Status st = device_.upload(mask_, gb.moving.data(), gb.moving.size(), ro); !st) {
      return st;
    }
    images.movingMask = ref(mask_);
  }
  if (withNormals) {
    std::vector<glm::vec4> n(gb.normals.size());
    for (std::size_t i = 0; i < n.size(); ++i) {
      n[i] = glm::vec4(gb.normals[i], 0.0f);
    }
    if (Status st = device_.upload(normals_, n.data(), n.size() * sizeof(glm::vec4), ro); !st) {
      return st;
    }
    images.normals = ref(normals_);
  }
  Status recorded;
  Status submitted =
      device_.submit([&](VkCommandBuffer cmd) { recorded = ctx_->record(cmd, settings, gb.camera, images); });
  if (!recorded) {
    return recorded;
  }
  if (!submitted) {
    return submitted;
  }
  const int iw = gb.width;
  const int ih = gb.height;
  std::vector<float> data;
  if (Status st = device_.readback(output_.image, VK_FORMAT_R32_SFLOAT, w, h, gen, data); !st) {
    return st;
  }
  out.ao = channel(data, 1, 0, iw, ih);
  if (settings.bentNormals) {
    if (Status st = device_.readback(bent_.image, VK_FORMAT_R16G16_SNORM, w, h, gen, data); !st) {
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
  if (Status st = device_.readback(ctx_->cszImage(), VK_FORMAT_R32_SFLOAT, pw, ph, gen, data); !st) {
    return st;
  }
  out.csz = channel(data, 1, 0, piw, pih);
  out.haveTimes = ctx_->latestTimes(out.times);
  return {};
}

}  // namespace tsao::harness
