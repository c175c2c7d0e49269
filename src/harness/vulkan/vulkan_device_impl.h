// VulkanDevice's state (internal to src/harness/vulkan/): the handles, the staging buffers and
// the host-visible buffers both vulkan_device.cpp and vulkan_resources.cpp make.
#ifndef TSAO_HARNESS_VULKAN_VULKAN_DEVICE_IMPL_H
#define TSAO_HARNESS_VULKAN_VULKAN_DEVICE_IMPL_H

#include <string>
#include <vector>

#include "harness/vulkan/vulkan_device.h"

namespace tsao::harness {

struct VulkanDevice::Impl {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  std::uint32_t family = 0;
  VkCommandPool pool = VK_NULL_HANDLE;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory{};
  std::string name;
  std::vector<std::string> messages;
  std::int64_t live = 0;  // images and buffers made by createImage / createBuffer, not yet destroyed
  // One host-visible staging buffer per direction, kept and grown as needed: a buffer made and
  // freed per upload costs an allocation every frame, and the validation layer (1.3.239) keeps
  // state for every handle it has seen (the soak test measured 75 KiB a frame with it).
  struct Staging {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    void* mapped = nullptr;
    VkDeviceSize size = 0;
  };
  Staging up, down;

  // VulkanDevice::create's steps (vulkan_device.cpp): the instance with validation and its
  // messenger; the physical device (o.deviceIndex, or the first suitable one) and its queue
  // family; the logical device, its queue and the command pool.
  Status createInstance(const VulkanDeviceOptions& o);
  Status choosePhysicalDevice(const VulkanDeviceOptions& o);
  Status createDevice(const VulkanDeviceOptions& o);

  Status staging(Staging& s, VkDeviceSize size, VkBufferUsageFlags usage) {
    if (s.size >= size) {
      return {};
    }
    release(s);
    if (Status st = buffer(size, usage, s.buffer, s.memory, &s.mapped); !st) {
      return st;
    }
    s.size = size;
    return {};
  }

  void release(Staging& s) {
    if (s.buffer) vkDestroyBuffer(device, s.buffer, nullptr);
    if (s.memory) vkFreeMemory(device, s.memory, nullptr);
    s = Staging{};
  }

  int memoryType(std::uint32_t bits, VkMemoryPropertyFlags want) const {
    for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i) {
      if ((bits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & want) == want) {
        return static_cast<int>(i);
      }
    }
    return -1;
  }

  Status buffer(VkDeviceSize size, VkBufferUsageFlags usage, VkBuffer& b, VkDeviceMemory& m, void** mapped) {
    VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    ci.size = size;
    ci.usage = usage;
    if (VkResult r = vkCreateBuffer(device, &ci, nullptr, &b); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, vkFail(r, "vkCreateBuffer"));
    }
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device, b, &req);
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    int t = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    if (t < 0) {
      return Status::error(ErrorCode::Device, "no host-visible memory");
    }
    ai.memoryTypeIndex = static_cast<std::uint32_t>(t);
    if (VkResult r = vkAllocateMemory(device, &ai, nullptr, &m); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, vkFail(r, "vkAllocateMemory"));
    }
    if (VkResult r = vkBindBufferMemory(device, b, m, 0); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, vkFail(r, "vkBindBufferMemory"));
    }
    if (VkResult r = vkMapMemory(device, m, 0, VK_WHOLE_SIZE, 0, mapped); r != VK_SUCCESS) {
      *mapped = nullptr;
      return Status::error(ErrorCode::Device, vkFail(r, "vkMapMemory"));
    }
    return {};
  }
};

}  // namespace tsao::harness

#endif  // TSAO_HARNESS_VULKAN_VULKAN_DEVICE_IMPL_H
