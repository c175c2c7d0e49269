// tsao view in a window: GLFW, a Vulkan swapchain, and a Dear ImGui panel over the picture. The
// frame is the headless one (FrameLoop) with a blit to the swapchain image and the panel added.
#ifndef TSAO_VIEWER_WINDOW_H
#define TSAO_VIEWER_WINDOW_H

#include <filesystem>
#include <memory>

#include "viewer/viewer.h"

namespace tsao::viewer {

// Camera: the shot's path (played back, or paused), or flown by hand.
enum class CameraMode { Shot, Fly };

class Window {
 public:
  static Status create(const ViewOptions& options, std::unique_ptr<Window>& out);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  // One frame: events, the panel, the picture, presentation. False once the window is closed.
  Status step(bool& open);

  // What the panel's controls do, for keys and tests alike.
  ViewState& state();
  Status setSetting(std::string_view name, std::string_view value, bool ofB = false);
  void setPaused(bool paused);
  void singleStep();  // with the shot paused: one frame forward
  void setCameraMode(CameraMode mode);
  // Writes the picture on screen (without the panel) as screenshot_NNNN.png, and the settings
  // as screenshot_NNNN.json, into options.out; `written` is the PNG's path.
  Status screenshot(std::filesystem::path& written);
  // The next step() also saves the whole window, panel included, to `path` (a PNG).
  void windowShot(const std::filesystem::path& path);
  Status switchScene(const harness::SourceSpec& spec);
  void requestSize(int width, int height);  // as a person dragging the window's corner

  int framesRendered() const;
  int swapchainRecreations() const;
  FrameLoop& loop();
  const FrameTimes& lastTimes() const;

 private:
  Window();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// `tsao view` without --headless: the window until it is closed (Esc or its close button), or,
// with closeAfter > 0, for that many frames, saving the window (panel included) as
// options.out/window.png before it closes.
Status runWindow(const ViewOptions& options, int closeAfter = 0);

}  // namespace tsao::viewer

#endif
