#include "viewer/window.h"

#include <chrono>

#include <fmt/format.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include "harness/run/configurations.h"
#include "harness/sources/gltf_scene.h"
#include "viewer/window_impl.h"

namespace tsao::viewer {

Window::Impl::~Impl() {
  if (loop) {
    vkDeviceWaitIdle(device);
    if (imguiStarted) {
      ImGui_ImplVulkan_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
    destroySwapchain();
    loop->device().destroyBuffer(screenBuffer);
    for (VkSemaphore s : acquired) vkDestroySemaphore(device, s, nullptr);
    if (uiPool) vkDestroyDescriptorPool(device, uiPool, nullptr);
    if (uiPass) vkDestroyRenderPass(device, uiPass, nullptr);
    if (surface) vkDestroySurfaceKHR(instance, surface, nullptr);
    loop.reset();
  }
  if (window) glfwDestroyWindow(window);
  if (glfwStarted) glfwTerminate();
}

void Window::Impl::sceneChanged() {
  const harness::Scene& sc = loop->scene();
  const auto [lo, hi] = harness::sceneBounds(sc);
  sceneSize = std::max(glm::length(hi - lo), 0.1f);
  shotFrame = 0;
  shotFrames = options.frames > 0 ? options.frames : loop->shotFrames();
  fly = Fly::from(sc.camera(0));
  lastPose = sc.camera(0);
  flyTime = 0.0;
  resetNext = true;
}

void Window::Impl::setMode(CameraMode next) {
  if (next == CameraMode::Fly && mode != CameraMode::Fly) {
    fly = Fly::from(loop->scene().camera(shotFrame));
  }
  mode = next;
}

bool Window::Impl::pressed(int key) {
  const bool now = down(key);
  const bool before = keyWasDown[key];
  keyWasDown[key] = now;
  return now && !before;
}

bool Window::Impl::keys(float dt) {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureKeyboard) {
    return false;
  }
  if (pressed(GLFW_KEY_ESCAPE)) {
    glfwSetWindowShouldClose(window, GLFW_TRUE);
  }
  const bool shot = pressed(GLFW_KEY_F12);
  if (pressed(GLFW_KEY_P)) {
    state.paused = !state.paused;
  }
  if (pressed(GLFW_KEY_N)) {
    stepOnce = true;
  }
  if (pressed(GLFW_KEY_TAB)) {
    setMode(mode == CameraMode::Shot ? CameraMode::Fly : CameraMode::Shot);
  }
  if (mode != CameraMode::Fly) {
    return shot;
  }
  if (!io.WantCaptureMouse && ImGui::IsMouseDown(ImGuiMouseButton_Right)) {
    fly.yaw += io.MouseDelta.x * 0.005f;
    fly.pitch = std::clamp(fly.pitch - io.MouseDelta.y * 0.005f, -1.5f, 1.5f);
  }
  const float speed = sceneSize * 0.15f * dt * (io.KeyShift ? 4.0f : 1.0f);
  const glm::vec3 f = fly.forward();
  const glm::vec3 right = glm::normalize(glm::cross(f, glm::vec3(0.0f, 1.0f, 0.0f)));
  auto axis = [&](int plus, int minus) { return static_cast<float>(down(plus)) - static_cast<float>(down(minus)); };
  fly.eye += f * speed * axis(GLFW_KEY_W, GLFW_KEY_S);
  fly.eye += right * speed * axis(GLFW_KEY_D, GLFW_KEY_A);
  fly.eye.y += speed * axis(GLFW_KEY_E, GLFW_KEY_Q);
  return shot;
}

harness::FrameState Window::Impl::nextState() {
  const harness::Scene& sc = loop->scene();
  const int w = static_cast<int>(extent.width);
  const int h = static_cast<int>(extent.height);
  harness::FrameState fs;
  if (mode == CameraMode::Shot) {
    const bool advance = !state.paused || stepOnce;
    stepOnce = false;
    if (advance && framesRendered > 0) {
      shotFrame = (shotFrame + 1) % shotFrames;
    }
    if (advance) {
      fs = harness::frameState(sc, shotFrame, w, h, options.renderer.convention);
    } else {  // held still: the same camera and movers as the previous frame
      const harness::CameraPose p = sc.camera(shotFrame);
      const double t = shotFrame / sc.framesPerSecond;
      fs = harness::poseState(sc, p, p, t, t, w, h, options.renderer.convention);
    }
    lastPose = sc.camera(shotFrame);
    flyTime = shotFrame / sc.framesPerSecond;
  } else {
    const double dt = state.paused && !stepOnce ? 0.0 : 1.0 / sc.framesPerSecond;
    stepOnce = false;
    const harness::CameraPose now = fly.pose();
    fs = harness::poseState(sc, now, lastPose, flyTime + dt, flyTime, w, h, options.renderer.convention);
    flyTime += dt;
    lastPose = now;
  }
  fs.camera.frameIndex = counter++;
  fs.camera.resetHistory = fs.camera.resetHistory || resetNext;
  resetNext = false;
  return fs;
}

Window::Window() : impl_(std::make_unique<Impl>()) { impl_->owner = this; }
Window::~Window() = default;

Status Window::create(const ViewOptions& options, std::unique_ptr<Window>& out) {
  std::unique_ptr<Window> win(new Window());
  Impl& m = *win->impl_;
  m.options = options;
  if (!glfwInit()) {
    const char* why = nullptr;
    glfwGetError(&why);
    return Status::error(ErrorCode::Device,
                         fmt::format("GLFW: cannot open the display ({}; is DISPLAY set? use --headless without one)",
                                     why != nullptr ? why : "no reason given"));
  }
  m.glfwStarted = true;
  if (!glfwVulkanSupported()) {
    return Status::error(ErrorCode::Device, "GLFW: no Vulkan loader with a window-system surface");
  }
  std::uint32_t n = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&n);
  std::vector<std::string> extensions(names, names + n);
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  m.window = glfwCreateWindow(options.width, options.height, "tsao view", nullptr, nullptr);
  if (m.window == nullptr) {
    return Status::error(ErrorCode::Device, "GLFW: cannot create the window");
  }
  if (Status st = FrameLoop::create(options, extensions, true, m.loop); !st) {
    return st;
  }
  m.instance = m.loop->device().instance();
  m.device = m.loop->device().device();
  if (VkResult r = glfwCreateWindowSurface(m.instance, m.window, nullptr, &m.surface); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, harness::vkFail(r, "glfwCreateWindowSurface"));
  }
  VkBool32 present = VK_FALSE;
  vkGetPhysicalDeviceSurfaceSupportKHR(m.loop->device().physicalDevice(), m.loop->device().queueFamily(), m.surface,
                                       &present);
  if (!present) {
    return Status::error(
        ErrorCode::Device,
        fmt::format("Vulkan: {} cannot present to this window from its compute queue", m.loop->device().deviceName()));
  }
  for (int i = 0; i < m.loop->framesInFlight(); ++i) {
    VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore s = VK_NULL_HANDLE;
    if (VkResult r = vkCreateSemaphore(m.device, &si, nullptr, &s); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateSemaphore"));
    }
    m.acquired.push_back(s);
  }
  for (auto step : {&Impl::chooseFormat, &Impl::createUiPass, &Impl::createSwapchain, &Impl::startImGui}) {
    if (Status st = (m.*step)(); !st) {
      return st;
    }
  }
  if (m.extent.width != m.loop->renderer().width() || m.extent.height != m.loop->renderer().height()) {
    if (Status st = m.loop->renderer().resize(m.extent.width, m.extent.height); !st) {
      return st;
    }
  }
  m.state.a = options.a;
  m.state.b = options.b;
  m.state.view = options.view;
  m.state.split = options.split;
  for (const auto& p : harness::comparePresets()) {
    if (p.name == options.aName) {
      m.presetA = static_cast<int>(m.presetNames.size());
    }
    if (options.b && p.name == options.bName) {
      m.presetB = static_cast<int>(m.presetNames.size());
    }
    m.presetNames.push_back(p.name);
  }
  m.sceneChanged();
  out = std::move(win);
  return {};
}

