// The viewer's size-independent Vulkan objects: the G-buffer's render pass and raster
// pipeline, and the composite's compute pipeline, with the formats and push constants they
// are built for (renderer.cpp records with them).
#ifndef TSAO_VIEWER_RASTER_PIPELINES_H
#define TSAO_VIEWER_RASTER_PIPELINES_H

#include <vulkan/vulkan.h>

#include <cstdint>

#include "tsao/tsao.h"

namespace tsao::viewer {

// The G-buffer's colour attachments: motion (uv_prev - uv), view-space normals, moving mask.
constexpr VkFormat kMotionFormat = VK_FORMAT_R16G16_SFLOAT;
constexpr VkFormat kNormalFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
constexpr VkFormat kMaskFormat = VK_FORMAT_R8_UINT;

struct DrawPush {
  std::uint32_t object;
  float width;
  float height;
};

struct CompositePush {
  std::int32_t view;
  std::int32_t split;
  float farDepth;
  float mipLevels;
  std::int32_t debugShift;  // A's debug images are at 1 / 2^this of the frame's size (half resolution: 1)
};

struct RasterPipelines {
  VkRenderPass renderPass = VK_NULL_HANDLE;
  VkDescriptorSetLayout drawSetLayout = VK_NULL_HANDLE;
  VkPipelineLayout drawLayout = VK_NULL_HANDLE;
  VkPipeline drawPipeline = VK_NULL_HANDLE;
  VkDescriptorSetLayout compositeSetLayout = VK_NULL_HANDLE;
  VkPipelineLayout compositeLayout = VK_NULL_HANDLE;
  VkPipeline compositePipeline = VK_NULL_HANDLE;

  // Builds all of them for a depth attachment of `depthFormat` (reversedDepth: nearer is
  // greater). On failure what was built stays for destroy().
  Status create(VkDevice device, VkFormat depthFormat, bool reversedDepth);
  void destroy(VkDevice device);
};

}  // namespace tsao::viewer

#endif
