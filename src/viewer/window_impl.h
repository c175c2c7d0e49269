// The window's state and its members (internal to src/viewer/): the swapchain and Dear ImGui's
// Vulkan backend (window_swapchain.cpp), the panel (window_panel.cpp), input, the camera and the
// public Window calls (window.cpp).
#ifndef TSAO_VIEWER_WINDOW_IMPL_H
#define TSAO_VIEWER_WINDOW_IMPL_H

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include "viewer/window.h"

namespace tsao::viewer {

// Dear ImGui's Vulkan backend reports its results through onImGuiResult; tsao's checks are its
// own. gImGuiResult holds the last failure (VK_SUCCESS while there is none).
extern VkResult gImGuiResult;
void onImGuiResult(VkResult r);

// A camera flown by hand: position and yaw/pitch (radians).
struct Fly {
  glm::vec3 eye{0.0f};
  float yaw = 0.0f;
  float pitch = 0.0f;
  float fov = 60.0f;

  glm::vec3 forward() const {
    return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)};
  }
  harness::CameraPose pose() const {
    harness::CameraPose p;
    p.eye = eye;
    p.target = eye + forward();
    p.fovYDegrees = fov;
    return p;
  }
  static Fly from(const harness::CameraPose& p) {
    Fly f;
    f.eye = p.eye;
    const glm::vec3 d = glm::normalize(p.target - p.eye);
    f.pitch = std::asin(std::clamp(d.y, -1.0f, 1.0f));
    f.yaw = std::atan2(d.x, -d.z);
    f.fov = p.fovYDegrees;
    return f;
  }
};

struct Window::Impl {
  ViewOptions options;
  GLFWwindow* window = nullptr;
  bool glfwStarted = false;
  std::unique_ptr<FrameLoop> loop;
  VkInstance instance = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  VkSwapchainKHR swapchain = VK_NULL_HANDLE;
  VkSurfaceFormatKHR surfaceFormat{};
  VkExtent2D extent{};
  std::uint32_t minImages = 2;
  std::vector<VkImage> images;
  std::vector<VkImageView> views;
  std::vector<VkFramebuffer> framebuffers;
  std::vector<VkSemaphore> acquired;  // per frame-in-flight slot
  std::vector<VkSemaphore> rendered;  // per swapchain image
  VkRenderPass uiPass = VK_NULL_HANDLE;
  VkDescriptorPool uiPool = VK_NULL_HANDLE;
  bool imguiStarted = false;
  bool needRecreate = false;
  int recreations = 0;
  bool canReadScreen = false;
  std::filesystem::path windowShotPath;  // non-empty: the next frame's screen goes there
  harness::DeviceBuffer screenBuffer;

  ViewState state;
  CameraMode mode = CameraMode::Shot;
  bool stepOnce = false;
  int shotFrame = 0;
  int shotFrames = 96;
  std::uint64_t counter = 0;  // tsao's frame index: one more every frame rendered
  bool resetNext = true;
  Fly fly;
  harness::CameraPose lastPose;
  double flyTime = 0.0;
  double lastTime = 0.0;
  float sceneSize = 10.0f;
  int slot = 0;
  int framesRendered = 0;
  int screenshots = 0;
  FrameTimes last;
  // The last 200 frames' GPU times: the G-buffer, tsao (A and B), the composite, the frame.
  static constexpr int kSeries = 4;
  std::deque<float> history[kSeries];
  std::string message;  // the panel's last error or note
  std::vector<std::string_view> presetNames;
  int presetA = -1;
  int presetB = -1;

  ~Impl();

  void destroySwapchain();

  Status chooseFormat();

  Status createUiPass();

  Status createSwapchain();

  // A new swapchain (the window's size changed, or the old one is out of date) and the renderer
  // at the new size; tsao's history starts over, as resize() says.
  Status recreate();

  Status startImGui();

  void sceneChanged();

  // --- input and the panel ------------------------------------------------------------------

  // Flying starts from where the shot's camera is now.
  void setMode(CameraMode next);

  // GLFW's key state (Dear ImGui 1.86 names only a few keys), and presses since the last frame.
  std::map<int, bool> keyWasDown;
  bool down(int key) const { return glfwGetKey(window, key) == GLFW_PRESS; }
  bool pressed(int key);

  bool keys(float dt);  // true when F12 asked for a screenshot

  // The settings of one configuration, every row from the settings table.
  void settingsPanel(bool ofB);

  void presetCombo(const char* label, int& chosen, bool ofB);

  // The last frame's times into the panel's plots (200 frames of each series).
  void pushTimes(const FrameTimes& t);

  // Records, after the picture: its blit to swapchain image `image` (`target`), the panel over
  // it and, with `readScreen`, the window's copy for windowShot.
  void recordToScreen(VkCommandBuffer cmd, VkImage target, std::uint32_t image, bool readScreen);

  // Presents swapchain image `image` once its frame is rendered; an out-of-date swapchain is
  // recreated at the next step.
  Status presentImage(std::uint32_t image);

  // Writes the window shot that windowShot() asked for, from this frame's copy of the screen.
  Status saveWindowShot(bool readScreen, const FrameLoop::Done& done);

  void panel();

  // --- a frame ------------------------------------------------------------------------------

  harness::FrameState nextState();

  Window* owner = nullptr;
};

}  // namespace tsao::viewer

#endif  // TSAO_VIEWER_WINDOW_IMPL_H
