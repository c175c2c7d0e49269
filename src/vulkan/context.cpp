// tsao::vk::Context: internal images and the per-frame recording (its pipelines are
// vulkan/pipelines.h). No algorithm code lives here: every pass is a shaders/vk/*.comp entry
// point over shaders/shared/.
#include <array>
#include <cstring>
#include <vector>

#include <fmt/format.h>

#include "core/frame_constants.h"
#include "shared/dispatch.h"
#include "shared/noise.h"
#include "shared/resolution.h"
#include "tsao/vulkan.h"
#include "vulkan/device_fns.h"
#include "vulkan/pipelines.h"
#include "vulkan/shaders.h"

namespace tsao::vk {
namespace {

constexpr std::uint32_t kFramesInFlight = 4;  // timestamp and tap-counter slots
// The constants buffer: this frame's TsaoConstants, then the blue-noise table (shaders/vk/frame.glsl).
constexpr std::uint32_t kNoiseBytes =
    shader::TSAO_BLUE_NOISE_SIZE * shader::TSAO_BLUE_NOISE_SIZE * shader::TSAO_BLUE_NOISE_SLICES;
constexpr VkDeviceSize kConstantsBytes = sizeof(TsaoConstants) + kNoiseBytes;
static_assert(sizeof(TsaoConstants) % 4 == 0 && kNoiseBytes <= 65536, "vkCmdUpdateBuffer limits");
// Timestamps of a frame: the start, then the end of each pass (at full resolution the
// downsample's and the upsample's stamps follow the ones before them at once).
enum Stamp : std::uint32_t { kStart, kDownsampled, kCsz, kMips, kAo, kTemporal, kBlurred, kUpsampled };
constexpr std::uint32_t kTimestampsPerFrame = 8;
constexpr auto kGroup = static_cast<std::uint32_t>(shader::TSAO_GROUP_SIZE);  // shaders/shared/dispatch.h
constexpr std::int32_t kMaxFusedApron = shader::TSAO_APRON_MAX;

struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize bytes = 0;             // the allocation's size
  VkImageView view = VK_NULL_HANDLE;  // one level: the CSZ mips share an atlas (docs/VULKAN.md)
};

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize bytes = 0;  // the allocation's size
  void* mapped = nullptr;
};

bool oneOf(VkFormat f, std::initializer_list<VkFormat> list) {
  for (VkFormat g : list) {
    if (f == g) {
      return true;
    }
  }
  return false;
}

// One descriptor of a dispatch (ContextImpl::dispatch).
struct Resource {
  VkDescriptorType type;
  VkDescriptorImageInfo image{};
  VkDescriptorBufferInfo buffer{};
};

// What the CSZ, AO and temporal passes read: the caller's images, or the downsampled ones.
struct Inputs {
  Resource depth, motion, mask, normals;
};

class ContextImpl final : public Context {
 public:
  ~ContextImpl() override { release(); }

  Status init(const ContextCreateInfo& info) {
    info_ = info;
    if (info.instance == VK_NULL_HANDLE || info.physicalDevice == VK_NULL_HANDLE || info.device == VK_NULL_HANDLE) {
      return Status::error(ErrorCode::InvalidArgument,
                           "createContext: instance, physicalDevice and device are required");
    }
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
      setName_ =
          reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(gipa(info.instance, "vkSetDebugUtilsObjectNameEXT"));
    }
    VkPhysicalDeviceProperties props{};
    getProps(info.physicalDevice, &props);
    if (VK_API_VERSION_MAJOR(props.apiVersion) == 1 && VK_API_VERSION_MINOR(props.apiVersion) < 2) {
      return Status::error(
          ErrorCode::Device,
          fmt::format("createContext: device '{}' supports Vulkan {}.{}; tsao needs 1.2", props.deviceName,
                      VK_API_VERSION_MAJOR(props.apiVersion), VK_API_VERSION_MINOR(props.apiVersion)));
    }
    timestampPeriodNs_ = props.limits.timestampPeriod;
    std::uint32_t familyCount = 0;
    getQueues(info.physicalDevice, &familyCount, nullptr);
    std::vector<VkQueueFamilyProperties> families(familyCount);
    getQueues(info.physicalDevice, &familyCount, families.data());
    if (info.queueFamilyIndex >= familyCount ||
        (families[info.queueFamilyIndex].queueFlags & VK_QUEUE_COMPUTE_BIT) == 0) {
      return Status::error(ErrorCode::Device, fmt::format("createContext: queue family {} does not support compute",
                                                          info.queueFamilyIndex));
    }
    timestamps_ = families[info.queueFamilyIndex].timestampValidBits > 0 && timestampPeriodNs_ > 0.0f;
    getMem(info.physicalDevice, &memory_);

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

