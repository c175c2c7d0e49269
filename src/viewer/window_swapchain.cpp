// The window's swapchain, its UI render pass and Dear ImGui's Vulkan backend; each frame's blit
// to the screen and presentation.
#include "viewer/window_impl.h"

#include <fmt/format.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

namespace tsao::viewer {

VkResult gImGuiResult = VK_SUCCESS;
void onImGuiResult(VkResult r) {
  if (r != VK_SUCCESS) {
    gImGuiResult = r;
  }
}

void Window::Impl::destroySwapchain() {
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

Status Window::Impl::chooseFormat() {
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

Status Window::Impl::createUiPass() {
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

Status Window::Impl::createSwapchain() {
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

Status Window::Impl::recreate() {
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

Status Window::Impl::startImGui() {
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

void Window::Impl::recordToScreen(VkCommandBuffer cmd, VkImage target, std::uint32_t image, bool readScreen) {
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
  vkCmdBlitImage(cmd, pic.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                 &blit, VK_FILTER_NEAREST);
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

Status Window::Impl::presentImage(std::uint32_t image) {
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

Status Window::Impl::saveWindowShot(bool readScreen, const FrameLoop::Done& done) {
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

}  // namespace tsao::viewer
