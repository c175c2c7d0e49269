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
#include <vector>

#include "tsao/tsao.h"

namespace tsao::harness {

struct VulkanDeviceOptions {
  bool validation = false;  // Khronos validation + synchronization validation
  int deviceIndex = -1;     // -1: the first device with the features tsao needs
};

struct VulkanDeviceInfo {
  std::string name;
  std::string type;  // "discrete GPU", "integrated GPU", "CPU", ...
  std::uint32_t apiVersion = 0;
  bool suitable = false;
  std::string whyNot;  // when not suitable
};

// Lists the physical devices and whether tsao can use each. Fails with install advice when the
// loader finds none.
Status listVulkanDevices(std::vector<VulkanDeviceInfo>& out);

// A device-local image of the harness, with a view.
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
  const std::string& deviceName() const;

  // Validation messages (warnings and errors) seen so far, and clearing them.
  const std::vector<std::string>& validationMessages() const;
  void clearValidationMessages();

  // Creates an image with the given usage (TRANSFER_SRC | TRANSFER_DST are added) in `layout`.
  Status createImage(std::uint32_t w, std::uint32_t h, VkFormat format, VkImageUsageFlags usage, VkImageLayout layout,
                     DeviceImage& out);
  void destroyImage(DeviceImage& image);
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
