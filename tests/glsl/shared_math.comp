#version 450
// Compiles every file of shaders/shared/ as GLSL, with accessors over storage images, and
// exercises each shared function so none is left unchecked. Built and validated by ctest
// (glslc + spirv-val); the Vulkan backend's real entry points follow the same pattern.
#extension GL_GOOGLE_include_directive : require
layout(local_size_x = 8, local_size_y = 8) in;

#include "shared/ao.h"
#include "shared/blur.h"
#include "shared/temporal.h"

layout(std140, binding = 0) uniform Frame { TsaoConstants k; };
layout(binding = 1, r32f) uniform readonly image2D cszMips[8];
layout(binding = 2, r32f) uniform writeonly image2D result;

float tsao_loadCsz(ivec2 t, int mip) { return imageLoad(cszMips[mip], t).x; }
ivec2 tsao_mipSize(int mip) { return imageSize(cszMips[mip]); }
vec2 tsao_loadBlurTap(ivec2 p) { return vec2(imageLoad(cszMips[1], p).x, abs(imageLoad(cszMips[0], p).x)); }

#include "shared/ao_taps.h"
#include "shared/blur_taps.h"

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  float d = tsao_cameraDistance(0.5f, k.cszInfo);
  vec3 c = tsao_viewPosition(vec2(p) + vec2(0.5f), d, k.projInfo);
  vec3 n = tsao_reconstructNormal(c, c, c, c, c);
  bool moving = tsao_movingFromMotion(c, vec2(0.5f), vec2(0.0f), vec2(k.size.xy), k);
  float csz = tsao_encodeCsz(d, moving);
  float mip = tsao_mipValue(csz, csz, csz, csz, csz, true);
  ivec2 src = tsao_mipSourceTexel(p);
  TsaoAoResult ao = tsao_ambientObscurance(p, c, n, 20.0f, tsao_effectPattern(p, k), k);
  TsaoTemporalTerms t = tsao_temporalBlend(ao.linear, ao.movingTaps, d, d, 1.0f, 0.0f, 1.0f, true, k);
  float b = tsao_blurAxis(p, ivec2(1, 0), t.ao, d, k);
  vec2 prev = tsao_previousPixelPos(p, vec2(0.0f), vec2(k.size.xy));
  imageStore(result, p, vec4(b + mip + float(src.x) + prev.x, ao.ao, float(tsao_bayer4(p)), 1.0f));
}