    if (info.prepareQualityLevels) {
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
    if (Status st = makeBuffer(kFramesInFlight * sizeof(std::uint32_t),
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
    if (Status st = makeImage(1, 1, VK_FORMAT_R8_UINT, VK_IMAGE_USAGE_SAMPLED_BIT, dummyMask_, "tsao.dummy_mask");
        !st) {
      return st;
    }
    if (Status st = makeImage(1, 1, VK_FORMAT_R16G16B16A16_SFLOAT,
                              VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT, dummyColor_, "tsao.dummy_rgba");
        !st) {
      return st;
    }
    return {};
  }

  Status resize(std::uint32_t w, std::uint32_t h, Resolution resolution) override {
    if (w == 0 || h == 0 || w > 16384 || h > 16384) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("resize: {}x{} is not a valid frame size (1 to 16384 on each side)", w, h));
    }
    if (resolution != Resolution::Full && resolution != Resolution::Half) {
      return Status::error(ErrorCode::InvalidArgument, fmt::format("resize: resolution {} is not full (0) or half (1)",
                                                                   static_cast<int>(resolution)));
    }
    releaseFrameImages();
    width_ = w;
    height_ = h;
    resolution_ = resolution;
    const bool half = resolution == Resolution::Half;
    pw_ = half ? static_cast<std::uint32_t>(halfExtent(static_cast<int>(w))) : w;
    ph_ = half ? static_cast<std::uint32_t>(halfExtent(static_cast<int>(h))) : h;
    glm::ivec2 origins[shader::TSAO_MAX_MIP_LEVELS];
    const glm::ivec2 atlas = atlasLayout(static_cast<int>(pw_), static_cast<int>(ph_), origins);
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
      } halfImages[] = {{&halfDepth_, VK_FORMAT_R32_SFLOAT, "tsao.half_depth"},
                        {&halfMotion_, VK_FORMAT_R32G32_SFLOAT, "tsao.half_motion"},
                        {&halfMask_, VK_FORMAT_R8_UINT, "tsao.half_mask"},
                        {&halfNormals_, VK_FORMAT_R16G16B16A16_SFLOAT, "tsao.half_normals"},
                        {&halfAo_, VK_FORMAT_R16_SFLOAT, "tsao.half_ao"}};
      for (const auto& hi : halfImages) {
        if (Status st = makeImage(pw_, ph_, hi.format, su, *hi.image, hi.label); !st) {
          return st;
        }
      }
    }
    needsInit_ = true;
    haveHistory_ = false;
    return {};
  }

  Status record(VkCommandBuffer cmd, const Settings& settings, const FrameCamera& camera,
                const FrameImages& images) override {
    if (cmd == VK_NULL_HANDLE) {
      return Status::error(ErrorCode::InvalidArgument, "record: the command buffer is null");
    }
    if (width_ == 0) {
      return Status::error(ErrorCode::InvalidArgument, "record: call resize() before the first frame");
    }
    if (Status st = checkImages(images); !st) {
      return st;
    }
    if (settings.resolution != resolution_) {
      return Status::error(
          ErrorCode::InvalidInput,
          fmt::format(
              "record: setting 'resolution' = {} but the context was resized for {}: call resize(width, height, "
              "Resolution::{}) first (it reallocates the internal images; record never allocates)",
              getSetting(settings, "resolution"), resolution_ == Resolution::Half ? "half" : "full",
              settings.resolution == Resolution::Half ? "Half" : "Full"));
    }
    if (settings.blurHistory) {
      return Status::error(ErrorCode::InvalidInput,
                           "setting 'blurHistory' = true is not supported by the Vulkan backend "
                           "(measured worse, docs/DECISIONS.md); use false");
    }
    if (haveHistory_ && !camera.resetHistory && camera.frameIndex != lastFrameIndex_ + 1) {
      return Status::error(
          ErrorCode::InvalidInput,
          fmt::format(
              "frame index {} follows {}: it must grow by exactly one per frame (set resetHistory to start over)",
              camera.frameIndex, lastFrameIndex_));
    }
    const bool half = resolution_ == Resolution::Half;
    FrameShape shape;
    shape.width = static_cast<int>(pw_);
    shape.height = static_cast<int>(ph_);
    shape.normalsGiven = images.normals.view != VK_NULL_HANDLE;
    shape.maskGiven = images.movingMask.view != VK_NULL_HANDLE;
    shape.historyValid = haveHistory_ && !camera.resetHistory;
    if (half) {
      shape.fullWidth = static_cast<int>(width_);
      shape.fullHeight = static_cast<int>(height_);
    }
    TsaoConstants k{};
    if (Status st = deriveConstants(
            settings, half ? halfResolutionCamera(camera, static_cast<int>(width_), static_cast<int>(height_)) : camera,
            shape, k);
        !st) {
      return st;
    }
    const int variant = pipelines_.find(foldedCode(k));
    collectTimes();
    const std::uint32_t slot = static_cast<std::uint32_t>(recorded_ % kFramesInFlight);
    slotFrame_[slot] = camera.frameIndex;
    slotSequence_[slot] = recorded_;
    slotPending_[slot] = true;
    const int cur = static_cast<int>(recorded_ % 2);  // this frame's CSZ and history; 1 - cur: the last's

    if (needsInit_) {
      initLayouts(cmd);
      needsInit_ = false;
    }
    if (queries_ != VK_NULL_HANDLE) {
      fn_.vkCmdResetQueryPool(cmd, queries_, slot * kTimestampsPerFrame, kTimestampsPerFrame);
    }
    // Everything earlier (the caller's writes to the inputs, our previous frame) before we start.
    memoryBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_WRITE_BIT | VK_ACCESS_MEMORY_READ_BIT,
                  VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                  VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    fn_.vkCmdUpdateBuffer(cmd, constants_.buffer, 0, sizeof k, &k);
    if (!noiseUploaded_) {  // once: the table never changes
      fn_.vkCmdUpdateBuffer(cmd, constants_.buffer, sizeof(TsaoConstants), kNoiseBytes, shader::tsao_blueNoiseTable);
      noiseUploaded_ = true;
    }
    fn_.vkCmdFillBuffer(cmd, taps_.buffer, slot * sizeof(std::uint32_t), sizeof(std::uint32_t), 0);
    memoryBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    stamp(cmd, slot, kStart);

    const VkImageLayout ro = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    const VkImageLayout gen = VK_IMAGE_LAYOUT_GENERAL;
    const Resource depth =
        sampled(images.depth.view, images.depth.layout != VK_IMAGE_LAYOUT_UNDEFINED ? images.depth.layout : ro);
    const Resource motion = sampled(images.motion.view, ro);
    const Resource mask =
        sampled(images.movingMask.view ? images.movingMask.view : dummyMask_.view, images.movingMask.view ? ro : gen);
    const Resource normals =
        sampled(images.normals.view ? images.normals.view : dummyColor_.view, images.normals.view ? ro : gen);
    // 0. At half resolution, the inputs' kept children (downsample.comp): what the passes read.
    Inputs in{depth, motion, mask, normals};
    if (half) {
      dispatch(cmd, pipelines_.generic(Shader::Downsample), pw_, ph_,
               {depth, motion, mask, normals, storage(halfDepth_.view), storage(halfMotion_.view),
                storage(halfMask_.view), storage(halfNormals_.view)},
               nullptr, 0);
      computeBarrier(cmd);
      in = {sampled(halfDepth_.view, gen), sampled(halfMotion_.view, gen), sampled(halfMask_.view, gen),
            sampled(halfNormals_.view, gen)};
    }
    stamp(cmd, slot, kDownsampled);
    // 1. CSZ.
    dispatch(cmd, pipelines_.generic(Shader::Csz), pw_, ph_, {in.depth, in.motion, in.mask, storage(csz_[cur].view)},
             nullptr, 0);
    computeBarrier(cmd);
    stamp(cmd, slot, kCsz);
    // 2. Mips, one level a dispatch, in the atlas.
    for (std::int32_t l = 1; l < k.size.z; ++l) {
      dispatch(cmd, pipelines_.generic(Shader::Mip), std::max(1u, pw_ >> l), std::max(1u, ph_ >> l),
               {storage(csz_[cur].view)}, &l, sizeof l);
      computeBarrier(cmd);
    }
    stamp(cmd, slot, kMips);
    recordAoAndTemporal(cmd, settings, images, in, slot, cur, variant);
    // 5. The blur into the output, or at half resolution into the half AO; then 6. the upsample.
    recordBlur(cmd, settings, half ? halfAo_.view : images.output.view,
               half ? VK_FORMAT_R16_SFLOAT : images.output.format, cur);
    stamp(cmd, slot, kBlurred);
    if (half) {
      computeBarrier(cmd);
      const VkFormat f = images.output.format;
      const Shader up = f == VK_FORMAT_R8_UNORM     ? Shader::UpsampleR8
                        : f == VK_FORMAT_R16_SFLOAT ? Shader::UpsampleR16F
                                                    : Shader::UpsampleR32F;
      dispatch(cmd, pipelines_.generic(up), width_, height_,
               {depth, storage(halfAo_.view), storage(csz_[cur].view), storage(images.output.view)}, nullptr, 0);
    }
    // Our writes visible to whatever comes next: the caller, the host (tap counter), our next frame.
    memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_ALL_COMMANDS_BIT | VK_PIPELINE_STAGE_HOST_BIT,
                  VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT | VK_ACCESS_HOST_READ_BIT);
    stamp(cmd, slot, kUpsampled);

    haveHistory_ = settings.temporal;  // without accumulation no history was written
    lastFrameIndex_ = camera.frameIndex;
    pixels_[slot] = static_cast<double>(pw_) * ph_;
    ++recorded_;
    lastCur_ = cur;
    lastFolded_ = variant >= 0;
    return {};
  }

  // 3. AO taps; with accumulation on, 3+4: the reprojection and the blend, fused into the AO
  //    dispatch for the article's filter (ao.comp, TSAO_FUSED_TEMPORAL) or, for the
  //    accumulating filter, in a dispatch of its own (temporal.comp). The raw AO and the terms
  //    are written only for callers that ask for the debug images (or when the blur or the
  //    temporal pass reads the raw AO).
  void recordAoAndTemporal(VkCommandBuffer cmd, const Settings& settings, const FrameImages& images, const Inputs& in,
                           std::uint32_t slot, int cur, int variant) {
    const int prev = 1 - cur;
    const std::uint32_t writeDebug = images.terms.view != VK_NULL_HANDLE ? 1u : 0u;
    const std::uint32_t push[2] = {slot, writeDebug};
    const Resource& normals = in.normals;
    const bool accumulate = settings.temporal && settings.temporalFilter == TemporalFilter::Accumulate;
    if (accumulate) {
      // 3, then 4 in its own dispatch: the accumulating filter's clamp reads the raw AO around
      // each pixel (temporal.comp).
      dispatch(cmd, pipelines_.forFrame(Shader::Ao, variant), pw_, ph_,
               {storage(csz_[cur].view), normals, storage(rawAo_.view), storageBuffer(taps_.buffer)}, push,
               sizeof push);
      computeBarrier(cmd);
      stamp(cmd, slot, kAo);
      dispatch(cmd, pipelines_.forFrame(Shader::Temporal, variant), pw_, ph_,
               {storage(rawAo_.view), storage(csz_[cur].view), in.motion, storage(history_[prev].view),
                storage(csz_[prev].view), storage(history_[cur].view),
                storage(images.terms.view ? images.terms.view : dummyColor_.view)},
               &writeDebug, sizeof writeDebug);
    } else if (settings.temporal) {
      dispatch(cmd, pipelines_.forFrame(Shader::AoTemporal, variant), pw_, ph_,
               {storage(csz_[cur].view), normals, storage(rawAo_.view), storageBuffer(taps_.buffer), in.motion,
                storage(history_[prev].view), storage(csz_[prev].view), storage(history_[cur].view),
                storage(images.terms.view ? images.terms.view : dummyColor_.view)},
               push, sizeof push);
    } else {
      dispatch(cmd, pipelines_.forFrame(Shader::Ao, variant), pw_, ph_,
               {storage(csz_[cur].view), normals, storage(rawAo_.view), storageBuffer(taps_.buffer)}, push,
               sizeof push);
    }
    computeBarrier(cmd);
    if (!accumulate) {
      stamp(cmd, slot, kAo);  // the article's temporal step has no time of its own: it is part of the AO dispatch
    }
    stamp(cmd, slot, kTemporal);
  }

  // 5. Blur (or a copy with radius 0) into the output: both axes in one dispatch when the
  //    footprint fits the shared-memory apron (blur2d.comp), else an x and a y pass.
  void recordBlur(VkCommandBuffer cmd, const Settings& settings, VkImageView output, VkFormat outputFormat, int cur) {
    const bool r8 = outputFormat == VK_FORMAT_R8_UNORM;
    const bool r16 = outputFormat == VK_FORMAT_R16_SFLOAT;
    const std::int32_t radius = settings.blur ? settings.blurRadius : 0;
    const VkImageView blurIn = settings.temporal ? history_[cur].view : rawAo_.view;
    const bool fused =
        info_.fusedBlur && settings.temporal && radius > 0 && radius * settings.blurStride <= kMaxFusedApron;
    // The blur's strength follows the history's length only with accumulation and a scale.
    const bool byHistory = settings.temporal && settings.blurHistoryScale > 0.0f;
    if (fused) {
      const Shader s2d = r8 ? Shader::Blur2dR8 : r16 ? Shader::Blur2dR16F : Shader::Blur2dR32F;
      dispatch(cmd, pipelines_.generic(s2d, byHistory), pw_, ph_,
               {storage(blurIn), storage(csz_[cur].view), storage(output)}, &radius, sizeof radius);
    } else {
      // The x pass reads the history (AO, samples term, frame count) or, without accumulation,
      // the raw AO; both RGBA16F, the AO in .x.
      const Shader sx = settings.temporal ? Shader::BlurX : Shader::BlurXRaw;
      const std::int32_t xRadius = std::max(radius, 0);
      dispatch(cmd, pipelines_.generic(sx, byHistory), pw_, ph_,
               {storage(blurIn), storage(csz_[cur].view), storage(blurTmp_.view), storage(history_[cur].view)},
               &xRadius, sizeof xRadius);
      computeBarrier(cmd);
      const Shader sy = r8 ? Shader::BlurYR8 : r16 ? Shader::BlurYR16F : Shader::BlurYR32F;
      dispatch(cmd, pipelines_.generic(sy, byHistory), pw_, ph_,
               {storage(blurTmp_.view), storage(csz_[cur].view), storage(output), storage(history_[cur].view)}, &radius,
               sizeof radius);
    }
  }

  Status prepare(const Settings& settings) override {
    FoldedCode code;
    if (Status st = foldedCodeFor(settings, code); !st) {
      return st;  // the settings' own message, as record() gives it
    }
    return pipelines_.prepare(code);
  }

  bool lastFrameFolded() const override { return lastFolded_; }
  std::size_t preparedVariants() const override { return pipelines_.foldedSets(); }

  bool latestTimes(GpuFrameTimes& out) override {
    collectTimes();
    if (!haveTimes_) {
      return false;
    }
    out = latest_;
    return true;
  }

  VkImage rawAoImage() const override { return rawAo_.image; }
  VkImage cszImage() const override { return csz_[lastCur_].image; }
  std::uint64_t deviceMemoryBytes() const override {
    std::uint64_t total = constants_.bytes + taps_.bytes;
    for (const Image* im : allImages_) {
      total += im->bytes;
    }
    return total;
  }

 private:
  VkDevice dev() const { return info_.device; }
  const VkAllocationCallbacks* alloc() const { return info_.allocator; }

  template <class T>
  void name(VkObjectType type, T handle, const std::string& label) {
    if (setName_ == nullptr) {
      return;
    }
    VkDebugUtilsObjectNameInfoEXT n{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
    n.objectType = type;
    n.objectHandle = reinterpret_cast<std::uint64_t>(handle);
    n.pObjectName = label.c_str();
    setName_(dev(), &n);
  }

  int memoryType(std::uint32_t bits, VkMemoryPropertyFlags want) const {
    for (std::uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
      if ((bits & (1u << i)) != 0 && (memory_.memoryTypes[i].propertyFlags & want) == want) {
        return static_cast<int>(i);
      }
    }
    return -1;
  }

  Status makeImage(std::uint32_t w, std::uint32_t h, VkFormat format, VkImageUsageFlags usage, Image& out,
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

  Status makeBuffer(VkDeviceSize size, VkBufferUsageFlags usage, bool hostVisible, Buffer& out,
                    const std::string& label) {
    VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    ci.size = size;
    ci.usage = usage;
    if (VkResult r = fn_.vkCreateBuffer(dev(), &ci, alloc(), &out.buffer); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, vkError(r, "vkCreateBuffer " + label));
    }
    VkMemoryRequirements req;
    fn_.vkGetBufferMemoryRequirements(dev(), out.buffer, &req);
    VkMemoryPropertyFlags want = hostVisible
                                     ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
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

  Status checkImages(const FrameImages& im) const {
    auto check = [&](const ImageRef& r, const char* what, bool required,
                     std::initializer_list<VkFormat> formats) -> Status {
      if (r.view == VK_NULL_HANDLE) {
        return required ? Status::error(ErrorCode::InvalidInput,
                                        fmt::format("record: the {} image is missing: it is required", what))
                        : Status{};
      }
      if (!oneOf(r.format, formats)) {
        return Status::error(ErrorCode::InvalidInput,
                             fmt::format("record: the {} image has format {}, which tsao does not accept for it "
                                         "(see tsao/vulkan.h)",
                                         what, static_cast<int>(r.format)));
      }
      // The debug terms are written at the pipeline's size: half the frame's at half resolution.
      const bool pipelineSized = &r == &im.terms;
      const std::uint32_t w = pipelineSized ? pw_ : width_;
      const std::uint32_t h = pipelineSized ? ph_ : height_;
      if (r.width != w || r.height != h) {
        return Status::error(ErrorCode::InvalidInput,
                             fmt::format("record: the {} image is {}x{} but the context was resized to {}x{}{}", what,
                                         r.width, r.height, width_, height_,
                                         pipelineSized && w != width_
                                             ? fmt::format(" at half resolution, for which it must be {}x{}", w, h)
                                             : ""));
      }
      return {};
    };
    if (Status st = check(im.depth, "depth", true,
                          {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D32_SFLOAT_S8_UINT, VK_FORMAT_D24_UNORM_S8_UINT,
                           VK_FORMAT_D16_UNORM, VK_FORMAT_R32_SFLOAT});
        !st) {
      return st;
    }
    const bool depthFormat = im.depth.format != VK_FORMAT_R32_SFLOAT;
    const VkImageLayout dl = im.depth.layout;
    if (!(dl == VK_IMAGE_LAYOUT_UNDEFINED || dl == VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL ||
          (depthFormat &&
           (dl == VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL || dl == VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL)))) {
      return Status::error(ErrorCode::InvalidInput,
                           fmt::format("record: the depth image's layout {} is not one tsao reads it in "
                                       "(SHADER_READ_ONLY_OPTIMAL; for a depth format also "
                                       "DEPTH_STENCIL_READ_ONLY_OPTIMAL or DEPTH_READ_ONLY_OPTIMAL)",
                                       static_cast<int>(dl)));
    }
    for (auto [r, what] : {std::pair{&im.motion, "motion"},
                           {&im.movingMask, "moving mask"},
                           {&im.normals, "normals"},
                           {&im.output, "output"},
                           {&im.terms, "terms"}}) {
      if (r->layout != VK_IMAGE_LAYOUT_UNDEFINED) {
        return Status::error(ErrorCode::InvalidInput,
                             fmt::format("record: the {} image's layout is fixed (see tsao/vulkan.h): leave "
                                         "ImageRef::layout UNDEFINED",
                                         what));
      }
    }
    if (Status st = check(im.motion, "motion", true, {VK_FORMAT_R16G16_SFLOAT, VK_FORMAT_R32G32_SFLOAT}); !st) {
      return st;
    }
    if (Status st = check(im.movingMask, "moving mask", false, {VK_FORMAT_R8_UINT}); !st) {
      return st;
    }
    if (Status st = check(im.normals, "normals", false,
                          {VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R8G8B8A8_SNORM});
        !st) {
      return st;
    }
    if (Status st = check(im.output, "output", true, {VK_FORMAT_R8_UNORM, VK_FORMAT_R16_SFLOAT, VK_FORMAT_R32_SFLOAT});
        !st) {
      return st;
    }
    return check(im.terms, "terms", false, {VK_FORMAT_R16G16B16A16_SFLOAT});
  }

  Resource sampled(VkImageView v, VkImageLayout l) const {
    Resource r{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER};
    r.image = {sampler_, v, l};
    return r;
  }
  static Resource storage(VkImageView v) {
    Resource r{VK_DESCRIPTOR_TYPE_STORAGE_IMAGE};
    r.image = {VK_NULL_HANDLE, v, VK_IMAGE_LAYOUT_GENERAL};
    return r;
  }
  static Resource storageBuffer(VkBuffer b) {
    Resource r{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER};
    r.buffer = {b, 0, VK_WHOLE_SIZE};
    return r;
  }

  // Binds `p`, pushes the constants as binding 0 and `resources` as bindings 1.., and dispatches.
  void dispatch(VkCommandBuffer cmd, const Pipeline& p, std::uint32_t w, std::uint32_t h,
                std::initializer_list<Resource> resources, const void* push, std::uint32_t pushBytes) {
    std::array<VkWriteDescriptorSet, 10> writes{};
    std::array<Resource, 10> res{};
    VkDescriptorBufferInfo constantsInfo{constants_.buffer, 0, kConstantsBytes};
    writes[0] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[0].dstBinding = 0;
    writes[0].descriptorCount = 1;
    writes[0].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[0].pBufferInfo = &constantsInfo;
    std::uint32_t n = 1;
    for (const Resource& r : resources) {
      res[n] = r;
      VkWriteDescriptorSet& wr = writes[n];
      wr = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      wr.dstBinding = n;
      wr.descriptorCount = 1;
      wr.descriptorType = r.type;
      if (r.type == VK_DESCRIPTOR_TYPE_STORAGE_BUFFER) {
        wr.pBufferInfo = &res[n].buffer;
      } else {
        wr.pImageInfo = &res[n].image;
      }
      ++n;
    }
    fn_.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
    fn_.vkCmdPushDescriptorSetKHR(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout, 0, n, writes.data());
    if (pushBytes > 0) {
      fn_.vkCmdPushConstants(cmd, p.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes, push);
    }
    fn_.vkCmdDispatch(cmd, (w + kGroup - 1) / kGroup, (h + kGroup - 1) / kGroup, 1);
  }

  void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags srcAccess, VkPipelineStageFlags dst,
                     VkAccessFlags dstAccess) {
    VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    b.srcAccessMask = srcAccess;
    b.dstAccessMask = dstAccess;
    fn_.vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &b, 0, nullptr, 0, nullptr);
  }

  void computeBarrier(VkCommandBuffer cmd) {
    memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  }

  void initLayouts(VkCommandBuffer cmd) {
    std::vector<VkImageMemoryBarrier> barriers;
    for (Image* im : allImages_) {
      VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
      b.srcAccessMask = 0;
      b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
      b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
      b.newLayout = VK_IMAGE_LAYOUT_GENERAL;
      b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      b.image = im->image;
      b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      barriers.push_back(b);
    }
    fn_.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                             nullptr, 0, nullptr, static_cast<std::uint32_t>(barriers.size()), barriers.data());
  }

  void stamp(VkCommandBuffer cmd, std::uint32_t slot, std::uint32_t index) {
    if (queries_ != VK_NULL_HANDLE) {
      fn_.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, queries_, slot * kTimestampsPerFrame + index);
    }
  }

  // Reads every pending slot whose timestamps are available, without waiting. The newest
  // recorded frame is skipped: its command buffer may not have been submitted yet, and its
  // queries' reset may not have executed.
  void collectTimes() {
    for (std::uint32_t s = 0; s < kFramesInFlight; ++s) {
      if (!slotPending_[s] || (recorded_ > 0 && s == (recorded_ - 1) % kFramesInFlight)) {
        continue;
      }
      std::array<std::uint64_t, kTimestampsPerFrame * 2> data{};
      if (queries_ != VK_NULL_HANDLE) {
        VkResult r = fn_.vkGetQueryPoolResults(dev(), queries_, s * kTimestampsPerFrame, kTimestampsPerFrame,
                                               sizeof data, data.data(), 2 * sizeof(std::uint64_t),
                                               VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WITH_AVAILABILITY_BIT);
        if (r != VK_SUCCESS || data[2 * (kTimestampsPerFrame - 1) + 1] == 0) {
          continue;
        }
      }
      auto ms = [&](std::uint32_t a, std::uint32_t b) {
        return static_cast<double>(data[2 * b] - data[2 * a]) * timestampPeriodNs_ * 1e-6;
      };
      GpuFrameTimes t;
      t.frameIndex = slotFrame_[s];
      t.passes = {0.0,
                  ms(kDownsampled, kCsz),
                  ms(kCsz, kMips),
                  ms(kMips, kAo),
                  ms(kAo, kTemporal),
                  ms(kTemporal, kBlurred),
                  ms(kStart, kDownsampled) + ms(kBlurred, kUpsampled),
                  ms(kStart, kUpsampled)};
      t.tapsPerPixel = static_cast<const std::uint32_t*>(taps_.mapped)[s] / pixels_[s];
      slotPending_[s] = false;
      if (!haveTimes_ || slotSequence_[s] >= latestSequence_) {
        latest_ = t;
        latestSequence_ = slotSequence_[s];
        haveTimes_ = true;
      }
    }
  }

  void destroyImage(Image& im) {
    if (im.view) fn_.vkDestroyImageView(dev(), im.view, alloc());
    if (im.image) fn_.vkDestroyImage(dev(), im.image, alloc());
    if (im.memory) fn_.vkFreeMemory(dev(), im.memory, alloc());
    im = Image{};
  }

  void releaseFrameImages() {
    for (Image* im : {&csz_[0], &csz_[1], &history_[0], &history_[1], &rawAo_, &blurTmp_, &halfDepth_, &halfMotion_,
                      &halfMask_, &halfNormals_, &halfAo_}) {
      if (im->image != VK_NULL_HANDLE) {
        std::erase(allImages_, im);
        destroyImage(*im);
      }
    }
    width_ = height_ = pw_ = ph_ = 0;
  }

  void release() {
    if (fn_.vkDestroyImage == nullptr) {
      return;
    }
    releaseFrameImages();
    destroyImage(dummyMask_);
    destroyImage(dummyColor_);
    for (Buffer* b : {&constants_, &taps_}) {
      if (b->buffer) fn_.vkDestroyBuffer(dev(), b->buffer, alloc());
      if (b->memory) fn_.vkFreeMemory(dev(), b->memory, alloc());
    }
    pipelines_.destroy();
    if (queries_) fn_.vkDestroyQueryPool(dev(), queries_, alloc());
    if (sampler_) fn_.vkDestroySampler(dev(), sampler_, alloc());
  }

  ContextCreateInfo info_{};
  DeviceFns fn_{};
  PFN_vkSetDebugUtilsObjectNameEXT setName_ = nullptr;
  VkPhysicalDeviceMemoryProperties memory_{};
  float timestampPeriodNs_ = 0.0f;
  bool timestamps_ = false;
  VkSampler sampler_ = VK_NULL_HANDLE;
  PipelineSet pipelines_;
  bool lastFolded_ = false;
  Buffer constants_;
  bool noiseUploaded_ = false;
  Buffer taps_;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  Image dummyMask_, dummyColor_;
  Image csz_[2], history_[2], rawAo_, blurTmp_;
  Image halfDepth_, halfMotion_, halfMask_, halfNormals_, halfAo_;  // half resolution only
  std::vector<Image*> allImages_;
  std::uint32_t width_ = 0, height_ = 0;  // the caller's frame
  std::uint32_t pw_ = 0, ph_ = 0;         // the pipeline's: the frame, or at half resolution its half
  Resolution resolution_ = Resolution::Full;
  bool needsInit_ = true;
  bool haveHistory_ = false;
  std::uint64_t lastFrameIndex_ = 0;
  std::uint64_t recorded_ = 0;
  int lastCur_ = 0;
  std::array<std::uint64_t, kFramesInFlight> slotFrame_{};
  std::array<std::uint64_t, kFramesInFlight> slotSequence_{};  // recording order
  std::uint64_t latestSequence_ = 0;
  std::array<bool, kFramesInFlight> slotPending_{};
  std::array<double, kFramesInFlight> pixels_{};
  bool haveTimes_ = false;
  GpuFrameTimes latest_;
};

}  // namespace

Status createContext(const ContextCreateInfo& info, Context** out) {
  if (out == nullptr) {
    return Status::error(ErrorCode::InvalidArgument, "createContext: out is null");
  }
  *out = nullptr;
  auto ctx = std::make_unique<ContextImpl>();
  if (Status st = ctx->init(info); !st) {
    return st;
  }
  *out = ctx.release();
  return {};
}

void destroyContext(Context* context) { delete context; }

}  // namespace tsao::vk
