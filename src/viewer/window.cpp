#include "viewer/window.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <fmt/format.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include "harness/run/configurations.h"
#include "harness/sources/gltf_scene.h"

namespace tsao::viewer {
namespace {

// Dear ImGui's Vulkan backend reports through this; tsao's checks are its own.
VkResult gImGuiResult = VK_SUCCESS;
void onImGuiResult(VkResult r) {
  if (r != VK_SUCCESS) {
    gImGuiResult = r;
  }
}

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

}  // namespace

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

  ~Impl() {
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

  void destroySwapchain() {
    for (VkFramebuffer f : framebuffers) vkDestroyFramebuffer(device, f, nullptr);
    for (VkImageView v : views) vkDestroyImageView(device, v, nullptr);
    for (VkSemaphore s : rendered) vkDestroySemaphore(device, s, nullptr);
    framebuffers.clear();
    views.clear();
    rendered.clear();
    images.clear();
    if (swapchain) vkDestroySwapchainKHR(device, swapchain, nullptr);
    swapchain = VK_NULL_HANDLE;
  }

  Status chooseFormat() {
    std::uint32_t n = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(loop->device().physicalDevice(), surface, &n, nullptr);
    std::vector<VkSurfaceFormatKHR> formats(n);
    vkGetPhysicalDeviceSurfaceFormatsKHR(loop->device().physicalDevice(), surface, &n, formats.data());
    if (formats.empty()) {
      return Status::error(ErrorCode::Device, "Vulkan: the window's surface has no formats");
    }
    surfaceFormat = formats[0];
    for (const VkSurfaceFormatKHR& f : formats) {  // UNORM: the picture is already display-ready
      if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) {
        surfaceFormat = f;
        break;
      }
    }
    return {};
  }

  Status createUiPass() {
    // The panel is drawn over the blitted picture: load it, end ready to present.
    VkAttachmentDescription a{};
    a.format = surfaceFormat.format;
    a.samples = VK_SAMPLE_COUNT_1_BIT;
    a.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    a.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    a.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    a.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = 1;
    sub.pColorAttachments = &ref;
    VkSubpassDependency dep{};
    dep.srcSubpass = VK_SUBPASS_EXTERNAL;
    dep.dstSubpass = 0;
    dep.srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;  // the blit, and its layout transition
    dep.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    dep.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dep.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    ci.attachmentCount = 1;
    ci.pAttachments = &a;
    ci.subpassCount = 1;
    ci.pSubpasses = &sub;
    ci.dependencyCount = 1;
    ci.pDependencies = &dep;
    if (VkResult r = vkCreateRenderPass(device, &ci, nullptr, &uiPass); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateRenderPass"));
    }
    return {};
  }

