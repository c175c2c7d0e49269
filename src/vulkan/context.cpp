// tsao::vk::Context: its creation, internal images, resize and release (the per-frame recording
// is context_record.cpp, its pipelines vulkan/pipelines.h). No algorithm code lives here: every
// pass is a shaders/vk/*.comp entry point over shaders/shared/.
#include <fmt/format.h>

#include "vulkan/context_impl.h"

namespace tsao::vk {
namespace detail {

Status ContextImpl::init(const ContextCreateInfo& info) {
  info_ = info;
  if (info.instance == VK_NULL_HANDLE || info.physicalDevice == VK_NULL_HANDLE || info.device == VK_NULL_HANDLE) {
    return Status::error(ErrorCode::InvalidArgument, "createContext: instance, physicalDevice and device are required");
  }
  if (Status st = loadDevice(info); !st) {
    return st;
  }
  return createResources();
}

// The device's functions through the caller's loaders, and what tsao needs of the device.
Status ContextImpl::loadDevice(const ContextCreateInfo& info) {
  PFN_vkGetInstanceProcAddr gipa = info.getInstanceProcAddr ? info.getInstanceProcAddr : vkGetInstanceProcAddr;
  PFN_vkGetDeviceProcAddr gdpa = info.getDeviceProcAddr ? info.getDeviceProcAddr : vkGetDeviceProcAddr;
  auto getProps =
      reinterpret_cast<PFN_vkGetPhysicalDeviceProperties>(gipa(info.instance, "vkGetPhysicalDeviceProperties"));
  auto getMem = reinterpret_cast<PFN_vkGetPhysicalDeviceMemoryProperties>(
      gipa(info.instance, "vkGetPhysicalDeviceMemoryProperties"));
  auto getQueues = reinterpret_cast<PFN_vkGetPhysicalDeviceQueueFamilyProperties>(
      gipa(info.instance, "vkGetPhysicalDeviceQueueFamilyProperties"));
  if (getProps == nullptr || getMem == nullptr || getQueues == nullptr) {
    return Status::error(ErrorCode::Device,
                         "createContext: the instance does not provide the Vulkan 1.0 physical-device functions");
  }
#define TSAO_VK_LOAD(name) fn_.name = reinterpret_cast<PFN_##name>(gdpa(info.device, #name));
  TSAO_VK_DEVICE_FUNCTIONS(TSAO_VK_LOAD)
#undef TSAO_VK_LOAD
#define TSAO_VK_CHECK(name)                                                                                      \
  if (fn_.name == nullptr) {                                                                                     \
    return Status::error(ErrorCode::Device, std::string("createContext: device function " #name " is missing") + \
                                                (std::string_view(#name) == "vkCmdPushDescriptorSetKHR"          \
                                                     ? " (enable the device extension VK_KHR_push_descriptor)"   \
                                                     : ""));                                                     \
  }
  TSAO_VK_DEVICE_FUNCTIONS(TSAO_VK_CHECK)
#undef TSAO_VK_CHECK
  if (info.debugUtils) {
    setName_ = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(gipa(info.instance, "vkSetDebugUtilsObjectNameEXT"));
  }
  VkPhysicalDeviceProperties props{};
  getProps(info.physicalDevice, &props);
  if (VK_API_VERSION_MAJOR(props.apiVersion) == 1 && VK_API_VERSION_MINOR(props.apiVersion) < 2) {
    return Status::error(
        ErrorCode::Device,
        fmt::format("createContext: device '{}' supports Vulkan {}.{}; tsao needs 1.2", props.deviceName,
                    VK_API_VERSION_MAJOR(props.apiVersion), VK_API_VERSION_MINOR(props.apiVersion)));
  }
  // The AO pass counts its taps with subgroupAdd (shaders/vk/ao.comp): desktop GPUs' drivers
  // and lavapipe offer it in compute shaders.
  auto getProps2 =
      reinterpret_cast<PFN_vkGetPhysicalDeviceProperties2>(gipa(info.instance, "vkGetPhysicalDeviceProperties2"));
  if (getProps2 == nullptr) {
    return Status::error(ErrorCode::Device,
                         "createContext: the instance does not provide vkGetPhysicalDeviceProperties2 (Vulkan 1.1)");
  }
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props2.pNext = &subgroup;
  getProps2(info.physicalDevice, &props2);
  constexpr VkSubgroupFeatureFlags kSubgroupOps = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT;
  if ((subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) == 0 ||
      (subgroup.supportedOperations & kSubgroupOps) != kSubgroupOps) {
    return Status::error(ErrorCode::Device,
                         fmt::format("createContext: device '{}' lacks subgroup arithmetic in compute shaders "
                                     "(VK_SUBGROUP_FEATURE_ARITHMETIC_BIT), which tsao's AO pass uses",
                                     props.deviceName));
  }
  timestampPeriodNs_ = props.limits.timestampPeriod;
  std::uint32_t familyCount = 0;
  getQueues(info.physicalDevice, &familyCount, nullptr);
  std::vector<VkQueueFamilyProperties> families(familyCount);
  getQueues(info.physicalDevice, &familyCount, families.data());
  if (info.queueFamilyIndex >= familyCount ||
      (families[info.queueFamilyIndex].queueFlags & VK_QUEUE_COMPUTE_BIT) == 0) {
    return Status::error(ErrorCode::Device,
                         fmt::format("createContext: queue family {} does not support compute", info.queueFamilyIndex));
  }
  timestamps_ = families[info.queueFamilyIndex].timestampValidBits > 0 && timestampPeriodNs_ > 0.0f;
  getMem(info.physicalDevice, &memory_);
  return {};
}

// What lives as long as the context: the sampler, the pipelines, the constants and tap-counter
// buffers, the timestamp queries and the stand-ins for optional inputs.
Status ContextImpl::createResources() {
  VkSamplerCreateInfo sci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sci.magFilter = sci.minFilter = VK_FILTER_NEAREST;
  sci.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  sci.addressModeU = sci.addressModeV = sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sci.maxLod = VK_LOD_CLAMP_NONE;
  if (VkResult r = fn_.vkCreateSampler(dev(), &sci, alloc(), &sampler_); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkError(r, "vkCreateSampler"));
  }
  name(VK_OBJECT_TYPE_SAMPLER, sampler_, "tsao.sampler");

  if (Status st = pipelines_.create(
          fn_, dev(), alloc(),
          [this](VkObjectType type, std::uint64_t handle, const std::string& label) { name(type, handle, label); });
      !st) {
    return st;
  }

  if (info_.prepareQualityLevels) {
    for (Quality q : {Quality::Low, Quality::Medium, Quality::High, Quality::Ultra}) {
      if (Status st = prepare(qualitySettings(q)); !st) {
        return st;
      }
    }
  }

  if (Status st = makeBuffer(kConstantsBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                             false, constants_, "tsao.constants");
      !st) {
    return st;
  }
  if (Status st = makeBuffer(kFramesInFlight * kTapSlotBytes,
                             VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, taps_,
                             "tsao.tap_counter");
      !st) {
    return st;
  }
  if (timestamps_) {
    VkQueryPoolCreateInfo q{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    q.queryType = VK_QUERY_TYPE_TIMESTAMP;
    q.queryCount = kFramesInFlight * kTimestampsPerFrame;
    if (VkResult r = fn_.vkCreateQueryPool(dev(), &q, alloc(), &queries_); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, vkError(r, "vkCreateQueryPool"));
    }
    name(VK_OBJECT_TYPE_QUERY_POOL, queries_, "tsao.timestamps");
  }
  // 1x1 stand-ins for optional inputs the frame does not give.
  if (Status st = makeImage(1, 1, VK_FORMAT_R8_UINT, VK_IMAGE_USAGE_SAMPLED_BIT, dummyMask_, "tsao.dummy_mask"); !st) {
    return st;
  }
  if (Status st = makeImage(1, 1, VK_FORMAT_R16G16B16A16_SFLOAT,
                            VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT, dummyColor_, "tsao.dummy_rgba");
      !st) {
    return st;
  }
  if (Status st = makeImage(1, 1, VK_FORMAT_R32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT,
                            dummyR32_, "tsao.dummy_r32f");
      !st) {
    return st;
  }
  return {};
}

Status ContextImpl::resize(std::uint32_t w, std::uint32_t h, Resolution resolution, const OutputRect& output) {
  if (w == 0 || h == 0 || w > 16384 || h > 16384) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("resize: {}x{} is not a valid frame size (1 to 16384 on each side)", w, h));
  }
  if (resolution != Resolution::Full && resolution != Resolution::Half) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("resize: resolution {} is not full (0) or half (1)",
                                                                 static_cast<int>(resolution)));
  }
  FrameLayout layout;
  if (Status st = frameLayout(static_cast<int>(w), static_cast<int>(h), output, resolution, layout); !st) {
    return st.within("resize");
  }
  releaseFrameImages();
  width_ = w;
  height_ = h;
  layout_ = layout;
  resolution_ = resolution;
  const bool half = resolution == Resolution::Half;
  pw_ = static_cast<std::uint32_t>(layout.width);
  ph_ = static_cast<std::uint32_t>(layout.height);
  cw_ = static_cast<std::uint32_t>(layout.chainWidth());
  ch_ = static_cast<std::uint32_t>(layout.chainHeight());
  glm::ivec2 origins[shader::TSAO_MAX_MIP_LEVELS];
  const glm::ivec2 atlas = atlasLayout(static_cast<int>(cw_), static_cast<int>(ch_), origins);
  // TRANSFER_SRC: the raw AO and CSZ can be read back for tests and debugging (rawAoImage()).
  const VkImageUsageFlags su =
      VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  for (int i = 0; i < 2; ++i) {
    if (Status st = makeImage(static_cast<std::uint32_t>(atlas.x), static_cast<std::uint32_t>(atlas.y),
                              VK_FORMAT_R32_SFLOAT, su, csz_[i], fmt::format("tsao.csz_atlas[{}]", i));
        !st) {
      return st;
    }
    if (Status st =
            makeImage(pw_, ph_, VK_FORMAT_R16G16B16A16_SFLOAT, su, history_[i], fmt::format("tsao.history[{}]", i));
        !st) {
      return st;
    }
  }
  if (Status st = makeImage(pw_, ph_, VK_FORMAT_R16G16B16A16_SFLOAT, su, rawAo_, "tsao.raw_ao"); !st) {
    return st;
  }
  if (Status st = makeImage(pw_, ph_, VK_FORMAT_R16_SFLOAT, su, blurTmp_, "tsao.blur_tmp"); !st) {
    return st;
  }
  if (half) {
    // The downsampled inputs the passes read instead of the caller's, and the AO before the upsample.
    const struct {
      Image* image;
      VkFormat format;
      const char* label;
      bool chain;  // covers the half frame's guard band too
    } halfImages[] = {{&halfDepth_, VK_FORMAT_R32_SFLOAT, "tsao.half_depth", true},
                      {&halfMotion_, VK_FORMAT_R32G32_SFLOAT, "tsao.half_motion", true},
                      {&halfMask_, VK_FORMAT_R8_UINT, "tsao.half_mask", true},
                      {&halfNormals_, VK_FORMAT_R16G16B16A16_SFLOAT, "tsao.half_normals", true},
                      {&halfAo_, VK_FORMAT_R16_SFLOAT, "tsao.half_ao", false}};
    for (const auto& hi : halfImages) {
      if (Status st = makeImage(hi.chain ? cw_ : pw_, hi.chain ? ch_ : ph_, hi.format, su, *hi.image, hi.label); !st) {
        return st;
      }
    }
  }
  if (info_.bentNormals) {
    // This frame's moments (with the AO's history weight) and the two histories (bent.comp).
    for (auto [image, label] : {std::pair{&bentRaw_, "tsao.bent_raw"},
                                {&bentHistory_[0], "tsao.bent_history[0]"},
                                {&bentHistory_[1], "tsao.bent_history[1]"}}) {
      if (Status st = makeImage(pw_, ph_, VK_FORMAT_R16G16B16A16_SFLOAT, su, *image, label); !st) {
        return st;
      }
    }
  }
  if (info_.secondLayer) {
    // The second depth layer's chain (chain.comp), and at half resolution its half.
    if (Status st = makeImage(static_cast<std::uint32_t>(atlas.x), static_cast<std::uint32_t>(atlas.y),
                              VK_FORMAT_R32_SFLOAT, su, layer_, "tsao.layer_atlas");
        !st) {
      return st;
    }
    if (half) {
      if (Status st = makeImage(cw_, ch_, VK_FORMAT_R32_SFLOAT, su, halfSecond_, "tsao.half_second"); !st) {
        return st;
      }
    }
  }
  needsInit_ = true;
  haveHistory_ = false;
  return {};
}

