// The harness's Vulkan device: images and buffers, one-off submissions, uploads and readbacks.
#include <algorithm>
#include <cstring>

#include <fmt/format.h>

#include "harness/vulkan/vulkan_device.h"
#include "harness/vulkan/vulkan_device_impl.h"

namespace tsao::harness {
namespace {

std::size_t texelBytes(VkFormat f) {
  switch (f) {
    case VK_FORMAT_R8_UNORM:
    case VK_FORMAT_R8_UINT:
      return 1;
    case VK_FORMAT_R16_SFLOAT:
      return 2;
    case VK_FORMAT_R32_SFLOAT:
    case VK_FORMAT_D32_SFLOAT:
    case VK_FORMAT_D32_SFLOAT_S8_UINT:  // its depth aspect, as a copy lays it out
    case VK_FORMAT_D24_UNORM_S8_UINT:   // the same: 24 bits of depth in 32
    case VK_FORMAT_R16G16_SFLOAT:
    case VK_FORMAT_R16G16_SNORM:
    case VK_FORMAT_R8G8B8A8_SNORM:
    case VK_FORMAT_R8G8B8A8_UNORM:
      return 4;
    case VK_FORMAT_R32G32_SFLOAT:
    case VK_FORMAT_R16G16B16A16_SFLOAT:
      return 8;
    case VK_FORMAT_R32G32B32A32_SFLOAT:
      return 16;
    default:
      return 0;
  }
}

float halfToFloat(std::uint16_t h) {
  std::uint32_t sign = (h >> 15) & 1u;
  std::uint32_t exp = (h >> 10) & 0x1fu;
  std::uint32_t man = h & 0x3ffu;
  float v;
  if (exp == 0) {
    v = static_cast<float>(man) * (1.0f / 16777216.0f);
  } else if (exp == 31) {
    v = man ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
  } else {
    v = std::ldexp(1.0f + static_cast<float>(man) / 1024.0f, static_cast<int>(exp) - 15);
  }
  return sign ? -v : v;
}

}  // namespace

bool VulkanDevice::supportsFormat(VkFormat format, VkFormatFeatureFlags features) const {
  VkFormatProperties p;
  vkGetPhysicalDeviceFormatProperties(impl_->physical, format, &p);
  return (p.optimalTilingFeatures & features) == features;
}

bool isDepthFormat(VkFormat f) {
  return f == VK_FORMAT_D32_SFLOAT || f == VK_FORMAT_D32_SFLOAT_S8_UINT || f == VK_FORMAT_D24_UNORM_S8_UINT ||
         f == VK_FORMAT_D16_UNORM;
}

VkImageAspectFlags imageAspects(VkFormat f) {
  if (f == VK_FORMAT_D32_SFLOAT_S8_UINT || f == VK_FORMAT_D24_UNORM_S8_UINT) {
    return VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT;
  }
  return isDepthFormat(f) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
}

Status VulkanDevice::createBuffer(VkDeviceSize size, VkBufferUsageFlags usage, bool hostVisible, DeviceBuffer& out,
                                  const void* bytes) {
  Impl& m = *impl_;
  out = DeviceBuffer{};
  out.size = size;
  VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  ci.size = size;
  ci.usage = usage | (hostVisible ? 0 : VK_BUFFER_USAGE_TRANSFER_DST_BIT);
  if (VkResult r = vkCreateBuffer(m.device, &ci, nullptr, &out.buffer); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkCreateBuffer"));
  }
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(m.device, out.buffer, &req);
  const VkMemoryPropertyFlags props = hostVisible
                                          ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                          : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
  const int type = m.memoryType(req.memoryTypeBits, props);
  if (type < 0) {
    return Status::error(ErrorCode::Device, "Vulkan: no memory type for a buffer");
  }
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = static_cast<std::uint32_t>(type);
  if (VkResult r = vkAllocateMemory(m.device, &ai, nullptr, &out.memory); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkAllocateMemory"));
  }
  ++m.live;
  if (VkResult r = vkBindBufferMemory(m.device, out.buffer, out.memory, 0); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkBindBufferMemory"));
  }
  if (hostVisible) {
    if (VkResult r = vkMapMemory(m.device, out.memory, 0, VK_WHOLE_SIZE, 0, &out.mapped); r != VK_SUCCESS) {
      out.mapped = nullptr;
      return Status::error(ErrorCode::Device, vkFail(r, "vkMapMemory"));
    }
    if (bytes != nullptr) {
      std::memcpy(out.mapped, bytes, size);
    }
    return {};
  }
  if (bytes == nullptr) {
    return {};
  }
  if (Status st = m.staging(m.up, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT); !st) {
    return st;
  }
  std::memcpy(m.up.mapped, bytes, size);
  const VkBuffer staging = m.up.buffer;
  return submit([&](VkCommandBuffer cmd) {
    VkBufferCopy c{0, 0, size};
    vkCmdCopyBuffer(cmd, staging, out.buffer, 1, &c);
    VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 1, &b, 0, nullptr,
                         0, nullptr);
  });
}

