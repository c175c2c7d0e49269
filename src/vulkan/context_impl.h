// The Vulkan context's internals (internal to src/vulkan/): its images, buffers and the class
// behind tsao::vk::Context. Its lifetime, images and resize are context.cpp; the per-frame
// recording, its checks and timestamps are context_record.cpp.
#ifndef TSAO_VULKAN_CONTEXT_IMPL_H
#define TSAO_VULKAN_CONTEXT_IMPL_H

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

namespace tsao::vk::detail {

constexpr std::uint32_t kFramesInFlight = 4;  // timestamp and tap-counter slots
// A frame's tap counters: TSAO_TAP_LANES of them, TSAO_TAP_STRIDE words apart (shared/dispatch.h).
constexpr VkDeviceSize kTapSlotBytes = shader::TSAO_TAP_LANES * shader::TSAO_TAP_STRIDE * sizeof(std::uint32_t);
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

inline bool oneOf(VkFormat f, std::initializer_list<VkFormat> list) {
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
  Resource depth, motion, mask, normals, second;  // second: the second depth layer (or a stand-in)
  bool layer = false;                             // the frame has a second depth layer
};

class ContextImpl final : public Context {
 public:
  ~ContextImpl() override { release(); }

  Status init(const ContextCreateInfo& info);
  Status loadDevice(const ContextCreateInfo& info);
  Status createResources();

  Status resize(std::uint32_t w, std::uint32_t h, Resolution resolution, const OutputRect& output) override;

  Status record(VkCommandBuffer cmd, const Settings& settings, const FrameCamera& camera,
                const FrameImages& images) override;

  // record's steps. The caller's call, its images and this context's state agree, or an error.
  Status checkRecord(VkCommandBuffer cmd, const Settings& settings, const FrameCamera& camera,
                     const FrameImages& images) const;
  // This frame's constants, for the half-resolution frame where the context runs at it.
  Status frameConstants(const Settings& settings, const FrameCamera& camera, const FrameImages& images,
                        TsaoConstants& k) const;
  // The first frame's layouts, the timestamps' reset, the constants' upload, the tap counter.
  void beginFrame(VkCommandBuffer cmd, const TsaoConstants& k, std::uint32_t slot);
  // The caller's images as the passes read them (`full`); what the passes read is returned:
  // `full`, or at half resolution 0. their kept children (downsample.comp).
  Inputs recordInputs(VkCommandBuffer cmd, const FrameImages& images, Inputs& full);
  // 1. CSZ and 2. its `levels` levels, with the second depth layer's when one is given, in one
  // dispatch (chain.comp); with movingBitMips = or, level 0 there and the others by recordMips.
  void recordChain(VkCommandBuffer cmd, const Settings& settings, const Inputs& in, std::int32_t levels, int cur,
                   std::uint32_t slot);
  // Levels 1 .. levels - 1 of a chain's atlas from level 0 (mip.comp, one dispatch a level).
  void recordMips(VkCommandBuffer cmd, VkImageView atlas, std::int32_t levels);
  // 6. The half-resolution AO upsampled into the caller's output (upsample.comp).
  void recordUpsample(VkCommandBuffer cmd, const FrameImages& images, const Resource& depth, int cur);

  // 3. AO taps; with accumulation on, 3+4: the reprojection and the blend, fused into the AO
  //    dispatch for the article's filter (ao.comp, TSAO_FUSED_TEMPORAL) or, for the
  //    accumulating filter, in a dispatch of its own (temporal.comp). The raw AO and the terms
  //    are written only for callers that ask for the debug images (or when the blur or the
  //    temporal pass reads the raw AO).
  void recordAoAndTemporal(VkCommandBuffer cmd, const Settings& settings, const FrameImages& images, const Inputs& in,
                           std::uint32_t slot, int cur, int variant);

  // 4b. With bent normals: their temporal step and, at full resolution, the output (bent.comp).
  void recordBent(VkCommandBuffer cmd, const FrameImages& images, const Inputs& in, int cur);
  // 6b. At half resolution, the bent normals' upsample into the caller's image (bent_upsample.comp).
  void recordBentUpsample(VkCommandBuffer cmd, const FrameImages& images, const Resource& depth, int cur);