Status ContextImpl::prepare(const Settings& settings) {
  FoldedCode code;
  if (Status st = foldedCodeFor(settings, code); !st) {
    return st;  // the settings' own message, as record() gives it
  }
  return pipelines_.prepare(code);
}

bool ContextImpl::latestTimes(GpuFrameTimes& out) {
  collectTimes();
  if (!haveTimes_) {
    return false;
  }
  out = latest_;
  return true;
}

std::uint64_t ContextImpl::deviceMemoryBytes() const {
  std::uint64_t total = constants_.bytes + taps_.bytes;
  for (const Image* im : allImages_) {
    total += im->bytes;
  }
  return total;
}

int ContextImpl::memoryType(std::uint32_t bits, VkMemoryPropertyFlags want) const {
  for (std::uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
    if ((bits & (1u << i)) != 0 && (memory_.memoryTypes[i].propertyFlags & want) == want) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

Status ContextImpl::makeImage(std::uint32_t w, std::uint32_t h, VkFormat format, VkImageUsageFlags usage, Image& out,
                              const std::string& label) {
  VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ci.imageType = VK_IMAGE_TYPE_2D;
  ci.format = format;
  ci.extent = {w, h, 1};
  ci.mipLevels = 1;
  ci.arrayLayers = 1;
  ci.samples = VK_SAMPLE_COUNT_1_BIT;
  ci.tiling = VK_IMAGE_TILING_OPTIMAL;
  ci.usage = usage;
  ci.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  if (VkResult r = fn_.vkCreateImage(dev(), &ci, alloc(), &out.image); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkError(r, "vkCreateImage " + label));
  }
  VkMemoryRequirements req;
  fn_.vkGetImageMemoryRequirements(dev(), out.image, &req);
  int type = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  if (type < 0) {
    return Status::error(ErrorCode::Device, "no device-local memory type for " + label);
  }
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = static_cast<std::uint32_t>(type);
  if (VkResult r = fn_.vkAllocateMemory(dev(), &ai, alloc(), &out.memory); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkError(r, "vkAllocateMemory " + label));
  }
  out.bytes = req.size;
  if (VkResult r = fn_.vkBindImageMemory(dev(), out.image, out.memory, 0); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkError(r, "vkBindImageMemory " + label));
  }
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = out.image;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vi.format = format;
  vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  if (VkResult r = fn_.vkCreateImageView(dev(), &vi, alloc(), &out.view); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkError(r, "vkCreateImageView " + label));
  }
  name(VK_OBJECT_TYPE_IMAGE, out.image, label);
  name(VK_OBJECT_TYPE_IMAGE_VIEW, out.view, label);
  allImages_.push_back(&out);
  return {};
}