Status Window::step(bool& open) {
  Impl& m = *impl_;
  glfwPollEvents();
  open = !glfwWindowShouldClose(m.window);
  if (!open) {
    return m.loop->finish({});
  }
  int fw = 0;
  int fh = 0;
  glfwGetFramebufferSize(m.window, &fw, &fh);
  if (m.needRecreate || m.swapchain == VK_NULL_HANDLE || static_cast<std::uint32_t>(fw) != m.extent.width ||
      static_cast<std::uint32_t>(fh) != m.extent.height) {
    if (Status st = m.recreate(); !st) {
      return st;
    }
    if (m.swapchain == VK_NULL_HANDLE) {
      return {};  // minimized
    }
  }
  const double now = glfwGetTime();
  const float dt = static_cast<float>(std::clamp(now - m.lastTime, 0.0, 0.25));
  m.lastTime = now;
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  const bool shot = m.keys(dt);
  m.panel();
  ImGui::Render();
  if (shot) {
    std::filesystem::path p;
    Status st = screenshot(p);
    m.message = st ? "wrote " + p.string() : st.message();
  }

  const int slot = m.slot;
  m.slot = (m.slot + 1) % m.loop->framesInFlight();
  // The slot's previous frame must be done before its semaphore is signalled again.
  const auto done = [&](int, const std::vector<std::uint8_t>&, const FrameTimes& t) { m.pushTimes(t); };
  if (Status st = m.loop->waitSlot(slot, done); !st) {
    return st;
  }
  std::uint32_t image = 0;
  VkResult r = vkAcquireNextImageKHR(m.device, m.swapchain, UINT64_MAX, m.acquired[static_cast<std::size_t>(slot)],
                                     VK_NULL_HANDLE, &image);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) {
    m.needRecreate = true;
    return {};
  }
  if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR) {
    return Status::error(ErrorCode::Device, harness::vkFail(r, "vkAcquireNextImageKHR"));
  }
  const harness::FrameState fs = m.nextState();
  const VkImage target = m.images[image];
  const bool readScreen = !m.windowShotPath.empty() && m.canReadScreen;
  if (readScreen) {
    const VkDeviceSize bytes = VkDeviceSize{m.extent.width} * m.extent.height * 4;
    if (m.screenBuffer.size != bytes) {
      m.loop->device().destroyBuffer(m.screenBuffer);
      if (Status st = m.loop->device().createBuffer(bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, m.screenBuffer);
          !st) {
        return st;
      }
    }
  }
  const auto present = [&](VkCommandBuffer cmd) { m.recordToScreen(cmd, target, image, readScreen); };
  if (Status st = m.loop->renderFrame(slot, m.framesRendered, fs, m.state, done, present,
                                      m.acquired[static_cast<std::size_t>(slot)], m.rendered[image]);
      !st) {
    return st;
  }
  ++m.framesRendered;
  if (Status st = m.presentImage(image); !st) {
    return st;
  }
  if (gImGuiResult != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, harness::vkFail(gImGuiResult, "Dear ImGui's Vulkan backend"));
  }
  return m.windowShotPath.empty() ? Status{} : m.saveWindowShot(readScreen, done);
}

