// The SPIR-V of every pass, compiled from shaders/vk/*.comp at build time (glslc, validated by
// spirv-val) and embedded here; nothing is loaded at run time.
#ifndef TSAO_VULKAN_SHADERS_H
#define TSAO_VULKAN_SHADERS_H

#include <cstddef>
#include <cstdint>

namespace tsao::vk {

struct SpirvBlob {
  const std::uint32_t* code;
  std::size_t bytes;
};

enum class Shader {
  Chain,
  Mip,
  Ao,
  AoTemporal,
  Temporal,
  BlurX,
  BlurXRaw,
  BlurYR8,
  BlurYR16F,
  BlurYR32F,
  Blur2dR8,
  Blur2dR16F,
  Blur2dR32F,
  Downsample,
  UpsampleR8,
  UpsampleR16F,
  UpsampleR32F,
  Bent,
  BentUpsample,
  Count
};

SpirvBlob spirv(Shader s);

}  // namespace tsao::vk

#endif
