// A small SPIR-V reflection for the tests that check the GPU boundary (test_spirv.cpp,
// test_viewer.cpp): what a shader declares at its edge, read from its words with no Vulkan
// device and no external tool.
#ifndef TSAO_TESTS_SPIRV_REFLECT_H
#define TSAO_TESTS_SPIRV_REFLECT_H

#include <vulkan/vulkan.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace tsao::test {

// What a shader's SPIR-V declares at the boundary.
struct Reflection {
  std::array<std::uint32_t, 3> localSize{};
  std::map<std::uint32_t, VkDescriptorType> bindings;  // set 0
  std::uint32_t pushBytes = 0;
  std::vector<std::uint32_t> pushOffsets;  // each push-constant member's, in member order
  // Every struct type's member offsets (buffer blocks and the structs in them, push blocks),
  // in member order; a test finds the one it means by its shape.
  std::vector<std::vector<std::uint32_t>> structOffsets;
  std::vector<std::uint32_t> arrayStrides;  // every array type's stride (buffer blocks' arrays)
  std::string error;                        // what could not be read
};

// Opcodes and enumerants of the SPIR-V specification (unified 1.x) that the reflection reads.
enum : std::uint32_t {
  kOpExecutionMode = 16,
  kOpTypeBool = 20,
  kOpTypeInt = 21,
  kOpTypeFloat = 22,
  kOpTypeVector = 23,
  kOpTypeImage = 25,
  kOpTypeSampledImage = 27,
  kOpTypeArray = 28,
  kOpTypeStruct = 30,
  kOpTypePointer = 32,
  kOpConstant = 43,
  kOpVariable = 59,
  kOpDecorate = 71,
  kOpMemberDecorate = 72,
  kModeLocalSize = 17,
  kDecorationBlock = 2,
  kDecorationArrayStride = 6,
  kDecorationBufferBlock = 3,
  kDecorationBinding = 33,
  kDecorationDescriptorSet = 34,
  kDecorationOffset = 35,
  kStorageUniformConstant = 0,
  kStorageUniform = 2,
  kStoragePushConstant = 9,
  kStorageStorageBuffer = 12,
};

// The module's ids that reflection needs: types, constants, variables and their decorations.
struct SpirvModule {
  struct Type {
    std::uint32_t op = 0;
    std::vector<std::uint32_t> operands;  // the words after the result id
  };
  std::map<std::uint32_t, Type> types;
  std::map<std::uint32_t, std::uint32_t> constants;
  std::map<std::uint32_t, std::pair<std::uint32_t, std::uint32_t>> variables;  // id -> (pointer type, class)
  std::map<std::uint32_t, std::uint32_t> binding, set;
  std::map<std::uint32_t, std::map<std::uint32_t, std::uint32_t>> memberOffsets;  // struct -> member -> offset
  std::map<std::uint32_t, bool> bufferBlock;
};

// Reads the n words' instructions into `m` (and the local size and array strides into `r`);
// false, with r.error, on a truncated instruction.
inline bool readInstructions(const std::uint32_t* w, std::size_t n, SpirvModule& m, Reflection& r) {
  for (std::size_t i = 5; i < n;) {
    const std::uint32_t op = w[i] & 0xffffu;
    const std::uint32_t count = w[i] >> 16;
    if (count == 0 || i + count > n) {
      r.error = "a truncated instruction";
      return false;
    }
    const std::uint32_t* a = w + i + 1;  // operands
    switch (op) {
      case kOpExecutionMode:
        if (a[1] == kModeLocalSize && count >= 6) {
          r.localSize = {a[2], a[3], a[4]};
        }
        break;
      case kOpTypeBool:
      case kOpTypeInt:
      case kOpTypeFloat:
      case kOpTypeVector:
      case kOpTypeImage:
      case kOpTypeSampledImage:
      case kOpTypeArray:
      case kOpTypeStruct:
      case kOpTypePointer:
        m.types[a[0]] = {op, std::vector<std::uint32_t>(a + 1, a + count - 1)};
        break;
      case kOpConstant:
        m.constants[a[1]] = a[2];
        break;
      case kOpVariable:
        m.variables[a[1]] = {a[0], a[2]};
        break;
      case kOpDecorate:
        if (a[1] == kDecorationBinding) {
          m.binding[a[0]] = a[2];
        } else if (a[1] == kDecorationDescriptorSet) {
          m.set[a[0]] = a[2];
        } else if (a[1] == kDecorationArrayStride) {
          r.arrayStrides.push_back(a[2]);
        } else if (a[1] == kDecorationBufferBlock) {
          m.bufferBlock[a[0]] = true;
        }
        break;
      case kOpMemberDecorate:
        if (a[2] == kDecorationOffset) {
          m.memberOffsets[a[0]][a[1]] = a[3];
        }
        break;
      default:
        break;
    }
    i += count;
  }
  return true;
}

