#include "vulkan/shaders.h"

namespace tsao::vk {
namespace {

const std::uint32_t kChain[] = {
#include "chain.inc"
};
const std::uint32_t kMip[] = {
#include "mip.inc"
};
const std::uint32_t kAo[] = {
#include "ao.inc"
};
const std::uint32_t kAoTemporal[] = {
#include "ao_temporal.inc"
};
const std::uint32_t kTemporal[] = {
#include "temporal.inc"
};
const std::uint32_t kBlurX[] = {
#include "blur_x.inc"
};
const std::uint32_t kBlurXRaw[] = {
#include "blur_x_raw.inc"
};
const std::uint32_t kBlurYR8[] = {
#include "blur_y_r8.inc"
};
const std::uint32_t kBlurYR16F[] = {
#include "blur_y_r16f.inc"
};
const std::uint32_t kBlurYR32F[] = {
#include "blur_y_r32f.inc"
};
const std::uint32_t kBlur2dR8[] = {
#include "blur2d_r8.inc"
};
const std::uint32_t kBlur2dR16F[] = {
#include "blur2d_r16f.inc"
};
const std::uint32_t kBlur2dR32F[] = {
#include "blur2d_r32f.inc"
};
const std::uint32_t kDownsample[] = {
#include "downsample.inc"
};
const std::uint32_t kUpsampleR8[] = {
#include "upsample_r8.inc"
};
const std::uint32_t kUpsampleR16F[] = {
#include "upsample_r16f.inc"
};
const std::uint32_t kUpsampleR32F[] = {
#include "upsample_r32f.inc"
};
const std::uint32_t kBent[] = {
#include "bent.inc"
};
const std::uint32_t kBentUpsample[] = {
#include "bent_upsample.inc"
};

}  // namespace

SpirvBlob spirv(Shader s) {
  switch (s) {
    case Shader::Chain:
      return {kChain, sizeof kChain};
    case Shader::Mip:
      return {kMip, sizeof kMip};
    case Shader::Ao:
      return {kAo, sizeof kAo};
    case Shader::AoTemporal:
      return {kAoTemporal, sizeof kAoTemporal};
    case Shader::Temporal:
      return {kTemporal, sizeof kTemporal};
    case Shader::BlurX:
      return {kBlurX, sizeof kBlurX};
    case Shader::BlurXRaw:
      return {kBlurXRaw, sizeof kBlurXRaw};
    case Shader::BlurYR8:
      return {kBlurYR8, sizeof kBlurYR8};
    case Shader::BlurYR16F:
      return {kBlurYR16F, sizeof kBlurYR16F};
    case Shader::BlurYR32F:
      return {kBlurYR32F, sizeof kBlurYR32F};
    case Shader::Blur2dR8:
      return {kBlur2dR8, sizeof kBlur2dR8};
    case Shader::Blur2dR16F:
      return {kBlur2dR16F, sizeof kBlur2dR16F};
    case Shader::Blur2dR32F:
      return {kBlur2dR32F, sizeof kBlur2dR32F};
    case Shader::Downsample:
      return {kDownsample, sizeof kDownsample};
    case Shader::UpsampleR8:
      return {kUpsampleR8, sizeof kUpsampleR8};
    case Shader::UpsampleR16F:
      return {kUpsampleR16F, sizeof kUpsampleR16F};
    case Shader::UpsampleR32F:
      return {kUpsampleR32F, sizeof kUpsampleR32F};
    case Shader::Bent:
      return {kBent, sizeof kBent};
    case Shader::BentUpsample:
      return {kBentUpsample, sizeof kBentUpsample};
    case Shader::Count:
      break;
  }
  return {nullptr, 0};
}

}  // namespace tsao::vk
