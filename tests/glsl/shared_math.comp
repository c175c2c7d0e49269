#version 450
// Compiles every file of shaders/shared/ as GLSL, with accessors over storage images, and
// calls each shared pass function so none is left unchecked. Built and validated by ctest
// (glslc + spirv-val); the Vulkan backend's entry points follow the same pattern.
#extension GL_GOOGLE_include_directive : require
layout(local_size_x = 8, local_size_y = 8) in;

#include "shared/ao.h"
#include "shared/blur.h"
#include "shared/temporal.h"

layout(std430, binding = 0) readonly buffer Frame { TsaoConstants k; uint noise[]; };
layout(binding = 1, r32f) uniform readonly image2D cszMips[8];
layout(binding = 2, r32f) uniform writeonly image2D result;

float tsao_loadCsz(ivec2 t, int mip) { return imageLoad(cszMips[mip], t).x; }
ivec2 tsao_mipSize(int mip) { return imageSize(cszMips[mip]); }
float tsao_loadLayer(ivec2 t, int mip) { return TSAO_MAX_Z; }  // no second layer
uint tsao_blueNoiseByte(int i) { return (noise[i >> 2] >> (8u * uint(i & 3))) & 255u; }
vec3 tsao_loadNormal(ivec2 p) { return vec3(0.0f, 0.0f, imageLoad(cszMips[2], p).x); }
vec2 tsao_loadBlurTap(ivec2 p) { return vec2(imageLoad(cszMips[1], p).x, abs(imageLoad(cszMips[0], p).x)); }
float tsao_loadBlurFrames(ivec2 p) { return imageLoad(cszMips[2], p).x; }
vec2 tsao_loadCurrent(ivec2 p) { return vec2(imageLoad(cszMips[3], p).x, 0.0f); }
float tsao_loadCurrentZ(ivec2 p) { return imageLoad(cszMips[4], p).x; }
vec2 tsao_loadMotion(ivec2 p) { return vec2(imageLoad(cszMips[5], p).x, 0.0f); }
vec3 tsao_loadHistory(ivec2 p) { return vec3(imageLoad(cszMips[6], p).x, 0.0f, 1.0f); }
float tsao_loadPrevZ(ivec2 p) { return imageLoad(cszMips[7], p).x; }
int tsao_clampWindow() { return tsao_clampRadius(k); }

#include "shared/ao_taps.h"
#include "shared/blur_taps.h"
#include "shared/temporal_taps.h"

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  float csz = tsao_cszFromInputs(p, 0.5f, false, vec2(0.0f), k);
  float mip = tsao_mipValue(csz, csz, csz, csz, csz, true);
  ivec2 src = tsao_mipSourceTexel(p);
  TsaoAoResult ao = tsao_aoAtPixel(p, tsao_effectPattern(p, k), k);
  TsaoAoResult gtao = tsao_effectAoAtPixel(p, k);
  TsaoTemporalTerms t = tsao_temporalAtPixel(p, k);
  float b = tsao_blurAtPixel(p, ivec2(1, 0), 2, k);
  imageStore(result, p, vec4(b + mip + float(src.x) + tsao_accumulationInput(ao, k) + gtao.ao, t.ao, float(tsao_bayer4(p)), 1.0f));
}