  Status createSwapchain() {
    VkSurfaceCapabilitiesKHR caps;
    vkGetPhysicalDeviceSurfaceCapabilitiesKHR(loop->device().physicalDevice(), surface, &caps);
    int fw = 0;
    int fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    extent = caps.currentExtent.width != UINT32_MAX
                 ? caps.currentExtent
                 : VkExtent2D{static_cast<std::uint32_t>(fw), static_cast<std::uint32_t>(fh)};
    extent.width = std::clamp(extent.width, caps.minImageExtent.width, caps.maxImageExtent.width);
    extent.height = std::clamp(extent.height, caps.minImageExtent.height, caps.maxImageExtent.height);
    if (extent.width == 0 || extent.height == 0) {
      return {};  // minimized: nothing to draw into
    }
    minImages = std::max(2u, caps.minImageCount);
    std::uint32_t count = caps.maxImageCount > 0 ? std::min(minImages + 1, caps.maxImageCount) : minImages + 1;
    if ((caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT) == 0) {
      return Status::error(ErrorCode::Device,
                           "Vulkan: the window's swapchain images cannot be blitted to (no TRANSFER_DST usage)");
    }
    VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    ci.surface = surface;
    ci.minImageCount = count;
    ci.imageFormat = surfaceFormat.format;
    ci.imageColorSpace = surfaceFormat.colorSpace;
    ci.imageExtent = extent;
    ci.imageArrayLayers = 1;
    ci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                    (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT);  // windowShot
    canReadScreen = (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;
    ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ci.preTransform = caps.currentTransform;
    ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    ci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always there; vsync
    ci.clipped = VK_TRUE;
    if (VkResult r = vkCreateSwapchainKHR(device, &ci, nullptr, &swapchain); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateSwapchainKHR"));
    }
    vkGetSwapchainImagesKHR(device, swapchain, &count, nullptr);
    images.resize(count);
    vkGetSwapchainImagesKHR(device, swapchain, &count, images.data());
    for (VkImage im : images) {
      VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
      vi.image = im;
      vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
      vi.format = surfaceFormat.format;
      vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      VkImageView v = VK_NULL_HANDLE;
      if (VkResult r = vkCreateImageView(device, &vi, nullptr, &v); r != VK_SUCCESS) {
        return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateImageView"));
      }
      views.push_back(v);
      VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
      fi.renderPass = uiPass;
      fi.attachmentCount = 1;
      fi.pAttachments = &v;
      fi.width = extent.width;
      fi.height = extent.height;
      fi.layers = 1;
      VkFramebuffer fb = VK_NULL_HANDLE;
      if (VkResult r = vkCreateFramebuffer(device, &fi, nullptr, &fb); r != VK_SUCCESS) {
        return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateFramebuffer"));
      }
      framebuffers.push_back(fb);
      VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
      VkSemaphore s = VK_NULL_HANDLE;
      if (VkResult r = vkCreateSemaphore(device, &si, nullptr, &s); r != VK_SUCCESS) {
        return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateSemaphore"));
      }
      rendered.push_back(s);
    }
    return {};
  }

  // A new swapchain (the window's size changed, or the old one is out of date) and the renderer
  // at the new size; tsao's history starts over, as resize() says.
  Status recreate() {
    if (Status st = loop->finish({}); !st) {
      return st;
    }
    vkDeviceWaitIdle(device);
    destroySwapchain();
    if (Status st = createSwapchain(); !st) {
      return st;
    }
    needRecreate = false;
    ++recreations;
    if (swapchain == VK_NULL_HANDLE) {
      return {};
    }
    if (imguiStarted) {
      ImGui_ImplVulkan_SetMinImageCount(minImages);
    }
    if (extent.width != loop->renderer().width() || extent.height != loop->renderer().height()) {
      if (Status st = loop->renderer().resize(extent.width, extent.height); !st) {
        return st;
      }
    }
    return {};
  }

  Status startImGui() {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the working folder
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForVulkan(window, true);
    const VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    pi.maxSets = 16;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = sizes;
    if (VkResult r = vkCreateDescriptorPool(device, &pi, nullptr, &uiPool); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateDescriptorPool"));
    }
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = instance;
    info.PhysicalDevice = loop->device().physicalDevice();
    info.Device = device;
    info.QueueFamily = loop->device().queueFamily();
    info.Queue = loop->device().queue();
    info.DescriptorPool = uiPool;
    info.MinImageCount = minImages;
    info.ImageCount = static_cast<std::uint32_t>(std::max<std::size_t>(images.size(), minImages));
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = onImGuiResult;
    if (!ImGui_ImplVulkan_Init(&info, uiPass)) {
      return Status::error(ErrorCode::Device, "Dear ImGui: the Vulkan backend did not start");
    }
    imguiStarted = true;
    if (Status st = loop->device().submit([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); }); !st) {
      return st;
    }
    ImGui_ImplVulkan_DestroyFontUploadObjects();
    return {};
  }

