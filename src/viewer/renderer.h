// tsao view's frame, the way an engine's would be: a raster G-buffer pass (hardware depth in a
// depth attachment, motion vectors, normals, the moving mask), tsao recorded after it into the
// same command buffer through the public API (tsao/vulkan.h) only, and a composite pass that
// makes the picture. docs/VULKAN.md walks through it: which image is in which layout when, and
// why.
#ifndef TSAO_VIEWER_RENDERER_H
#define TSAO_VIEWER_RENDERER_H

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "harness/scene/gbuffer.h"
#include "harness/scene/scene.h"
#include "harness/vulkan/vulkan_device.h"
#include "tsao/vulkan.h"

namespace tsao::viewer {

// What the picture shows. The debug views show configuration A.
enum class ViewMode {
  Shaded,           // grey surfaces lit by a sky light that the AO scales, and a sun
  Ao,               // tsao's output
  RawAo,            // this frame's AO before the temporal filter and the blur
  DepthSimilarity,  // the temporal filter's terms (ALGORITHM.md)
  VelocitySimilarity,
  SamplesSimilarity,
  Similarity,
  MovingBit,    // red where the CSZ's moving bit is set
  MipLevel,     // mean mip level of the taps
  Normals,      // the G-buffer's view-space normals
  Motion,       // the G-buffer's motion vectors
  MovingMask,   // the G-buffer's moving mask
  BentNormals,  // A's bent normals (view space, as `normals` shows them); A's estimator gtao or bitmask
};

// The names `--view` and the panel use, in ViewMode's order ("shaded", "ao", "raw-ao", ...).
const std::vector<std::string_view>& viewModeNames();
bool parseViewMode(std::string_view name, ViewMode& out);
// Whether the view needs tsao's debug images (terms, raw AO), which cost a little each frame.
bool viewNeedsDebugImages(ViewMode mode);
// Why configuration `a` cannot be shown in `mode` (the bent normals need a horizon estimator),
// or empty when it can.
std::string viewUnavailable(ViewMode mode, const Settings& a);

struct RendererOptions {
  // The depth attachment's format, handed to tsao as it is: D32_SFLOAT, or a depth-stencil
  // format (D32_SFLOAT_S8_UINT, D24_UNORM_S8_UINT) as engines often use.
  VkFormat depthFormat = VK_FORMAT_D32_SFLOAT;
  harness::DepthConvention convention = harness::DepthConvention::Standard;
  bool normals = true;           // give tsao the G-buffer's normals (else it reconstructs them)
  float layerSeparation = 0.0f;  // > 0: also render the second depth layer (a second raster pass:
                                 // the nearest surface at least this far behind the first) and
                                 // hand it to tsao, for the settings layerTaps, layerThickness
  int band = 0;                  // guard band: the G-buffer covers this many pixels more on every side
                                 // (a wider projection of the same camera), which tsao's taps read;
                                 // the picture is the inner rect (tsao.h, OutputRect)
  int framesInFlight = 2;        // slots of per-frame buffers and timestamps
};

// One frame's work for record(): what to draw and with which settings.
struct FrameRequest {
  int slot = 0;                 // frame-in-flight slot, < framesInFlight
  harness::FrameState state;    // camera and mover transforms (harness::frameState)
  Settings a;                   // configuration A
  const Settings* b = nullptr;  // configuration B: with `split`, right of the split line
  int split = 0;                // first column of B (B given)
  ViewMode view = ViewMode::Shaded;
};

// GPU times of one frame (milliseconds, timestamps): the G-buffer pass, tsao (A, and B when
// split), the composite, and the whole frame.
struct FrameTimes {
  double gbuffer = 0;  // the G-buffer's raster pass (its guard band included)
  double layer = 0;    // the second depth layer's raster pass (0 without one)
  double tsaoA = 0;
  double tsaoB = 0;
  double composite = 0;
  double total = 0;
  vk::GpuFrameTimes passesA;  // tsao's own per-pass times of A (latestTimes)
  bool havePasses = false;
};

class Renderer {
 public:
  static Status create(harness::VulkanDevice& device, const RendererOptions& options, std::unique_ptr<Renderer>& out);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads a scene's meshes (replacing any earlier scene) and starts tsao's history afresh.
  Status setScene(const harness::Scene& scene);
  // (Re)creates every size-dependent image; the GPU must be idle. The next frame has no history.
  Status resize(std::uint32_t width, std::uint32_t height);
  std::uint32_t width() const;
  std::uint32_t height() const;

  // Records one frame into `cmd` (recording, outside a render pass). The picture is in layout
  // TRANSFER_SRC_OPTIMAL after it, its writes visible to transfers (a blit to a swapchain image,
  // a copy to a buffer).
  Status record(VkCommandBuffer cmd, const FrameRequest& request);
  // The times of the frame last recorded in `slot`, once the GPU has executed it.
  Status readTimes(int slot, FrameTimes& out);

  const harness::DeviceImage& picture() const;  // RGBA8
  // The G-buffer, for tests: after a frame, depth is in DEPTH_STENCIL_READ_ONLY_OPTIMAL and the
  // others in SHADER_READ_ONLY_OPTIMAL; the AO outputs in GENERAL.
  const harness::DeviceImage& depth() const;
  const harness::DeviceImage& motion() const;
  const harness::DeviceImage& normals() const;
  const harness::DeviceImage& movingMask() const;
  const harness::DeviceImage& aoA() const;
  // Vulkan objects the renderer holds now (images, buffers, views, pipelines, ...): the same
  // before and after a resize or a scene switch, or something leaked.
  std::size_t liveObjects() const;

 private:
  Renderer();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tsao::viewer

#endif
