// `tsao view`: the renderer (renderer.h) in a frame loop with frames in flight, headless (frames
// to PNG files) or in a window (window.h). Both run the same FrameLoop.
#ifndef TSAO_VIEWER_VIEWER_H
#define TSAO_VIEWER_VIEWER_H

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "harness/sources/frame_source.h"
#include "viewer/renderer.h"

namespace tsao::viewer {

struct ViewOptions {
  harness::SourceSpec source;  // built-in scene, glTF file, shot
  int width = 640;
  int height = 360;
  int frames = 0;  // 0: the shot's count, else 96
  std::filesystem::path out = "tsao-view";
  Settings a;  // configuration A (the defaults, a preset, --set)
  std::string aName = "default";
  std::optional<Settings> b;  // configuration B, shown right of the split line
  std::string bName;
  float split = 0.5f;  // where the split line is, as a fraction of the width
  ViewMode view = ViewMode::Shaded;
  bool validation = false;
  int deviceIndex = -1;
  RendererOptions renderer;
  bool writeFrames = true;  // headless: write every frame's PNG (else only the last)
  bool quiet = false;
};

// The times of a run (milliseconds per frame, means over the frames after the first few).
struct ViewTimes {
  int rendered = 0;    // frames rendered
  int frames = 0;      // frames timed (the first few are left out)
  double gbuffer = 0;  // the G-buffer's raster pass, its guard band included
  double layer = 0;    // the second depth layer's raster pass (--layer-separation; else 0)
  double tsaoA = 0;
  double tsaoB = 0;
  double composite = 0;
  double gpuTotal = 0;
  double wall = 0;    // wall clock per frame, CPU recording and submission included
  PassTimes passesA;  // tsao's passes of A (GPU timestamps)
};

// A frame's settings and view as the panel or a key changed them: the one path every change
// takes (ViewState::set), so tests drive what a person does.
struct ViewState {
  Settings a;
  std::optional<Settings> b;
  ViewMode view = ViewMode::Shaded;
  float split = 0.5f;
  bool paused = false;
  // Sets setting `name` of A (or B) from text, as `--set` and the panel do; on error nothing
  // changes.
  Status set(std::string_view name, std::string_view value, bool ofB = false);
};

// The device, the renderer and frames in flight: each frame's command buffer, fence and a
// host-visible copy of its picture. A window adds its swapchain work through `extra`.
class FrameLoop {
 public:
  static Status create(const ViewOptions& options, const std::vector<std::string>& instanceExtensions, bool swapchain,
                       std::unique_ptr<FrameLoop>& out);
  ~FrameLoop();

  harness::VulkanDevice& device();
  Renderer& renderer();
  const harness::Scene& scene() const;
  // Frames of the scene's path: the shot's count, else 96 (tsao demo's).
  int shotFrames() const;
  int framesInFlight() const;

  // Opens another scene (a scene switch): the renderer's meshes and tsao's history start over.
  Status openScene(const harness::SourceSpec& spec);

  // Waits for `slot`'s previous frame, hands its picture (RGBA8 rows) and times to `done`,
  // records frame `frame` of the scene's path with `state`, and submits it. `extra` records
  // more into the same command buffer after the picture is made (a blit to a swapchain image,
  // a UI), `wait`/`signal` are the submit's semaphores (a swapchain's).
  using Done = std::function<void(int frame, const std::vector<std::uint8_t>& rgba, const FrameTimes& times)>;
  Status renderFrame(int slot, int frame, const harness::FrameState& frameState, const ViewState& state,
                     const Done& done, const std::function<void(VkCommandBuffer)>& extra = {},
                     VkSemaphore wait = VK_NULL_HANDLE, VkSemaphore signal = VK_NULL_HANDLE);
  // Waits for `slot`'s frame in flight, if any, and hands out its picture and times.
  Status waitSlot(int slot, const Done& done);
  // Waits for every slot and hands out the pictures still pending.
  Status finish(const Done& done);
  // Validation messages so far (with options.validation).
  const std::vector<std::string>& validationMessages() const;

 private:
  FrameLoop();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// `tsao view --headless`: renders the frames offscreen and writes them (frame_NNNN.png), the
// last picture (view.png), the settings (settings.json) and the times (times.json) to
// options.out. Prints a summary unless quiet.
Status runHeadless(const ViewOptions& options, ViewTimes& times);

// Writes the RGBA8 picture as an RGB PNG.
Status writePicture(const std::filesystem::path& path, const std::vector<std::uint8_t>& rgba, int width, int height);

// settings.json: configuration A (and B), the view and the split, as `--set` names them.
Status writeViewSettings(const std::filesystem::path& path, const ViewState& state);

}  // namespace tsao::viewer

#endif