void Window::windowShot(const std::filesystem::path& path) { impl_->windowShotPath = path; }

ViewState& Window::state() { return impl_->state; }

Status Window::setSetting(std::string_view name, std::string_view value, bool ofB) {
  return impl_->state.set(name, value, ofB);
}

void Window::setPaused(bool paused) { impl_->state.paused = paused; }
void Window::singleStep() { impl_->stepOnce = true; }

void Window::setCameraMode(CameraMode mode) { impl_->setMode(mode); }

Status Window::screenshot(std::filesystem::path& written) {
  Impl& m = *impl_;
  std::error_code ec;
  std::filesystem::create_directories(m.options.out, ec);
  if (ec) {
    return Status::error(ErrorCode::Io, fmt::format("{}: cannot create the screenshot folder: {}",
                                                    m.options.out.string(), ec.message()));
  }
  // The picture of the current state, rendered once more offscreen and read back.
  if (Status st = m.loop->finish({}); !st) {
    return st;
  }
  std::vector<std::uint8_t> rgba;
  const int frame = m.framesRendered;
  const auto done = [&](int f, const std::vector<std::uint8_t>& pixels, const FrameTimes&) {
    if (f == frame && !pixels.empty()) {
      rgba = pixels;
    }
  };
  const bool wasPaused = m.state.paused;
  m.state.paused = true;  // the same frame of the shot again
  const harness::FrameState fs = m.nextState();
  m.state.paused = wasPaused;
  if (Status st = m.loop->renderFrame(0, frame, fs, m.state, done); !st) {
    return st;
  }
  if (Status st = m.loop->finish(done); !st) {
    return st;
  }
  const std::filesystem::path base = m.options.out / fmt::format("screenshot_{:04d}", m.screenshots++);
  written = base;
  written += ".png";
  std::filesystem::path settings = base;
  settings += ".json";
  if (Status st = writePicture(written, rgba, static_cast<int>(m.loop->renderer().width()),
                               static_cast<int>(m.loop->renderer().height()));
      !st) {
    return st;
  }
  return writeViewSettings(settings, m.state);
}