void VulkanDevice::destroyBuffer(DeviceBuffer& b) {
  Impl& m = *impl_;
  vkDeviceWaitIdle(m.device);
  if (b.buffer) vkDestroyBuffer(m.device, b.buffer, nullptr);
  if (b.memory) vkFreeMemory(m.device, b.memory, nullptr);
  if (b.buffer) --m.live;
  b = DeviceBuffer{};
}
const std::string& VulkanDevice::deviceName() const { return impl_->name; }
const std::vector<std::string>& VulkanDevice::validationMessages() const { return impl_->messages; }
void VulkanDevice::clearValidationMessages() { impl_->messages.clear(); }

Status VulkanDevice::submit(const std::function<void(VkCommandBuffer)>& body) {
  Impl& m = *impl_;
  // One command buffer, re-recorded for every submit (submits are synchronous): per-submit
  // allocations would leave the validation layer tracking a new handle every time.
  if (m.cmd == VK_NULL_HANDLE) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = m.pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    if (VkResult r = vkAllocateCommandBuffers(m.device, &ai, &m.cmd); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, vkFail(r, "vkAllocateCommandBuffers"));
    }
  }
  VkCommandBuffer cmd = m.cmd;
  if (VkResult r = vkResetCommandBuffer(cmd, VK_COMMAND_BUFFER_RESET_RELEASE_RESOURCES_BIT); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkResetCommandBuffer"));
  }
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  if (VkResult r = vkBeginCommandBuffer(cmd, &bi); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkBeginCommandBuffer"));
  }
  body(cmd);
  if (VkResult r = vkEndCommandBuffer(cmd); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkEndCommandBuffer"));
  }
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  VkResult r = vkQueueSubmit(m.queue, 1, &si, VK_NULL_HANDLE);
  if (r == VK_SUCCESS) {
    r = vkQueueWaitIdle(m.queue);
  }
  return r == VK_SUCCESS ? Status{} : Status::error(ErrorCode::Device, vkFail(r, "vkQueueSubmit"));
}

Status VulkanDevice::createImage(std::uint32_t w, std::uint32_t h, VkFormat format, VkImageUsageFlags usage,
                                 VkImageLayout layout, DeviceImage& out) {
  Impl& m = *impl_;
  out.format = format;
  out.width = w;
  out.height = h;
  VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ci.imageType = VK_IMAGE_TYPE_2D;
  ci.format = format;
  ci.extent = {w, h, 1};
  ci.mipLevels = 1;
  ci.arrayLayers = 1;
  ci.samples = VK_SAMPLE_COUNT_1_BIT;
  ci.tiling = VK_IMAGE_TILING_OPTIMAL;
  ci.usage = usage | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  if (VkResult r = vkCreateImage(m.device, &ci, nullptr, &out.image); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkCreateImage"));
  }
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(m.device, out.image, &req);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex =
      static_cast<std::uint32_t>(m.memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT));
  if (VkResult r = vkAllocateMemory(m.device, &ai, nullptr, &out.memory); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkAllocateMemory"));
  }
  ++m.live;
  if (VkResult r = vkBindImageMemory(m.device, out.image, out.memory, 0); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkBindImageMemory"));
  }
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = out.image;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vi.format = format;
  // A depth-stencil image's view shows its depth aspect only: what a shader samples.
  vi.subresourceRange = {isDepthFormat(format) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  if (VkResult r = vkCreateImageView(m.device, &vi, nullptr, &out.view); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkFail(r, "vkCreateImageView"));
  }
  return submit([&](VkCommandBuffer cmd) {
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    b.newLayout = layout;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = out.image;
    b.subresourceRange = {imageAspects(format), 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0,
                         nullptr, 1, &b);
  });
}

void VulkanDevice::destroyImage(DeviceImage& im) {
  Impl& m = *impl_;
  vkDeviceWaitIdle(m.device);
  if (im.view) vkDestroyImageView(m.device, im.view, nullptr);
  if (im.image) vkDestroyImage(m.device, im.image, nullptr);
  if (im.memory) vkFreeMemory(m.device, im.memory, nullptr);
  if (im.image) --m.live;
  im = DeviceImage{};
}

namespace {
// The aspect a copy reads or writes: depth for depth formats (stencil is never copied).
VkImageAspectFlags aspectOf(VkFormat f) {
  return isDepthFormat(f) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
}
}  // namespace

