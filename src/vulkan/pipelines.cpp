#include "vulkan/pipelines.h"

#include <fmt/format.h>

#include "shared/dispatch.h"

namespace tsao::vk {

std::string vkError(VkResult r, std::string_view what) {
  return fmt::format("Vulkan: {} failed (VkResult {})", what, static_cast<int>(r));
}

namespace {

bool isBlur(Shader s) { return s >= Shader::BlurX && s <= Shader::Blur2dR32F; }

// The passes built again for each prepared set of settings, their code folded (prepare()):
// the ones whose branches and loops the settings choose per tap.
constexpr std::array<Shader, 3> kFoldedShaders = {Shader::Ao, Shader::AoTemporal, Shader::Temporal};
constexpr std::array<const char*, 3> kFoldedLabels = {"tsao.ao", "tsao.ao_temporal", "tsao.temporal"};

}  // namespace

const std::vector<PassLayout>& passLayouts() {
  constexpr VkDescriptorType Constants = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  constexpr VkDescriptorType Sampled = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  constexpr VkDescriptorType Storage = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
  constexpr VkDescriptorType StorageBuffer = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  static const std::vector<PassLayout> layouts = {
      {Shader::Chain, {Constants, Sampled, Sampled, Sampled, Storage, Sampled, Storage}, 8, "tsao.chain"},
      {Shader::Mip, {Constants, Storage}, 4, "tsao.mip"},
      {Shader::Ao,
       {Constants, Storage, Sampled, Storage, StorageBuffer, Storage, Storage, Sampled, Storage, Storage},
       8,
       "tsao.ao"},
      {Shader::AoTemporal,
       {Constants, Storage, Sampled, Storage, StorageBuffer, Sampled, Storage, Storage, Storage, Storage, Storage,
        Storage},
       8,
       "tsao.ao_temporal"},
      {Shader::Temporal,
       {Constants, Storage, Storage, Sampled, Storage, Storage, Storage, Storage, Storage},
       4,
       "tsao.temporal"},
      {Shader::BlurX, {Constants, Storage, Storage, Storage, Storage}, 4, "tsao.blur_x"},
      {Shader::BlurXRaw, {Constants, Storage, Storage, Storage, Storage}, 4, "tsao.blur_x.raw"},
      {Shader::BlurYR8, {Constants, Storage, Storage, Storage, Storage}, 4, "tsao.blur_y.r8"},
      {Shader::BlurYR16F, {Constants, Storage, Storage, Storage, Storage}, 4, "tsao.blur_y.r16f"},
      {Shader::BlurYR32F, {Constants, Storage, Storage, Storage, Storage}, 4, "tsao.blur_y.r32f"},
      {Shader::Blur2dR8, {Constants, Storage, Storage, Storage}, 4, "tsao.blur2d.r8"},
      {Shader::Blur2dR16F, {Constants, Storage, Storage, Storage}, 4, "tsao.blur2d.r16f"},
      {Shader::Blur2dR32F, {Constants, Storage, Storage, Storage}, 4, "tsao.blur2d.r32f"},
      {Shader::Downsample,
       {Constants, Sampled, Sampled, Sampled, Sampled, Storage, Storage, Storage, Storage, Sampled, Storage},
       0,
       "tsao.downsample"},
      {Shader::UpsampleR8, {Constants, Sampled, Storage, Storage, Storage}, 0, "tsao.upsample.r8"},
      {Shader::UpsampleR16F, {Constants, Sampled, Storage, Storage, Storage}, 0, "tsao.upsample.r16f"},
      {Shader::UpsampleR32F, {Constants, Sampled, Storage, Storage, Storage}, 0, "tsao.upsample.r32f"},
      {Shader::Bent, {Constants, Storage, Storage, Sampled, Storage, Storage, Storage, Storage}, 0, "tsao.bent"},
      {Shader::BentUpsample, {Constants, Sampled, Storage, Storage, Storage}, 0, "tsao.bent_upsample"},
  };
  return layouts;
}

Status PipelineSet::create(const DeviceFns& fn, VkDevice device, const VkAllocationCallbacks* allocator,
                           NameObject name) {
  fn_ = &fn;
  device_ = device;
  allocator_ = allocator;
  name_ = std::move(name);
  // The blur passes come twice: with the specialization constant TSAO_BLUR_BY_HISTORY off
  // (the blur at full strength: no history read, no per-tap factor; what the article's
  // default runs) and on (blurHistoryScale > 0). Both are built here: record never compiles.
  for (const PassLayout& s : passLayouts()) {
    if (Status st = makeGeneric(s.shader, s.bindings, s.pushBytes, s.label, false); !st) {
      return st;
    }
    if (isBlur(s.shader)) {
      if (Status st = makeGeneric(s.shader, s.bindings, s.pushBytes, std::string(s.label) + ".by_history", true); !st) {
        return st;
      }
      // constant_id 0 off (by history), 8: the radius compiled in (blur.comp, blur2d.comp).
      const std::int32_t values[2] = {VK_FALSE, shader::TSAO_BLUR_FOLDED_RADIUS};
      const VkSpecializationMapEntry entries[2] = {{0, 0, 4}, {8, 4, 4}};
      const VkSpecializationInfo spec{2, entries, sizeof values, values};
      const std::size_t i = static_cast<std::size_t>(s.shader);
      if (Status st = build(s.shader, generic_[i].layout, &spec,
                            fmt::format("{}.radius{}", s.label, shader::TSAO_BLUR_FOLDED_RADIUS), foldedRadius_[i]);
          !st) {
        return st;
      }
    }
  }
  return {};
}

void PipelineSet::destroy() {
  if (fn_ == nullptr) {
    return;
  }
  for (const Folded& f : folded_) {
    for (VkPipeline p : f.pipelines) {
      if (p) fn_->vkDestroyPipeline(device_, p, allocator_);
    }
  }
  folded_.clear();
  for (VkPipeline& p : foldedRadius_) {
    if (p) fn_->vkDestroyPipeline(device_, p, allocator_);
    p = VK_NULL_HANDLE;
  }
  for (auto* set : {&byHistory_, &generic_}) {
    for (Pipeline& p : *set) {
      if (p.pipeline) fn_->vkDestroyPipeline(device_, p.pipeline, allocator_);
      if (p.layout) fn_->vkDestroyPipelineLayout(device_, p.layout, allocator_);
      if (p.setLayout) fn_->vkDestroyDescriptorSetLayout(device_, p.setLayout, allocator_);
      p = {};
    }
  }
}

const Pipeline& PipelineSet::generic(Shader shader, bool blurByHistory) const {
  return (blurByHistory ? byHistory_ : generic_)[static_cast<std::size_t>(shader)];
}

Pipeline PipelineSet::blur(Shader shader, bool blurByHistory, std::int32_t radius) const {
  Pipeline p = generic(shader, blurByHistory);
  const VkPipeline folded = foldedRadius_[static_cast<std::size_t>(shader)];
  if (!blurByHistory && radius == shader::TSAO_BLUR_FOLDED_RADIUS && folded != VK_NULL_HANDLE) {
    p.pipeline = folded;
  }
  return p;
}

Status PipelineSet::prepare(const FoldedCode& code) {
  if (find(code) >= 0) {
    return {};
  }
  // constant_id 1-7 of frame.glsl: TSAO_FOLDED, then the folded values in FoldedCode's order.
  struct {
    VkBool32 folded;
    FoldedCode code;
  } data{VK_TRUE, code};
  static_assert(sizeof(FoldedCode) == 6 * sizeof(std::int32_t), "FoldedCode: six int32 in constant_id order");
  std::array<VkSpecializationMapEntry, 7> entries{};
  for (std::uint32_t i = 0; i < entries.size(); ++i) {
    entries[i] = {i + 1, static_cast<std::uint32_t>(i == 0 ? 0 : sizeof(VkBool32) + (i - 1) * sizeof(std::int32_t)), 4};
  }
  const VkSpecializationInfo spec{static_cast<std::uint32_t>(entries.size()), entries.data(), sizeof data, &data};
  Folded f;
  f.code = code;
  const std::string suffix = fmt::format(".folded[{}]", folded_.size());
  for (std::size_t i = 0; i < kFoldedShaders.size(); ++i) {
    const Shader sh = kFoldedShaders[i];
    if (Status st = build(sh, generic(sh).layout, &spec, kFoldedLabels[i] + suffix, f.pipelines[i]); !st) {
      for (VkPipeline p : f.pipelines) {
        if (p) fn_->vkDestroyPipeline(device_, p, allocator_);
      }
      return st.within("prepare");
    }
  }
  folded_.push_back(f);
  return {};
}

int PipelineSet::find(const FoldedCode& code) const {
  for (std::size_t i = 0; i < folded_.size(); ++i) {
    if (folded_[i].code == code) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

Pipeline PipelineSet::forFrame(Shader shader, int folded) const {
  Pipeline p = generic(shader);
  if (folded >= 0) {
    for (std::size_t i = 0; i < kFoldedShaders.size(); ++i) {
      if (kFoldedShaders[i] == shader) {
        p.pipeline = folded_[static_cast<std::size_t>(folded)].pipelines[i];
      }
    }
  }
  return p;
}

Status PipelineSet::makeGeneric(Shader shader, const std::vector<VkDescriptorType>& bindings, std::uint32_t pushBytes,
                                const std::string& label, bool blurByHistory) {
  Pipeline& p = (blurByHistory ? byHistory_ : generic_)[static_cast<std::size_t>(shader)];
  std::vector<VkDescriptorSetLayoutBinding> b;
  for (std::uint32_t i = 0; i < bindings.size(); ++i) {
    b.push_back({i, bindings[i], 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
  }
  VkDescriptorSetLayoutCreateInfo dl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dl.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
  dl.bindingCount = static_cast<std::uint32_t>(b.size());
  dl.pBindings = b.data();
  if (VkResult r = fn_->vkCreateDescriptorSetLayout(device_, &dl, allocator_, &p.setLayout); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkError(r, "vkCreateDescriptorSetLayout " + label));
  }
  VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes};
  VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &p.setLayout;
  pl.pushConstantRangeCount = pushBytes > 0 ? 1 : 0;
  pl.pPushConstantRanges = &range;
  if (VkResult r = fn_->vkCreatePipelineLayout(device_, &pl, allocator_, &p.layout); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkError(r, "vkCreatePipelineLayout " + label));
  }
  // constant_id 0 of the blur shaders: TSAO_BLUR_BY_HISTORY (shaders/vk/blur.comp, blur2d.comp).
  const VkBool32 byHistory = blurByHistory ? VK_TRUE : VK_FALSE;
  const VkSpecializationMapEntry entry{0, 0, sizeof byHistory};
  const VkSpecializationInfo spec{1, &entry, sizeof byHistory, &byHistory};
  if (Status st = build(shader, p.layout, isBlur(shader) ? &spec : nullptr, label, p.pipeline); !st) {
    return st;
  }
  name_(VK_OBJECT_TYPE_PIPELINE_LAYOUT, reinterpret_cast<std::uint64_t>(p.layout), label);
  name_(VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, reinterpret_cast<std::uint64_t>(p.setLayout), label);
  return {};
}

Status PipelineSet::build(Shader shader, VkPipelineLayout layout, const VkSpecializationInfo* spec,
                          const std::string& label, VkPipeline& out) {
  SpirvBlob blob = spirv(shader);
  VkShaderModuleCreateInfo sm{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  sm.codeSize = blob.bytes;
  sm.pCode = blob.code;
  VkShaderModule module = VK_NULL_HANDLE;
  if (VkResult r = fn_->vkCreateShaderModule(device_, &sm, allocator_, &module); r != VK_SUCCESS) {
    return Status::error(ErrorCode::Device, vkError(r, "vkCreateShaderModule " + label));
  }
  VkComputePipelineCreateInfo cp{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  cp.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  cp.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  cp.stage.module = module;
  cp.stage.pName = "main";
  cp.stage.pSpecializationInfo = spec;
  cp.layout = layout;
  VkResult r = fn_->vkCreateComputePipelines(device_, VK_NULL_HANDLE, 1, &cp, allocator_, &out);
  fn_->vkDestroyShaderModule(device_, module, allocator_);
  if (r != VK_SUCCESS) {
    out = VK_NULL_HANDLE;
    return Status::error(ErrorCode::Device, vkError(r, "vkCreateComputePipelines " + label));
  }
  name_(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<std::uint64_t>(out), label);
  return {};
}

}  // namespace tsao::vk
