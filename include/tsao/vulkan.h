// The Vulkan backend: tsao's passes as compute dispatches recorded into the caller's command
// buffer. Same settings and per-pixel code as the CPU backend (shaders/shared/).
//
// Lifecycle:
//   tsao::vk::Context* ctx = nullptr;
//   tsao::vk::createContext(info, &ctx);         // pipelines built once
//   ctx->resize(width, height);                  // internal images (history, mips, ...)
//   ctx->prepare(settings);                      // optional: pipelines folded for them
//   per frame: ctx->record(cmd, settings, camera, images);   // only records
//   tsao::vk::destroyContext(ctx);               // after the GPU is done with it
//
// Device requirements: Vulkan 1.2, the device extension VK_KHR_push_descriptor enabled,
// subgroup arithmetic in compute shaders (VK_SUBGROUP_FEATURE_ARITHMETIC_BIT), a queue family
// with compute and timestamps. Descriptors are pushed (no descriptor sets to
// allocate), constants are written with vkCmdUpdateBuffer, so record() never allocates,
// submits, waits or builds pipelines.
//
// Synchronization is the library's: record() begins with a barrier that makes all earlier
// writes (any stage) visible to its compute reads and ends with one that makes its output
// write visible to any later stage. Between frames it orders its own images. The caller only
// keeps the images alive and in the layouts below until the command buffer has executed.
//
// Thread safety: one context, one thread at a time.
#ifndef TSAO_VULKAN_H
#define TSAO_VULKAN_H

#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "tsao/tsao.h"

namespace tsao::vk {

struct ContextCreateInfo {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  std::uint32_t queueFamilyIndex = 0;  // the family whose command buffers record() fills
  // Optional: the loader's entry points (null: the ones this library links).
  PFN_vkGetInstanceProcAddr getInstanceProcAddr = nullptr;
  PFN_vkGetDeviceProcAddr getDeviceProcAddr = nullptr;
  bool debugUtils = false;  // name every object (VK_EXT_debug_utils enabled on the instance)
  // Blur both axes in one dispatch through shared memory (when radius * stride <= 8) instead
  // of two passes. Same result. Off by default: on lavapipe it is slower (docs/log/PERFORMANCE.md);
  // not yet measured on a GPU, where it saves the intermediate image's traffic.
  bool fusedBlur = false;
  // Prepare the quality levels at creation (Context::prepare for qualitySettings of low,
  // medium, high and ultra: three sets of folded pipelines, since medium and high fold alike).
  bool prepareQualityLevels = true;
  // Allocate the bent normal's internal images (Settings::bentNormals: this frame's moments and
  // two histories, 24 B a pixel of the pipeline's frame), so that record() can write them.
  // Without it record() refuses settings with bentNormals on.
  bool bentNormals = false;
  // Allocate the second depth layer's chain (an atlas as the CSZ's: about 6 B a pixel of the
  // inputs; at half resolution also the half layer, 4 B a half pixel), so that record() can take
  // FrameImages::secondDepth. Without it record() refuses a second layer.
  bool secondLayer = false;
  const VkAllocationCallbacks* allocator = nullptr;
};

// A caller's image as tsao reads or writes it: the view, its format and size. tsao cannot
// query these from a view, so the caller states them and tsao checks them.
struct ImageRef {
  VkImageView view = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  // The layout the image is in while the frame executes. UNDEFINED (the default) means the
  // image's usual layout below; only the depth image has a choice.
  VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
};

// The images of one frame. All must have the same size as resize() gave, except with a guard
// band (an output rect smaller than the inputs) the output and the bent normals, which have the
// rect's size.
struct FrameImages {
  // Required. Hardware depth, straight from the depth attachment: VK_FORMAT_D32_SFLOAT,
  // D32_SFLOAT_S8_UINT, D24_UNORM_S8_UINT or D16_UNORM (a view of the depth aspect only), or
  // VK_FORMAT_R32_SFLOAT; usage SAMPLED. Layout on entry and exit: SHADER_READ_ONLY_OPTIMAL
  // (the default), or for a depth format DEPTH_STENCIL_READ_ONLY_OPTIMAL (what a depth-stencil
  // attachment is left in after a render pass that only reads it later) or DEPTH_READ_ONLY_OPTIMAL
  // (separateDepthStencilLayouts): say which in `depth.layout`.
  ImageRef depth;
  // Required. Motion in UV units (uv_prev = uv + mv): R16G16_SFLOAT or R32G32_SFLOAT; usage
  // SAMPLED; layout SHADER_READ_ONLY_OPTIMAL.
  ImageRef motion;
  // Optional. Non-zero on moving objects: R8_UINT; usage SAMPLED; SHADER_READ_ONLY_OPTIMAL.
  ImageRef movingMask;
  // Optional. Unit view-space normals: R16G16B16A16_SFLOAT, R32G32B32A32_SFLOAT or
  // R8G8B8A8_SNORM; usage SAMPLED; SHADER_READ_ONLY_OPTIMAL.
  ImageRef normals;
  // Required. The AO output (1 = unoccluded): R8_UNORM, R16_SFLOAT or R32_SFLOAT; usage
  // STORAGE; layout GENERAL on entry and exit. Written, never read.
  ImageRef output;
  // Optional, for debugging: the similarity terms (depth, velocity, samples, combined):
  // R16G16B16A16_SFLOAT; usage STORAGE; layout GENERAL. Not written when temporal is off. At
  // half resolution it has the half frame's size, ceil(width / 2) x ceil(height / 2).
  // Giving it also makes the frame write the raw AO (rawAoImage), 16 B a pixel more.
  ImageRef terms;
  // Optional (a context created with ContextCreateInfo::secondLayer): the second depth layer,
  // hardware depth of the surface behind the visible one (the nearest at least a separation
  // behind it, or the back faces'; the far value where there is none), for the settings
  // layerTaps and layerThickness (docs/ALGORITHM.md, "8. Second depth layer"). Formats, usage and
  // layouts as `depth`'s; the inputs' size. It must lie at or behind `depth`: the GPU cannot
  // check the caller's texels before the frame runs, so a texel in front is taken to lie on the
  // first layer (the CPU backend refuses such a frame).
  ImageRef secondDepth;
  // Required with Settings::bentNormals, else unused: the bent normal (the cosine-weighted mean
  // unoccluded direction, unit, view space: +x right, +y up, +z toward the camera), octahedral
  // in R16G16_SNORM (tsao::decodeBentNormal in tsao.h unfolds it; (0, 0, 1) on background);
  // usage STORAGE; layout GENERAL on entry and exit; the frame's full size. Written, never read.
  ImageRef bentNormals;
};

// GPU time of each pass of one recorded frame (timestamps) and the taps it took.
struct GpuFrameTimes {
  std::uint64_t frameIndex = 0;
  PassTimes passes;         // milliseconds; validate is 0, and for the article's filter temporal
                            // is 0 because its step runs inside the AO dispatch (counted in ao);
                            // resample: the downsample and upsample at half resolution
  double tapsPerPixel = 0;  // counted by the AO pass
};

class Context {
 public:
  virtual ~Context() = default;