  void sceneChanged() {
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

  // --- input and the panel ------------------------------------------------------------------

  // Flying starts from where the shot's camera is now.
  void setMode(CameraMode next) {
    if (next == CameraMode::Fly && mode != CameraMode::Fly) {
      fly = Fly::from(loop->scene().camera(shotFrame));
    }
    mode = next;
  }

  // GLFW's key state (Dear ImGui 1.86 names only a few keys), and presses since the last frame.
  std::map<int, bool> keyWasDown;
  bool down(int key) const { return glfwGetKey(window, key) == GLFW_PRESS; }
  bool pressed(int key) {
    const bool now = down(key);
    const bool before = keyWasDown[key];
    keyWasDown[key] = now;
    return now && !before;
  }

  bool keys(float dt) {  // true when F12 asked for a screenshot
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

  // The settings of one configuration, every row from the settings table.
  void settingsPanel(bool ofB) {
    const Settings& s = ofB ? *state.b : state.a;
    for (const SettingInfo& info : settingsTable()) {
      const std::string name(info.name);
      const std::string label = name + (ofB ? "##b" : "##a");
      const std::string value = getSetting(s, info.name);
      std::string changed;
      if (info.isBool) {
        bool b = value == "true";
        if (ImGui::Checkbox(label.c_str(), &b)) {
          changed = b ? "true" : "false";
        }
      } else if (!info.choices.empty()) {
        if (ImGui::BeginCombo(label.c_str(), value.c_str())) {
          for (std::string_view c : info.choices) {
            if (ImGui::Selectable(std::string(c).c_str(), c == value)) {
              changed = std::string(c);
            }
          }
          ImGui::EndCombo();
        }
      } else if (info.isInt) {
        int i = std::stoi(value);
        if (ImGui::InputInt(label.c_str(), &i)) {
          changed = std::to_string(i);
        }
      } else {
        float f = std::stof(value);
        if (ImGui::DragFloat(label.c_str(), &f, std::max(std::abs(f) * 0.01f, 0.001f), 0.0f, 0.0f, "%.4g")) {
          changed = fmt::format("{}", f);
        }
      }
      if (ImGui::IsItemHovered()) {
        ImGui::SetTooltip("%s", std::string(info.help).c_str());
      }
      if (!changed.empty()) {
        Status st = state.set(info.name, changed, ofB);
        message = st ? std::string() : st.message();
      }
    }
  }

  void presetCombo(const char* label, int& chosen, bool ofB) {
    const std::string shownText = chosen >= 0 ? std::string(presetNames[static_cast<std::size_t>(chosen)]) : "(custom)";
    if (ImGui::BeginCombo(label, shownText.c_str())) {
      for (std::size_t i = 0; i < presetNames.size(); ++i) {
        if (ImGui::Selectable(std::string(presetNames[i]).c_str(), static_cast<int>(i) == chosen)) {
          chosen = static_cast<int>(i);
          const Settings& p = harness::comparePresets()[i].settings;
          if (ofB) {
            state.b = p;
          } else {
            state.a = p;
          }
        }
      }
      ImGui::EndCombo();
    }
  }

  // The last frame's times into the panel's plots (200 frames of each series).
  void pushTimes(const FrameTimes& t) {
    last = t;
    const double values[kSeries] = {t.gbuffer, t.tsaoA + t.tsaoB, t.composite, t.total};
    for (int i = 0; i < kSeries; ++i) {
      history[i].push_back(static_cast<float>(values[i]));
      if (history[i].size() > 200) {
        history[i].pop_front();
      }
    }
  }

  // Records, after the picture: its blit to swapchain image `image` (`target`), the panel over
  // it and, with `readScreen`, the window's copy for windowShot.
  void recordToScreen(VkCommandBuffer cmd, VkImage target, std::uint32_t image, bool readScreen) {
    // The swapchain image: whatever it held is replaced by the picture (UNDEFINED), blitted as a
    // transfer destination, then a colour attachment for the panel, then presented.
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.srcAccessMask = 0;
    b.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = target;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr,
                         1, &b);
    const harness::DeviceImage& pic = loop->renderer().picture();
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.srcOffsets[1] = {static_cast<std::int32_t>(pic.width), static_cast<std::int32_t>(pic.height), 1};
    blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.dstOffsets[1] = {static_cast<std::int32_t>(extent.width), static_cast<std::int32_t>(extent.height), 1};
    vkCmdBlitImage(cmd, pic.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                   1, &blit, VK_FILTER_NEAREST);
    b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b.newLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0, 0,
                         nullptr, 0, nullptr, 1, &b);
    VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rp.renderPass = uiPass;
    rp.framebuffer = framebuffers[image];
    rp.renderArea = {{0, 0}, extent};
    vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
    vkCmdEndRenderPass(cmd);
    if (readScreen) {  // the whole window, panel included, for windowShot
      harness::recordCopyToHost(cmd, target, surfaceFormat.format, extent.width, extent.height,
                                VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, screenBuffer.buffer);
    }
  }

