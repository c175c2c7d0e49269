// The viewer's size-independent Vulkan objects: the G-buffer's render pass and raster
// pipeline, and the composite's compute pipeline, with the formats and push constants they
// are built for (renderer.cpp records with them).
#ifndef TSAO_VIEWER_RASTER_PIPELINES_H
#define TSAO_VIEWER_RASTER_PIPELINES_H

#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "harness/scene/gbuffer.h"
#include "tsao/tsao.h"

namespace tsao::viewer {

// The G-buffer's colour attachments: motion (uv_prev - uv), view-space normals, moving mask.
constexpr VkFormat kMotionFormat = VK_FORMAT_R16G16_SFLOAT;
constexpr VkFormat kNormalFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
constexpr VkFormat kMaskFormat = VK_FORMAT_R8_UINT;

// One object's constants, as gbuffer.vert reads them (std430; checked against the shader's
// SPIR-V by ViewerShaders.MatchTheStructsAndTheDispatchOfTheCpp).
struct ObjectData {
  glm::mat4 clip;
  glm::mat4 prevClip;
  glm::mat4 view;
  glm::mat4 normalToView;
  glm::vec4 flags;
};

// The push constants of gbuffer.vert/.frag and composite.comp (the same check).
struct DrawPush {
  std::uint32_t object;
  float width;
  float height;
};

// The second depth layer's pass (gbuffer_layer.frag): DrawPush's fields, then the first layer's
// depth conversion, the separation and the background value.
struct LayerPush {
  std::uint32_t object;
  float width;
  float height;
  float p22;
  float p32;
  float separation;
  float farDepth;
};

struct CompositePush {
  std::int32_t view;
  std::int32_t split;
  float farDepth;
  float mipLevels;
  std::int32_t debugShift;  // A's debug images are at 1 / 2^this of the frame's size (half resolution: 1)
  std::int32_t band;        // the G-buffer's guard band: picture pixel p is its p + band
  std::int32_t chainBand;   // A's CSZ chain's band (half resolution: half the band, rounded up)
};

struct RasterPipelines;

// One frame's raster passes (raster_record.cpp): the G-buffer's size (its guard band included),
// each object's vertex buffer and count, this frame's ObjectData buffer, the background depth.
struct RasterFrame {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  struct Object {
    VkBuffer vertices;
    std::uint32_t vertexCount;
  };
  std::vector<Object> objects;
  VkBuffer objectData = VK_NULL_HANDLE;
  float farDepth = 1.0f;
  PFN_vkCmdPushDescriptorSetKHR pushDescriptors = nullptr;
};
// The G-buffer's render pass into `framebuffer` (motion, normals, mask, depth).
void recordGBufferPass(VkCommandBuffer cmd, const RasterPipelines& raster, const RasterFrame& frame,
                       VkFramebuffer framebuffer);
// The second depth layer's pass into `framebuffer`: every object again, depth only, keeping the
// nearest fragments at least `separation` behind `firstDepth` (the G-buffer pass's depth, in
// DEPTH_STENCIL_READ_ONLY_OPTIMAL) under `projection`.
void recordLayerPass(VkCommandBuffer cmd, const RasterPipelines& raster, const RasterFrame& frame,
                     VkFramebuffer framebuffer, VkImageView firstDepth, const glm::mat4& projection, float separation);

// Each object's constants (object 0 the static scene, i + 1 mover i) for the frame `state`.
void writeObjectData(ObjectData* out, std::size_t objects, const harness::FrameState& state);

// The viewer's SPIR-V, embedded at build time, for the boundary test.
enum class ViewerShader { GbufferVert, GbufferFrag, GbufferLayerVert, GbufferLayerFrag, Composite };
std::span<const std::uint32_t> viewerSpirv(ViewerShader s);

struct RasterPipelines {
  VkRenderPass renderPass = VK_NULL_HANDLE;
  VkDescriptorSetLayout drawSetLayout = VK_NULL_HANDLE;
  VkPipelineLayout drawLayout = VK_NULL_HANDLE;
  VkPipeline drawPipeline = VK_NULL_HANDLE;
  // The second depth layer's pass: a depth-only render pass and its pipeline.
  VkRenderPass layerPass = VK_NULL_HANDLE;
  VkDescriptorSetLayout layerSetLayout = VK_NULL_HANDLE;
  VkPipelineLayout layerLayout = VK_NULL_HANDLE;
  VkPipeline layerPipeline = VK_NULL_HANDLE;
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
