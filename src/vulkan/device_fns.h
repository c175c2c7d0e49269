// The device-level Vulkan functions the context calls, loaded through the caller's
// vkGetDeviceProcAddr so that any loader works.
#ifndef TSAO_VULKAN_DEVICE_FNS_H
#define TSAO_VULKAN_DEVICE_FNS_H

#include <vulkan/vulkan.h>

namespace tsao::vk {

// (A table set by hand, one row of functions a line; clang-format would stair-step it.)
// clang-format off
#define TSAO_VK_DEVICE_FUNCTIONS(X)                                                                        \
  X(vkCreateImage) X(vkDestroyImage) X(vkCreateImageView) X(vkDestroyImageView) X(vkGetImageMemoryRequirements) \
  X(vkAllocateMemory) X(vkFreeMemory) X(vkBindImageMemory) X(vkBindBufferMemory) X(vkCreateBuffer)            \
  X(vkDestroyBuffer) X(vkGetBufferMemoryRequirements) X(vkMapMemory) X(vkUnmapMemory) X(vkCreateSampler)      \
  X(vkDestroySampler) X(vkCreateShaderModule) X(vkDestroyShaderModule) X(vkCreateDescriptorSetLayout)        \
  X(vkDestroyDescriptorSetLayout) X(vkCreatePipelineLayout) X(vkDestroyPipelineLayout)                       \
  X(vkCreateComputePipelines) X(vkDestroyPipeline) X(vkCreateQueryPool) X(vkDestroyQueryPool)                 \
  X(vkGetQueryPoolResults) X(vkCmdBindPipeline) X(vkCmdDispatch) X(vkCmdPipelineBarrier)                      \
  X(vkCmdPushConstants) X(vkCmdUpdateBuffer) X(vkCmdFillBuffer) X(vkCmdResetQueryPool) X(vkCmdWriteTimestamp) \
  X(vkCmdPushDescriptorSetKHR)
// clang-format on

struct DeviceFns {
#define TSAO_VK_DECLARE(name) PFN_##name name = nullptr;
  TSAO_VK_DEVICE_FUNCTIONS(TSAO_VK_DECLARE)
#undef TSAO_VK_DECLARE
};

}  // namespace tsao::vk

#endif