  // Presents swapchain image `image` once its frame is rendered; an out-of-date swapchain is
  // recreated at the next step.
  Status presentImage(std::uint32_t image) {
    VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &rendered[image];
    pi.swapchainCount = 1;
    pi.pSwapchains = &swapchain;
    pi.pImageIndices = &image;
    const VkResult r = vkQueuePresentKHR(loop->device().queue(), &pi);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) {
      needRecreate = true;
    } else if (r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkQueuePresentKHR"));
    }
    return {};
  }

  // Writes the window shot that windowShot() asked for, from this frame's copy of the screen.
  Status saveWindowShot(bool readScreen, const FrameLoop::Done& done) {
    const std::filesystem::path path = windowShotPath;
    windowShotPath.clear();
    if (!readScreen) {
      return Status::error(ErrorCode::Device,
                           "Vulkan: this window's swapchain images cannot be read back (no TRANSFER_SRC usage)");
    }
    if (Status st = loop->finish(done); !st) {
      return st;
    }
    const auto* p = static_cast<const std::uint8_t*>(screenBuffer.mapped);
    std::vector<std::uint8_t> rgba(p, p + screenBuffer.size);
    if (surfaceFormat.format == VK_FORMAT_B8G8R8A8_UNORM || surfaceFormat.format == VK_FORMAT_B8G8R8A8_SRGB) {
      for (std::size_t i = 0; i + 3 < rgba.size(); i += 4) {
        std::swap(rgba[i], rgba[i + 2]);
      }
    }
    return writePicture(path, rgba, static_cast<int>(extent.width), static_cast<int>(extent.height));
  }

  void panel() {
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(440, std::min(560.0f, static_cast<float>(extent.height) - 16.0f)),
                             ImGuiCond_FirstUseEver);
    ImGui::Begin("tsao");
    ImGui::Text("%s  %ux%u  frame %d", loop->device().deviceName().c_str(), extent.width, extent.height, shotFrame);
    const auto& modes = viewModeNames();
    const std::string current(modes[static_cast<std::size_t>(state.view)]);
    if (ImGui::BeginCombo("view", current.c_str())) {
      for (std::size_t i = 0; i < modes.size(); ++i) {
        if (ImGui::Selectable(std::string(modes[i]).c_str(), static_cast<std::size_t>(state.view) == i)) {
          state.view = static_cast<ViewMode>(i);
        }
      }
      ImGui::EndCombo();
    }
    ImGui::Checkbox("paused (P)", &state.paused);
    ImGui::SameLine();
    if (ImGui::Button("step (N)")) {
      stepOnce = true;
    }
    ImGui::SameLine();
    bool flying = mode == CameraMode::Fly;
    if (ImGui::Checkbox("fly (Tab)", &flying)) {
      setMode(flying ? CameraMode::Fly : CameraMode::Shot);
    }
    if (ImGui::Button("screenshot (F12)")) {
      std::filesystem::path p;
      Status st = owner->screenshot(p);
      message = st ? "wrote " + p.string() : st.message();
    }
    // GPU times, and their last two hundred frames as a graph.
    ImGui::Text("GPU ms: g-buffer %.2f  tsao %.2f%s  composite %.2f  frame %.2f", last.gbuffer, last.tsaoA,
                state.b ? fmt::format(" + B {:.2f}", last.tsaoB).c_str() : "", last.composite, last.total);
    if (last.havePasses) {
      const PassTimes& p = last.passesA.passes;
      ImGui::Text("tsao A: csz %.2f  mips %.2f  ao %.2f  blur %.2f", p.csz, p.mips, p.ao, p.blur);
    }
    const char* labels[kSeries] = {"g-buffer", "tsao", "composite", "frame"};
    for (int i = 0; i < kSeries; ++i) {
      const std::vector<float> values(history[i].begin(), history[i].end());
      const std::string overlay = fmt::format("{} {:.2f} ms", labels[i], values.empty() ? 0.0f : values.back());
      ImGui::PlotLines(fmt::format("##times{}", i).c_str(), values.data(), static_cast<int>(values.size()), 0,
                       overlay.c_str(), 0.0f, FLT_MAX, ImVec2(0, 32));
    }
    if (!message.empty()) {
      ImGui::TextColored(ImVec4(1.0f, 0.5f, 0.4f, 1.0f), "%s", message.c_str());
    }
    bool split = state.b.has_value();
    if (ImGui::Checkbox("A/B split", &split)) {
      state.b = split ? std::optional<Settings>(state.a) : std::nullopt;
    }
    if (state.b) {
      ImGui::SameLine();
      ImGui::SliderFloat("##split", &state.split, 0.05f, 0.95f);
    }
    if (ImGui::CollapsingHeader("A: settings", ImGuiTreeNodeFlags_DefaultOpen)) {
      presetCombo("preset##a", presetA, false);
      settingsPanel(false);
    }
    if (state.b && ImGui::CollapsingHeader("B: settings")) {
      presetCombo("preset##b", presetB, true);
      settingsPanel(true);
    }
    ImGui::End();
  }

  // --- a frame ------------------------------------------------------------------------------

  harness::FrameState nextState() {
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

  Window* owner = nullptr;
};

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
        window->framesRendered(), ms, 1000.0 / ms, t.gbuffer, t.tsaoA + t.tsaoB, t.composite);
  }
  if (!window->loop().validationMessages().empty()) {
    return Status::error(ErrorCode::Device, fmt::format("{} validation message(s); the first: {}",
                                                        window->loop().validationMessages().size(),
                                                        window->loop().validationMessages().front()));
  }
  return {};
}

}  // namespace tsao::viewer
