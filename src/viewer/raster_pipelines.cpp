#include "viewer/raster_pipelines.h"

#include <array>
#include <initializer_list>
#include <vector>

#include "harness/vulkan/vulkan_device.h"

namespace tsao::viewer {
namespace {

const std::uint32_t kGbufferVert[] = {
#include "viewer_gbuffer_vert.inc"
};
const std::uint32_t kGbufferFrag[] = {
#include "viewer_gbuffer_frag.inc"
};
const std::uint32_t kGbufferLayerVert[] = {
#include "viewer_gbuffer_layer_vert.inc"
};
const std::uint32_t kGbufferLayerFrag[] = {
#include "viewer_gbuffer_layer_frag.inc"
};
const std::uint32_t kComposite[] = {
#include "viewer_composite.inc"
};

// Builds a RasterPipelines' objects into `out`.
struct Builder {
  VkDevice device;
  VkFormat depthFormat;
  bool reversedDepth;
  RasterPipelines& made;

  Status createRenderPass() {
    // Attachments: 0 motion, 1 normals, 2 mask, 3 depth. Each starts UNDEFINED (cleared: what
    // the previous frame left is not needed) and ends in the read-only layout tsao samples it
    // in, so the render pass itself does the transitions; the dependencies order the previous
    // frame's compute reads before this frame's writes, and these writes before any compute.
    std::array<VkAttachmentDescription, 4> a{};
    const VkFormat formats[4] = {kMotionFormat, kNormalFormat, kMaskFormat, depthFormat};
    for (std::size_t i = 0; i < a.size(); ++i) {
      a[i].format = formats[i];
      a[i].samples = VK_SAMPLE_COUNT_1_BIT;
      a[i].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
      a[i].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
      a[i].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
      a[i].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
      a[i].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
      a[i].finalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    }
    a[3].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
    const VkAttachmentReference colour[3] = {{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL},
                                             {1, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL},
                                             {2, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}};
    const VkAttachmentReference depthRef{3, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = 3;
    sub.pColorAttachments = colour;
    sub.pDepthStencilAttachment = &depthRef;
    std::array<VkSubpassDependency, 2> deps{};
    deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    deps[0].dstSubpass = 0;
    deps[0].srcStageMask = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;  // last frame's tsao and composite reads
    deps[0].srcAccessMask = 0;                                    // write after read: execution order only
    deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                           VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                            VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
    deps[1].srcSubpass = 0;
    deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    deps[1].dstStageMask = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;  // tsao and the composite sample them
    deps[1].dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    ci.attachmentCount = static_cast<std::uint32_t>(a.size());
    ci.pAttachments = a.data();
    ci.subpassCount = 1;
    ci.pSubpasses = &sub;
    ci.dependencyCount = static_cast<std::uint32_t>(deps.size());
    ci.pDependencies = deps.data();
    if (VkResult r = vkCreateRenderPass(device, &ci, nullptr, &made.renderPass); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateRenderPass"));
    }
    return {};
  }

  // The second depth layer's pass: its depth attachment only, cleared, left in the read-only
  // layout tsao samples it in. It runs after the G-buffer's pass, whose depth its fragment stage
  // reads: the first dependency orders those writes (and last frame's compute reads of this
  // attachment) before it, the second its depth writes before tsao's compute reads.
  Status createLayerPass() {
    VkAttachmentDescription a{};
    a.format = depthFormat;
    a.samples = VK_SAMPLE_COUNT_1_BIT;
    a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    a.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    a.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    a.finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
    const VkAttachmentReference depthRef{0, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.pDepthStencilAttachment = &depthRef;
    std::array<VkSubpassDependency, 2> deps{};
    deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    deps[0].dstSubpass = 0;
    deps[0].srcStageMask = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[0].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    deps[0].dstStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                           VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[0].dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                            VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
    deps[1].srcSubpass = 0;
    deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    deps[1].srcStageMask = VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[1].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    deps[1].dstStageMask = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    deps[1].dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    ci.attachmentCount = 1;
    ci.pAttachments = &a;
    ci.subpassCount = 1;
    ci.pSubpasses = &sub;
    ci.dependencyCount = static_cast<std::uint32_t>(deps.size());
    ci.pDependencies = deps.data();
    if (VkResult r = vkCreateRenderPass(device, &ci, nullptr, &made.layerPass); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateRenderPass"));
    }
    return {};
  }

  Status shaderModule(const std::uint32_t* code, std::size_t bytes, VkShaderModule& out) {
    VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    ci.codeSize = bytes;
    ci.pCode = code;
    if (VkResult r = vkCreateShaderModule(device, &ci, nullptr, &out); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateShaderModule"));
    }
    return {};
  }

  Status setLayout(std::initializer_list<VkDescriptorType> types, VkShaderStageFlags stages,
                   VkDescriptorSetLayout& out) {
    std::vector<VkDescriptorSetLayoutBinding> b;
    for (VkDescriptorType t : types) {
      b.push_back({static_cast<std::uint32_t>(b.size()), t, 1, stages, nullptr});
    }
    VkDescriptorSetLayoutCreateInfo ci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    ci.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
    ci.bindingCount = static_cast<std::uint32_t>(b.size());
    ci.pBindings = b.data();
    if (VkResult r = vkCreateDescriptorSetLayout(device, &ci, nullptr, &out); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateDescriptorSetLayout"));
    }
    return {};
  }

  Status pipelineLayout(VkDescriptorSetLayout set, VkShaderStageFlags stages, std::uint32_t pushBytes,
                        VkPipelineLayout& out) {
    VkPushConstantRange range{stages, 0, pushBytes};
    VkPipelineLayoutCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    ci.setLayoutCount = 1;
    ci.pSetLayouts = &set;
    ci.pushConstantRangeCount = 1;
    ci.pPushConstantRanges = &range;
    if (VkResult r = vkCreatePipelineLayout(device, &ci, nullptr, &out); r != VK_SUCCESS) {
      return Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreatePipelineLayout"));
    }
    return {};
  }

  Status createDrawPipeline() {
    const VkShaderStageFlags stages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    if (Status st = setLayout({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, VK_SHADER_STAGE_VERTEX_BIT, made.drawSetLayout);
        !st) {
      return st;
    }
    if (Status st = pipelineLayout(made.drawSetLayout, stages, sizeof(DrawPush), made.drawLayout); !st) {
      return st;
    }
    return graphicsPipeline(std::span<const std::uint32_t>(kGbufferVert), std::span<const std::uint32_t>(kGbufferFrag),
                            made.drawLayout, made.renderPass, 3, 2, made.drawPipeline);
  }

  // The second depth layer's pipeline: gbuffer_layer.vert and .frag, depth only.
  Status createLayerPipeline() {
    const VkShaderStageFlags stages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    if (Status st = setLayout({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE}, stages,
                              made.layerSetLayout);
        !st) {
      return st;
    }
    if (Status st = pipelineLayout(made.layerSetLayout, stages, sizeof(LayerPush), made.layerLayout); !st) {
      return st;
    }
    return graphicsPipeline(std::span<const std::uint32_t>(kGbufferLayerVert),
                            std::span<const std::uint32_t>(kGbufferLayerFrag), made.layerLayout, made.layerPass, 0, 1,
                            made.layerPipeline);
  }

  // A raster pipeline of the two stages for `colours` colour attachments of `pass` and its depth,
  // over the meshes' vertex layout (position, normal; `attributes` of them).
  Status graphicsPipeline(std::span<const std::uint32_t> vertCode, std::span<const std::uint32_t> fragCode,
                          VkPipelineLayout layout, VkRenderPass pass, std::uint32_t colours, std::uint32_t attributes,
                          VkPipeline& out) {
    VkShaderModule vert = VK_NULL_HANDLE;
    VkShaderModule frag = VK_NULL_HANDLE;
    if (Status st = shaderModule(vertCode.data(), vertCode.size_bytes(), vert); !st) {
      return st;
    }
    if (Status st = shaderModule(fragCode.data(), fragCode.size_bytes(), frag); !st) {
      vkDestroyShaderModule(device, vert, nullptr);
      return st;
    }
    VkPipelineShaderStageCreateInfo ss[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                             {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
    ss[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    ss[0].module = vert;
    ss[0].pName = "main";
    ss[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    ss[1].module = frag;
    ss[1].pName = "main";
    const VkVertexInputBindingDescription binding{0, 6 * sizeof(float), VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription attrs[2] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                                        {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 3 * sizeof(float)}};
    VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vi.vertexBindingDescriptionCount = 1;
    vi.pVertexBindingDescriptions = &binding;
    vi.vertexAttributeDescriptionCount = attributes;  // the position, and for the G-buffer the normal
    vi.pVertexAttributeDescriptions = attrs;
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;  // Embree's G-buffer sees both faces, so do we
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = VK_TRUE;
    ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = reversedDepth ? VK_COMPARE_OP_GREATER : VK_COMPARE_OP_LESS;
    VkPipelineColorBlendAttachmentState blend[3]{};
    for (auto& b : blend) {
      b.colorWriteMask =
          VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
    }
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = colours;
    cb.pAttachments = colours > 0 ? blend : nullptr;
    const VkDynamicState dyn[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dy.dynamicStateCount = 2;
    dy.pDynamicStates = dyn;
    VkGraphicsPipelineCreateInfo ci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    ci.stageCount = 2;
    ci.pStages = ss;
    ci.pVertexInputState = &vi;
    ci.pInputAssemblyState = &ia;
    ci.pViewportState = &vp;
    ci.pRasterizationState = &rs;
    ci.pMultisampleState = &ms;
    ci.pDepthStencilState = &ds;
    ci.pColorBlendState = &cb;
    ci.pDynamicState = &dy;
    ci.layout = layout;
    ci.renderPass = pass;
    VkResult r = vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &ci, nullptr, &out);
    vkDestroyShaderModule(device, vert, nullptr);
    vkDestroyShaderModule(device, frag, nullptr);
    return r == VK_SUCCESS ? Status{}
                           : Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateGraphicsPipelines"));
  }

  Status createCompositePipeline() {
    const VkDescriptorType si = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    const VkDescriptorType sa = VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE;
    if (Status st = setLayout({si, si, si, sa, sa, si, si, si, sa, sa, si}, VK_SHADER_STAGE_COMPUTE_BIT,
                              made.compositeSetLayout);
        !st) {
      return st;
    }
    if (Status st = pipelineLayout(made.compositeSetLayout, VK_SHADER_STAGE_COMPUTE_BIT, sizeof(CompositePush),
                                   made.compositeLayout);
        !st) {
      return st;
    }
    VkShaderModule module = VK_NULL_HANDLE;
    if (Status st = shaderModule(kComposite, sizeof kComposite, module); !st) {
      return st;
    }
    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module;
    ci.stage.pName = "main";
    ci.layout = made.compositeLayout;
    VkResult r = vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &ci, nullptr, &made.compositePipeline);
    vkDestroyShaderModule(device, module, nullptr);
    return r == VK_SUCCESS ? Status{}
                           : Status::error(ErrorCode::Device, harness::vkFail(r, "vkCreateComputePipelines"));
  }
};

}  // namespace

Status RasterPipelines::create(VkDevice device, VkFormat depthFormat, bool reversedDepth) {
  Builder b{device, depthFormat, reversedDepth, *this};
  for (auto step : {&Builder::createRenderPass, &Builder::createDrawPipeline, &Builder::createLayerPass,
                    &Builder::createLayerPipeline, &Builder::createCompositePipeline}) {
    if (Status st = (b.*step)(); !st) {
      return st;
    }
  }
  return {};
}

void RasterPipelines::destroy(VkDevice device) {
  if (compositePipeline) vkDestroyPipeline(device, compositePipeline, nullptr);
  if (compositeLayout) vkDestroyPipelineLayout(device, compositeLayout, nullptr);
  if (compositeSetLayout) vkDestroyDescriptorSetLayout(device, compositeSetLayout, nullptr);
  if (layerPipeline) vkDestroyPipeline(device, layerPipeline, nullptr);
  if (layerLayout) vkDestroyPipelineLayout(device, layerLayout, nullptr);
  if (layerSetLayout) vkDestroyDescriptorSetLayout(device, layerSetLayout, nullptr);
  if (layerPass) vkDestroyRenderPass(device, layerPass, nullptr);
  if (drawPipeline) vkDestroyPipeline(device, drawPipeline, nullptr);
  if (drawLayout) vkDestroyPipelineLayout(device, drawLayout, nullptr);
  if (drawSetLayout) vkDestroyDescriptorSetLayout(device, drawSetLayout, nullptr);
  if (renderPass) vkDestroyRenderPass(device, renderPass, nullptr);
  *this = {};
}

std::span<const std::uint32_t> viewerSpirv(ViewerShader s) {
  switch (s) {
    case ViewerShader::GbufferVert:
      return kGbufferVert;
    case ViewerShader::GbufferFrag:
      return kGbufferFrag;
    case ViewerShader::GbufferLayerVert:
      return kGbufferLayerVert;
    case ViewerShader::GbufferLayerFrag:
      return kGbufferLayerFrag;
    case ViewerShader::Composite:
      return kComposite;
  }
  return {};
}

}  // namespace tsao::viewer