// The bindings, push-constant members and struct offsets of the module's variables.
inline void resolveVariables(SpirvModule& m, Reflection& r) {
  using Type = SpirvModule::Type;
  // Bytes of a scalar or vector type (what push constants hold here).
  auto bytesOf = [&](std::uint32_t id) -> std::uint32_t {
    const Type& t = m.types[id];
    if (t.op == kOpTypeInt || t.op == kOpTypeFloat) {
      return t.operands[0] / 8;
    }
    if (t.op == kOpTypeVector) {
      const Type& c = m.types[t.operands[0]];
      return c.operands[0] / 8 * t.operands[1];
    }
    return 0;
  };
  for (const auto& [id, var] : m.variables) {
    const Type& pointer = m.types[var.first];
    if (pointer.op != kOpTypePointer) {
      continue;
    }
    std::uint32_t pointee = pointer.operands[1];
    if (var.second == kStoragePushConstant) {
      const Type& block = m.types[pointee];
      for (const auto& [member, offset] : m.memberOffsets[pointee]) {
        r.pushOffsets.push_back(offset);
        const std::uint32_t size = bytesOf(block.operands.at(member));
        if (size == 0) {
          r.error = "a push-constant member of a type this reflection does not size";
        }
        r.pushBytes = std::max(r.pushBytes, offset + size);
      }
      continue;
    }
    if (!m.binding.count(id)) {
      continue;
    }
    if (m.set[id] != 0) {
      r.error = "a descriptor outside set 0";
      continue;
    }
    while (m.types[pointee].op == kOpTypeArray) {
      pointee = m.types[pointee].operands[0];
    }
    const Type& t = m.types[pointee];
    VkDescriptorType d = VK_DESCRIPTOR_TYPE_MAX_ENUM;
    if (var.second == kStorageStorageBuffer || (var.second == kStorageUniform && m.bufferBlock[pointee])) {
      d = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    } else if (var.second == kStorageUniform) {
      d = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    } else if (var.second == kStorageUniformConstant && t.op == kOpTypeSampledImage) {
      d = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    } else if (var.second == kStorageUniformConstant && t.op == kOpTypeImage) {
      d = t.operands[5] == 2 ? VK_DESCRIPTOR_TYPE_STORAGE_IMAGE : VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE;
    }
    r.bindings[m.binding[id]] = d;
  }
  for (const auto& [id, members] : m.memberOffsets) {
    std::vector<std::uint32_t> offsets;
    for (const auto& [member, offset] : members) {
      offsets.push_back(offset);
    }
    r.structOffsets.push_back(offsets);
  }
}

inline Reflection reflect(const std::uint32_t* w, std::size_t bytes) {
  Reflection r;
  const std::size_t n = bytes / 4;
  if (n < 5 || w[0] != 0x07230203u) {
    r.error = "not SPIR-V";
    return r;
  }
  SpirvModule m;
  if (readInstructions(w, n, m, r)) {
    resolveVariables(m, r);
  }
  return r;
}

}  // namespace tsao::test

#endif