  // 5. Blur (or a copy with radius 0) into the output: both axes in one dispatch when the
  //    footprint fits the shared-memory apron (blur2d.comp), else an x and a y pass.
  void recordBlur(VkCommandBuffer cmd, const Settings& settings, VkImageView output, VkFormat outputFormat, int cur);

  Status prepare(const Settings& settings) override;

  bool lastFrameFolded() const override { return lastFolded_; }
  int lastFrameDispatches() const override { return lastDispatches_; }
  std::size_t preparedVariants() const override { return pipelines_.foldedSets(); }

  bool latestTimes(GpuFrameTimes& out) override;

  VkImage rawAoImage() const override { return rawAo_.image; }
  VkImage cszImage() const override { return csz_[lastCur_].image; }
  VkImage historyImage() const override { return history_[lastCur_].image; }
  std::uint64_t deviceMemoryBytes() const override;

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

  int memoryType(std::uint32_t bits, VkMemoryPropertyFlags want) const;

  Status makeImage(std::uint32_t w, std::uint32_t h, VkFormat format, VkImageUsageFlags usage, Image& out,
                   const std::string& label);

  Status makeBuffer(VkDeviceSize size, VkBufferUsageFlags usage, bool hostVisible, Buffer& out,
                    const std::string& label);

  Status checkImages(const FrameImages& im) const;

  Resource sampled(VkImageView v, VkImageLayout l) const;
  static Resource storage(VkImageView v);
  static Resource storageBuffer(VkBuffer b);

  // Binds `p`, pushes the constants as binding 0 and `resources` as bindings 1.., and dispatches.
  void dispatch(VkCommandBuffer cmd, const Pipeline& p, std::uint32_t w, std::uint32_t h,
                std::initializer_list<Resource> resources, const void* push, std::uint32_t pushBytes);

  void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags srcAccess, VkPipelineStageFlags dst,
                     VkAccessFlags dstAccess);

  void computeBarrier(VkCommandBuffer cmd);

  void initLayouts(VkCommandBuffer cmd);

  void stamp(VkCommandBuffer cmd, std::uint32_t slot, std::uint32_t index);

  // Reads every pending slot whose timestamps are available, without waiting. The newest
  // recorded frame is skipped: its command buffer may not have been submitted yet, and its
  // queries' reset may not have executed.
  void collectTimes();

  void destroyImage(Image& im);

  void releaseFrameImages();

  void release();

  ContextCreateInfo info_{};
  DeviceFns fn_{};
  PFN_vkSetDebugUtilsObjectNameEXT setName_ = nullptr;
  VkPhysicalDeviceMemoryProperties memory_{};
  float timestampPeriodNs_ = 0.0f;
  bool timestamps_ = false;
  VkSampler sampler_ = VK_NULL_HANDLE;
  PipelineSet pipelines_;
  bool lastFolded_ = false;
  int dispatches_ = 0;      // recorded so far in this record()
  int lastDispatches_ = 0;  // the last record()'s
  Buffer constants_;
  bool noiseUploaded_ = false;
  Buffer taps_;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  Image dummyMask_, dummyColor_;
  Image csz_[2], history_[2], rawAo_, blurTmp_;
  Image halfDepth_, halfMotion_, halfMask_, halfNormals_, halfAo_;  // half resolution only
  Image bentRaw_, bentHistory_[2];                                  // ContextCreateInfo::bentNormals only
  Image layer_, halfSecond_;  // ContextCreateInfo::secondLayer only: the layer's chain, the half layer
  Image dummyR32_;            // a 1x1 R32F stand-in
  std::vector<Image*> allImages_;
  std::uint32_t width_ = 0, height_ = 0;  // the caller's inputs
  std::uint32_t pw_ = 0, ph_ = 0;         // the pipeline's: the output, or at half resolution its half
  std::uint32_t cw_ = 0, ch_ = 0;         // the CSZ chain's: the pipeline's frame and its guard band
  FrameLayout layout_;                    // the output rect in the inputs, and the above
  Resolution resolution_ = Resolution::Full;
  bool needsInit_ = true;
  bool haveHistory_ = false;
  bool lastBent_ = false;  // the history holds bent normals too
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

}  // namespace tsao::vk::detail

#endif  // TSAO_VULKAN_CONTEXT_IMPL_H