Status ContextImpl::makeBuffer(VkDeviceSize size, VkBufferUsageFlags usage, bool hostVisible, Buffer& out,
                               const std::string& label) {
  VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  ci.size = size;
  ci.usage = usage;
  if (VkResult r = fn_.vkCreateBuffer(dev(), &ci, alloc(), &out.buffer); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkError(r, "vkCreateBuffer " + label));
  }
  VkMemoryRequirements req;
  fn_.vkGetBufferMemoryRequirements(dev(), out.buffer, &req);
  VkMemoryPropertyFlags want = hostVisible ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                           : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
  int type = memoryType(req.memoryTypeBits, want);
  if (type < 0) {
    return Status::error(ErrorCode::Device, "no suitable memory type for " + label);
  }
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = static_cast<std::uint32_t>(type);
  if (VkResult r = fn_.vkAllocateMemory(dev(), &ai, alloc(), &out.memory); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkError(r, "vkAllocateMemory " + label));
  }
  out.bytes = req.size;
  if (VkResult r = fn_.vkBindBufferMemory(dev(), out.buffer, out.memory, 0); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkError(r, "vkBindBufferMemory " + label));
  }
  if (hostVisible) {
    if (VkResult r = fn_.vkMapMemory(dev(), out.memory, 0, VK_WHOLE_SIZE, 0, &out.mapped); r != VK_SUCCESS) {
      out.mapped = nullptr;
      return Status::error(ErrorCode::Device, vkError(r, "vkMapMemory " + label));
    }
    std::memset(out.mapped, 0, static_cast<std::size_t>(size));
  }
  name(VK_OBJECT_TYPE_BUFFER, out.buffer, label);
  return {};
}

