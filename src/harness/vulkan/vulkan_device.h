// A headless Vulkan device for the harness and the tests: instance (optionally with the
// Khronos validation layer and synchronization validation, every message counted), one
// device with VK_KHR_push_descriptor, a compute queue, and helpers to upload and read back
// images.
#ifndef TSAO_HARNESS_VULKAN_DEVICE_H
#define TSAO_HARNESS_VULKAN_DEVICE_H

#include <vulkan/vulkan.h>

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tsao/tsao.h"

namespace tsao::harness {

struct VulkanDeviceOptions {
  bool validation = false;  // Khronos validation + synchronization validation
  int deviceIndex = -1;     // -1: the first device with the features tsao needs
  // For a renderer (tsao view): a queue family with graphics as well as compute, these extra
  // instance extensions (a window system's surface), and VK_KHR_swapchain on the device.
  bool graphics = false;
  std::vector<std::string> instanceExtensions;
  bool swapchain = false;
};

struct VulkanDeviceInfo {
  std::string name;
  std::string type;    // "discrete GPU", "integrated GPU", "CPU", ...
  std::string driver;  // the driver's name and version (VkPhysicalDeviceDriverProperties)
  std::uint32_t apiVersion = 0;
  bool suitable = false;
  std::string whyNot;  // when not suitable
};

// Lists the physical devices and whether tsao can use each. Fails with install advice when the
// loader finds none.
Status listVulkanDevices(std::vector<VulkanDeviceInfo>& out);

// "Vulkan: WHAT failed (VkResult N)": the harness's and the viewer's message for a failed call.
std::string vkFail(VkResult r, std::string_view what);

// Records a copy of mip `level` of `image` (in `layout`, and left in it) into `buffer`, with the
// barriers that make earlier writes of any stage visible to the copy and the copy visible to
// the host, which may read `buffer` once the command buffer's fence has signalled.
void recordCopyToHost(VkCommandBuffer cmd, VkImage image, VkFormat format, std::uint32_t w, std::uint32_t h,
                      VkImageLayout layout, VkBuffer buffer, std::uint32_t level = 0);

// Whether `format` has a depth (and maybe a stencil) aspect; the aspects its image holds.
bool isDepthFormat(VkFormat format);
VkImageAspectFlags imageAspects(VkFormat format);

// A buffer of the harness: device-local, or host-visible and mapped.
struct DeviceBuffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;  // host-visible buffers only
};

// A device-local image of the harness, with a view (of the depth aspect for depth formats).
struct DeviceImage {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
};

class VulkanDevice {
 public:
  static Status create(const VulkanDeviceOptions& options, std::unique_ptr<VulkanDevice>& out);
  ~VulkanDevice();

  VkInstance instance() const;
  VkPhysicalDevice physicalDevice() const;
  VkDevice device() const;
  std::uint32_t queueFamily() const;
  VkQueue queue() const;
  // Images and buffers made by createImage and createBuffer and not yet destroyed: the same
  // before and after work that should leave nothing behind.
  std::int64_t liveAllocations() const;
  const std::string& deviceName() const;
  // Whether the device can use `format` as an optimally tiled image with `features`.
  bool supportsFormat(VkFormat format, VkFormatFeatureFlags features) const;

  // Validation messages (warnings and errors) seen so far, and clearing them.
  const std::vector<std::string>& validationMessages() const;
  void clearValidationMessages();

  // Creates an image with the given usage (TRANSFER_SRC | TRANSFER_DST are added) in `layout`.
  Status createImage(std::uint32_t w, std::uint32_t h, VkFormat format, VkImageUsageFlags usage, VkImageLayout layout,
                     DeviceImage& out);
  void destroyImage(DeviceImage& image);
  // A buffer of `size` bytes; host-visible (and mapped) or device-local, with `bytes` (if any)
  // copied in through the staging buffer.
  Status createBuffer(VkDeviceSize size, VkBufferUsageFlags usage, bool hostVisible, DeviceBuffer& out,
                      const void* bytes = nullptr);
  void destroyBuffer(DeviceBuffer& buffer);
  // Writes `bytes` (tightly packed texels) into the image, leaving it in `layout`.
  Status upload(DeviceImage& image, const void* bytes, std::size_t size, VkImageLayout layout);
  // Reads mip level `level` of any image of ours or tsao's (layout given) as floats, one
  // float per channel; formats R32F, RG32F, RGBA32F, R16F, RG16F, RGBA16F, R8 are converted.
  Status readback(VkImage image, VkFormat format, std::uint32_t w, std::uint32_t h, VkImageLayout layout,
                  std::vector<float>& out, std::uint32_t level = 0);
  // Records with `body` into a fresh command buffer, submits it and waits.
  Status submit(const std::function<void(VkCommandBuffer)>& body);

 private:
  VulkanDevice();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tsao::harness

#endif