  // (Re)creates the internal images for a new frame size and the resolution the effect runs at
  // (Settings::resolution; at half, the internal images are ceil(width / 2) x ceil(height / 2)
  // and five more hold the downsampled inputs and the AO before the upsample); the next frame
  // starts without history. record() refuses settings whose resolution differs: changing it
  // means calling resize() again, since record never allocates. Must not be called while a
  // recorded frame is pending on the GPU.
  //
  // With a guard band (tsao.h, OutputRect): width x height is the inputs' size and `output` the
  // rectangle of them that the output covers; the output (and bent normals) images then have
  // the rect's size, the internal images the rect's (history, AO) or the inputs' (the CSZ
  // chain). A rect outside the inputs is refused. All zero: the whole input.
  virtual Status resize(std::uint32_t width, std::uint32_t height, Resolution resolution, const OutputRect& output) = 0;
  Status resize(std::uint32_t width, std::uint32_t height, Resolution resolution) {
    return resize(width, height, resolution, OutputRect{});
  }
  Status resize(std::uint32_t width, std::uint32_t height) { return resize(width, height, Resolution::Full); }

  // Records one frame into `cmd` (in the recording state, outside a render pass, of the
  // queue family given at creation). On failure nothing is recorded.
  virtual Status record(VkCommandBuffer cmd, const Settings& settings, const FrameCamera& camera,
                        const FrameImages& images) = 0;

  // Builds the passes' pipelines for `settings` with the values that choose code compiled in
  // as specialization constants (the estimator, the sample sequence, the tap count and GTAO's
  // slices and steps, the option switches, the temporal filter and its clamp window), so that
  // every driver folds the branches and loop bounds they choose. record() with settings that
  // choose the same code then runs them. Settings that differ only in values (radius,
  // intensity, the similarity constants, the blur, resolution) share one preparation, and
  // preparing the same code again does nothing. This compiles: call it outside the frame
  // loop, like createContext, for the settings you ship and again when a user changes one
  // that chooses code. Each prepared set holds three pipelines until the context is destroyed.
  //
  // record() never compiles. When it meets settings that were not prepared it runs the
  // generic pipelines, which read those values from the constants buffer: the same output
  // (to rounding), slower where the driver cannot fold a buffer (docs/log/PERFORMANCE.md).
  // lastFrameFolded() says which the last recorded frame ran.
  virtual Status prepare(const Settings& settings) = 0;
  virtual bool lastFrameFolded() const = 0;
  virtual std::size_t preparedVariants() const = 0;
  // Compute dispatches the last record() recorded (each but the last followed by a barrier):
  // what a GPU pays per pass beyond the bytes (docs/VULKAN.md, "Dispatches and bytes per frame").
  virtual int lastFrameDispatches() const = 0;

  // Times of the newest frame whose results are available, never waiting: a frame's times
  // arrive once the GPU has executed it and a later frame has been recorded. False when none
  // is ready.
  virtual bool latestTimes(GpuFrameTimes& out) = 0;

  // Internal images, for tests and debugging: this frame's raw AO (RGBA16F: accumulation
  // input, moving taps, mean mip, clamped AO; written only on frames that give `terms` or run
  // with temporal off) and CSZ level 0 (R32F), in layout GENERAL after the recorded frame has
  // executed. Both have the pipeline's size (at half resolution, the half frame's).
  virtual VkImage rawAoImage() const = 0;
  virtual VkImage cszImage() const = 0;
  // The history the last frame wrote (RGBA16F: AO, samples term, frames it holds; the
  // pipeline's size; written only with temporal on), layout GENERAL after it executed.
  virtual VkImage historyImage() const = 0;
  // Device memory the context holds now (every image and buffer it allocated, as the driver
  // sized them): what it costs at the current size (docs/VULKAN.md has the 1080p figure).
  virtual std::uint64_t deviceMemoryBytes() const = 0;
};

// Creates a context: loads device functions, checks the device's requirements, builds the
// pipelines. On failure returns the reason and leaves *out null.
Status createContext(const ContextCreateInfo& info, Context** out);
void destroyContext(Context* context);

}  // namespace tsao::vk

#endif