void ContextImpl::destroyImage(Image& im) {
  if (im.view) fn_.vkDestroyImageView(dev(), im.view, alloc());
  if (im.image) fn_.vkDestroyImage(dev(), im.image, alloc());
  if (im.memory) fn_.vkFreeMemory(dev(), im.memory, alloc());
  im = Image{};
}

void ContextImpl::releaseFrameImages() {
  for (Image* im :
       {&csz_[0], &csz_[1], &history_[0], &history_[1], &rawAo_, &blurTmp_, &halfDepth_, &halfMotion_, &halfMask_,
        &halfNormals_, &halfAo_, &bentRaw_, &bentHistory_[0], &bentHistory_[1], &layer_, &halfSecond_}) {
    if (im->image != VK_NULL_HANDLE) {
      std::erase(allImages_, im);
      destroyImage(*im);
    }
  }
  width_ = height_ = pw_ = ph_ = cw_ = ch_ = 0;
  layout_ = {};
}

void ContextImpl::release() {
  if (fn_.vkDestroyImage == nullptr) {
    return;
  }
  releaseFrameImages();
  destroyImage(dummyMask_);
  destroyImage(dummyColor_);
  destroyImage(dummyR32_);
  for (Buffer* b : {&constants_, &taps_}) {
    if (b->buffer) fn_.vkDestroyBuffer(dev(), b->buffer, alloc());
    if (b->memory) fn_.vkFreeMemory(dev(), b->memory, alloc());
  }
  pipelines_.destroy();
  if (queries_) fn_.vkDestroyQueryPool(dev(), queries_, alloc());
  if (sampler_) fn_.vkDestroySampler(dev(), sampler_, alloc());
}

}  // namespace detail

Status createContext(const ContextCreateInfo& info, Context** out) {
  if (out == nullptr) {
    return Status::error(ErrorCode::InvalidArgument, "createContext: out is null");
  }
  *out = nullptr;
  auto ctx = std::make_unique<detail::ContextImpl>();
  if (Status st = ctx->init(info); !st) {
    return st;
  }
  *out = ctx.release();
  return {};
}

void destroyContext(Context* context) { delete context; }

}  // namespace tsao::vk
