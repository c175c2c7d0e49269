// The GPU boundary checked from both sides: each pass's embedded SPIR-V (what the library
// loads) is reflected here, with no Vulkan device, and its workgroup size, descriptor bindings
// and push-constant block are compared with the C++ tables (shaders/shared/dispatch.h,
// vk::passLayouts()). A shader that gains a binding, changes its type or its push constants,
// or a table that drifts from the shaders, fails here instead of in a driver.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <string>

#include "shared/dispatch.h"
#include "spirv_reflect.h"
#include "vulkan/pipelines.h"
#include "vulkan/shaders.h"

namespace {

using namespace tsao;
using test::Reflection;

Reflection reflect(const vk::SpirvBlob& blob) { return test::reflect(blob.code, blob.bytes); }

TEST(SpirvReflection, EveryPassMatchesItsTable) {
  const std::vector<vk::PassLayout>& layouts = vk::passLayouts();
  ASSERT_EQ(layouts.size(), static_cast<std::size_t>(vk::Shader::Count)) << "every pass has a table entry";
  const auto group = static_cast<std::uint32_t>(shader::TSAO_GROUP_SIZE);
  for (const vk::PassLayout& l : layouts) {
    SCOPED_TRACE(l.label);
    const Reflection r = reflect(vk::spirv(l.shader));
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_EQ(r.localSize, (std::array<std::uint32_t, 3>{group, group, 1u})) << "TSAO_GROUP_SIZE, dispatch.h";
    EXPECT_EQ(r.pushBytes, l.pushBytes) << "push-constant bytes: the shader's block against passLayouts()";
    EXPECT_EQ(r.bindings.size(), l.bindings.size()) << "bindings the shader declares against the table's";
    for (const auto& [b, type] : r.bindings) {
      ASSERT_LT(b, l.bindings.size()) << "binding " << b << " is not in the table";
      EXPECT_EQ(type, l.bindings[b]) << "binding " << b << "'s descriptor type";
    }
  }
}

// The reflection reads what it claims: binding 0 of every pass is the per-frame constants'
// storage buffer, the AO pass has a storage buffer at binding 4 (its tap counter), and the blur
// pushes one int (its radius): facts stated in the shaders' own sources.
TEST(SpirvReflection, ReadsTheFactsTheShadersState) {
  const Reflection ao = reflect(vk::spirv(vk::Shader::Ao));
  ASSERT_TRUE(ao.error.empty()) << ao.error;
  EXPECT_EQ(ao.bindings.at(0), VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
  EXPECT_EQ(ao.bindings.at(4), VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
  EXPECT_EQ(ao.bindings.at(1), VK_DESCRIPTOR_TYPE_STORAGE_IMAGE);
  EXPECT_EQ(ao.bindings.at(2), VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER);
  const Reflection blur = reflect(vk::spirv(vk::Shader::Blur2dR16F));
  EXPECT_EQ(blur.pushBytes, 4u);
  const Reflection chain = reflect(vk::spirv(vk::Shader::Chain));
  EXPECT_EQ(chain.pushBytes, 8u);
}

}  // namespace