Status Window::switchScene(const harness::SourceSpec& spec) {
  Impl& m = *impl_;
  if (Status st = m.loop->finish({}); !st) {
    return st;
  }
  if (Status st = m.loop->openScene(spec); !st) {
    return st;
  }
  m.sceneChanged();
  return {};
}

void Window::requestSize(int width, int height) { glfwSetWindowSize(impl_->window, width, height); }
int Window::framesRendered() const { return impl_->framesRendered; }
int Window::swapchainRecreations() const { return impl_->recreations; }
FrameLoop& Window::loop() { return *impl_->loop; }
const FrameTimes& Window::lastTimes() const { return impl_->last; }

Status runWindow(const ViewOptions& options, int closeAfter) {
  std::unique_ptr<Window> window;
  if (Status st = Window::create(options, window); !st) {
    return st;
  }
  bool open = true;
  // Frame time as a person sees it: wall clock between presents, after the first few frames.
  constexpr int kWarmUp = 3;
  auto t0 = std::chrono::steady_clock::now();
  while (open) {
    if (window->framesRendered() == kWarmUp) {
      t0 = std::chrono::steady_clock::now();
    }
    if (closeAfter > 0 && window->framesRendered() == closeAfter - 1) {
      std::error_code ec;
      std::filesystem::create_directories(options.out, ec);
      window->windowShot(options.out / "window.png");
    }
    if (Status st = window->step(open); !st) {
      return st;
    }
    if (closeAfter > 0 && window->framesRendered() >= closeAfter) {
      break;
    }
  }
  const int timed = window->framesRendered() - kWarmUp;
  if (timed > 0 && !options.quiet) {
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / timed;
    const FrameTimes& t = window->lastTimes();
    fmt::print(
        "tsao view: {} frames, {:.1f} ms a frame ({:.1f} fps); last GPU ms: g-buffer {:.2f}, tsao {:.2f}, "
        "composite {:.2f}\n",
        window->framesRendered(), ms, 1000.0 / ms, t.gbuffer + t.layer, t.tsaoA + t.tsaoB, t.composite);
  }
  if (!window->loop().validationMessages().empty()) {
    return Status::error(ErrorCode::Device, fmt::format("{} validation message(s); the first: {}",
                                                        window->loop().validationMessages().size(),
                                                        window->loop().validationMessages().front()));
  }
  return {};
}

}  // namespace tsao::viewer