Status VulkanDevice::upload(DeviceImage& im, const void* bytes, std::size_t size, VkImageLayout layout) {
  Impl& m = *impl_;
  const std::size_t expect = static_cast<std::size_t>(im.width) * im.height * texelBytes(im.format);
  if (size != expect) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("upload: {} bytes given, the image holds {}", size, expect));
  }
  if (Status st = m.staging(m.up, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT); !st) {
    return st;
  }
  const VkBuffer staging = m.up.buffer;
  std::memcpy(m.up.mapped, bytes, size);
  Status st = submit([&](VkCommandBuffer cmd) {
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.srcAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = im.image;
    b.subresourceRange = {imageAspects(im.format), 0, 1, 0, 1};  // layouts: every aspect
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0,
                         nullptr, 1, &b);
    VkBufferImageCopy c{};
    c.imageSubresource = {aspectOf(im.format), 0, 0, 1};
    c.imageExtent = {im.width, im.height, 1};
    vkCmdCopyBufferToImage(cmd, staging, im.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &c);
    b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b.newLayout = layout;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0,
                         nullptr, 1, &b);
  });
  return st;
}

void recordCopyToHost(VkCommandBuffer cmd, VkImage image, VkFormat format, std::uint32_t w, std::uint32_t h,
                      VkImageLayout layout, VkBuffer buffer, std::uint32_t level) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  b.oldLayout = layout;
  b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {imageAspects(format), level, 1, 0, 1};  // layouts: every aspect
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &b);
  VkBufferImageCopy c{};
  c.imageSubresource = {aspectOf(format), level, 0, 1};
  c.imageExtent = {w, h, 1};
  vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &c);
  b.srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  b.newLayout = layout;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &b);
  VkMemoryBarrier hb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  hb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  hb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &hb, 0, nullptr, 0,
                       nullptr);
}

Status VulkanDevice::readback(VkImage image, VkFormat format, std::uint32_t w, std::uint32_t h, VkImageLayout layout,
                              std::vector<float>& out, std::uint32_t level) {
  Impl& m = *impl_;
  const std::size_t tb = texelBytes(format);
  if (tb == 0) {
    return Status::error(ErrorCode::Unsupported, "readback: unsupported format");
  }
  const std::size_t size = static_cast<std::size_t>(w) * h * tb;
  if (Status st = m.staging(m.down, size, VK_BUFFER_USAGE_TRANSFER_DST_BIT); !st) {
    return st;
  }
  const VkBuffer staging = m.down.buffer;
  void* mapped = m.down.mapped;
  Status st = submit([&](VkCommandBuffer cmd) { recordCopyToHost(cmd, image, format, w, h, layout, staging, level); });
  if (st) {
    const auto* p = static_cast<const std::uint8_t*>(mapped);
    const std::size_t texels = static_cast<std::size_t>(w) * h;
    switch (format) {
      case VK_FORMAT_R8_UNORM:
        out.resize(texels);
        for (std::size_t i = 0; i < texels; ++i) out[i] = p[i] / 255.0f;
        break;
      case VK_FORMAT_R8_UINT:
        out.resize(texels);
        for (std::size_t i = 0; i < texels; ++i) out[i] = p[i];
        break;
      case VK_FORMAT_R8G8B8A8_UNORM:
        out.resize(4 * texels);
        for (std::size_t i = 0; i < 4 * texels; ++i) out[i] = p[i] / 255.0f;
        break;
      case VK_FORMAT_D24_UNORM_S8_UINT: {
        out.resize(texels);
        const auto* wp = reinterpret_cast<const std::uint32_t*>(p);
        for (std::size_t i = 0; i < texels; ++i) out[i] = static_cast<float>(wp[i] & 0xFFFFFFu) / 16777215.0f;
        break;
      }
      case VK_FORMAT_R16G16_SNORM: {  // -32768 and -32767 both read -1, as Vulkan unpacks them
        out.resize(size / 2);
        const auto* sp = reinterpret_cast<const std::int16_t*>(p);
        for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::max(static_cast<float>(sp[i]) / 32767.0f, -1.0f);
        break;
      }
      case VK_FORMAT_R16_SFLOAT:
      case VK_FORMAT_R16G16_SFLOAT:
      case VK_FORMAT_R16G16B16A16_SFLOAT: {
        out.resize(size / 2);
        const auto* hp = reinterpret_cast<const std::uint16_t*>(p);
        for (std::size_t i = 0; i < out.size(); ++i) out[i] = halfToFloat(hp[i]);
        break;
      }
      default:
        out.resize(size / 4);
        std::memcpy(out.data(), p, size);
        break;
    }
  }
  return st;
}

}  // namespace tsao::harness
