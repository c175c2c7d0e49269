// tsao view's raster passes, recorded each frame: the G-buffer's and the second depth layer's,
// and the per-object constants they read (raster_pipelines.h).
#include <array>

#include <glm/gtc/matrix_inverse.hpp>

#include "viewer/raster_pipelines.h"

namespace tsao::viewer {
namespace {

// Begins `pass` over the frame's size with `clears`, binds `pipeline`, sets the viewport.
void beginPass(VkCommandBuffer cmd, VkRenderPass pass, VkFramebuffer framebuffer, VkPipeline pipeline,
               const RasterFrame& frame, std::span<const VkClearValue> clears) {
  VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  bi.renderPass = pass;
  bi.framebuffer = framebuffer;
  bi.renderArea = {{0, 0}, {frame.width, frame.height}};
  bi.clearValueCount = static_cast<std::uint32_t>(clears.size());
  bi.pClearValues = clears.data();
  vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
  const VkViewport viewport{0.0f, 0.0f, static_cast<float>(frame.width), static_cast<float>(frame.height), 0.0f, 1.0f};
  const VkRect2D scissor{{0, 0}, {frame.width, frame.height}};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &scissor);
}

// Draws every object with its push constants (`push` fills object i's).
template <class Push, class Fill>
void drawObjects(VkCommandBuffer cmd, VkPipelineLayout layout, const RasterFrame& frame, Fill fill) {
  for (std::size_t i = 0; i < frame.objects.size(); ++i) {
    if (frame.objects[i].vertexCount == 0) {
      continue;
    }
    const Push push = fill(static_cast<std::uint32_t>(i));
    vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push, &push);
    const VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &frame.objects[i].vertices, &offset);
    vkCmdDraw(cmd, frame.objects[i].vertexCount, 1, 0, 0);
  }
}

VkWriteDescriptorSet write(std::uint32_t binding, VkDescriptorType type) {
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstBinding = binding;
  w.descriptorCount = 1;
  w.descriptorType = type;
  return w;
}

}  // namespace

void writeObjectData(ObjectData* data, std::size_t objects, const harness::FrameState& s) {
  const glm::mat4 viewProj = s.camera.projection * s.camera.view;
  const glm::mat4 prevViewProj = s.camera.prevProjection * s.camera.prevView;
  for (std::size_t i = 0; i < objects; ++i) {
    const bool mover = i > 0;
    const glm::mat4 model = mover && i - 1 < s.movers.size() ? s.movers[i - 1] : glm::mat4(1.0f);
    const glm::mat4 prevModel = mover && i - 1 < s.prevMovers.size() ? s.prevMovers[i - 1] : glm::mat4(1.0f);
    ObjectData& o = data[i];
    o.clip = viewProj * model;
    o.prevClip = prevViewProj * prevModel;
    o.view = s.camera.view * model;
    o.normalToView = glm::mat4(glm::inverseTranspose(glm::mat3(o.view)));
    o.flags = glm::vec4(mover ? 1.0f : 0.0f, 0.0f, 0.0f, 0.0f);
  }
}

void recordGBufferPass(VkCommandBuffer cmd, const RasterPipelines& raster, const RasterFrame& frame,
                       VkFramebuffer framebuffer) {
  std::array<VkClearValue, 4> clear{};
  clear[1].color = {{0.0f, 0.0f, 1.0f, 0.0f}};
  clear[3].depthStencil = {frame.farDepth, 0};
  beginPass(cmd, raster.renderPass, framebuffer, raster.drawPipeline, frame, clear);
  VkDescriptorBufferInfo buffer{frame.objectData, 0, VK_WHOLE_SIZE};
  VkWriteDescriptorSet w = write(0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
  w.pBufferInfo = &buffer;
  frame.pushDescriptors(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, raster.drawLayout, 0, 1, &w);
  drawObjects<DrawPush>(cmd, raster.drawLayout, frame, [&](std::uint32_t i) {
    return DrawPush{i, static_cast<float>(frame.width), static_cast<float>(frame.height)};
  });
  vkCmdEndRenderPass(cmd);
}

void recordLayerPass(VkCommandBuffer cmd, const RasterPipelines& raster, const RasterFrame& frame,
                     VkFramebuffer framebuffer, VkImageView firstDepth, const glm::mat4& projection, float separation) {
  VkClearValue clear{};
  clear.depthStencil = {frame.farDepth, 0};
  beginPass(cmd, raster.layerPass, framebuffer, raster.layerPipeline, frame, std::span<const VkClearValue>(&clear, 1));
  VkDescriptorBufferInfo buffer{frame.objectData, 0, VK_WHOLE_SIZE};
  VkDescriptorImageInfo first{VK_NULL_HANDLE, firstDepth, VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL};
  std::array<VkWriteDescriptorSet, 2> w = {write(0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER),
                                           write(1, VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE)};
  w[0].pBufferInfo = &buffer;
  w[1].pImageInfo = &first;
  frame.pushDescriptors(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, raster.layerLayout, 0, 2, w.data());
  drawObjects<LayerPush>(cmd, raster.layerLayout, frame, [&](std::uint32_t i) {
    return LayerPush{i,
                     static_cast<float>(frame.width),
                     static_cast<float>(frame.height),
                     projection[2][2],
                     projection[3][2],
                     separation,
                     frame.farDepth};
  });
  vkCmdEndRenderPass(cmd);
}

}  // namespace tsao::viewer
