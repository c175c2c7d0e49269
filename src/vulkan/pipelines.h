// The context's compute pipelines: every pass's generic pipeline and the blur passes'
// by-history twins, built once at creation, and the sets folded for prepared settings
// (Context::prepare, docs/VULKAN.md "Folded pipelines"). Nothing here is built while recording.
#ifndef TSAO_VULKAN_PIPELINES_H
#define TSAO_VULKAN_PIPELINES_H

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/frame_constants.h"
#include "tsao/tsao.h"
#include "vulkan/device_fns.h"
#include "vulkan/shaders.h"

namespace tsao::vk {

std::string vkError(VkResult r, std::string_view what);

struct Pipeline {
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
};

// What each pass's pipeline layout declares: descriptor i of `bindings` is binding i of set 0
// (pushed: VK_KHR_push_descriptor), and `pushBytes` of push constants from offset 0. Binding 0 of
// every pass holds the per-frame constants, as a read-only storage buffer rather than a uniform
// buffer: lavapipe (Mesa 22.3) inlines uniform-buffer values into the shader and compiles a new
// variant at every dispatch, keeping each until the pipeline is destroyed (0.45 MiB a frame,
// without bound; measured in docs/VULKAN.md). SpirvReflection.EveryPassMatchesItsTable checks
// each entry against its shader's SPIR-V.
struct PassLayout {
  Shader shader;
  std::vector<VkDescriptorType> bindings;
  std::uint32_t pushBytes;
  const char* label;
};
const std::vector<PassLayout>& passLayouts();

// Names an object for VK_EXT_debug_utils (a no-op when naming is off).
using NameObject = std::function<void(VkObjectType, std::uint64_t, const std::string&)>;

class PipelineSet {
 public:
  // Builds every generic pipeline. `fn` and `name` must outlive the set.
  Status create(const DeviceFns& fn, VkDevice device, const VkAllocationCallbacks* allocator, NameObject name);
  void destroy();

  // The blur passes with TSAO_BLUR_BY_HISTORY on (blurByHistory) or off; any other pass's
  // generic pipeline.
  const Pipeline& generic(Shader shader, bool blurByHistory = false) const;
  // A blur pass for `radius` taps a side: the one with TSAO_BLUR_FOLDED_RADIUS compiled in
  // (off by history) where it applies, else generic(shader, blurByHistory).
  Pipeline blur(Shader shader, bool blurByHistory, std::int32_t radius) const;

  // Builds the folded set for `code` unless one exists.
  Status prepare(const FoldedCode& code);
  // The prepared set for `code`, or -1.
  int find(const FoldedCode& code) const;
  // What a frame runs for `shader`: set `folded`'s pipeline (with the generic layout) where
  // that set folds the pass, else the generic pipeline; folded -1 is none.
  Pipeline forFrame(Shader shader, int folded) const;
  std::size_t foldedSets() const { return folded_.size(); }

 private:
  Status makeGeneric(Shader shader, const std::vector<VkDescriptorType>& bindings, std::uint32_t pushBytes,
                     const std::string& label, bool blurByHistory);
  Status build(Shader shader, VkPipelineLayout layout, const VkSpecializationInfo* spec, const std::string& label,
               VkPipeline& out);

  struct Folded {
    FoldedCode code;
    std::array<VkPipeline, 3> pipelines{};  // kFoldedShaders' order (pipelines.cpp)
  };
  const DeviceFns* fn_ = nullptr;
  VkDevice device_ = VK_NULL_HANDLE;
  const VkAllocationCallbacks* allocator_ = nullptr;
  NameObject name_;
  std::array<Pipeline, static_cast<std::size_t>(Shader::Count)> generic_{};
  std::array<Pipeline, static_cast<std::size_t>(Shader::Count)> byHistory_{};  // blur passes only
  // The blur passes with TSAO_BLUR_FOLDED_RADIUS compiled in (generic_'s layouts).
  std::array<VkPipeline, static_cast<std::size_t>(Shader::Count)> foldedRadius_{};
  std::vector<Folded> folded_;
};

}  // namespace tsao::vk

#endif
