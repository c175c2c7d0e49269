#version 450
// Pass 5/6: the bilateral blur along one axis (TSAO_BLUR_AXIS 0: x, 1: y). Reads AO (2-4 B,
// 2R+1 taps mostly cached) and CSZ (4 B a tap); writes 2 B (x pass) or the output (y pass,
// clamped to [0, 1], in the format TSAO_OUT_FORMAT); reads the centre's history length (2 B).
#include "frame.glsl"
#include "shared/ao.h"
#include "shared/blur.h"
layout(set = 0, binding = 1, TSAO_SRC_FORMAT) uniform readonly image2D srcTex;
layout(set = 0, binding = 2, r32f) uniform readonly image2D cszTex;
layout(set = 0, binding = 3, TSAO_OUT_FORMAT) uniform writeonly image2D dst;
// The history (AO, samples term, frames): each pixel's frame count sets its blur strength
// (tsao_blurStrength; read only with accumulation on, which is when the history is written).
layout(set = 0, binding = 4, rgba16f) uniform readonly image2D historyTex;
layout(push_constant) uniform Push { int radius; } pc;  // 0: copy (blur off)

vec2 tsao_loadBlurTap(ivec2 p) {
  return vec2(imageLoad(srcTex, p).x, abs(imageLoad(cszTex, tsao_bandTexel(p)).x));
}
// Specialization constant 0 (src/vulkan/pipelines.cpp builds both): off, the blur is at full
// strength and reads no history (the article's default path costs what it did before).
layout(constant_id = 0) const bool TSAO_BLUR_BY_HISTORY = false;
#define TSAO_BLUR_STRENGTH_ON TSAO_BLUR_BY_HISTORY
#define TSAO_HISTORY_FIX_ON TSAO_BLUR_BY_HISTORY
// Specialization constant 8: the radius compiled in (TSAO_BLUR_FOLDED_RADIUS, shared/dispatch.h),
// or 0: the push constant's.
layout(constant_id = 8) const int TSAO_BLUR_RADIUS = 0;
int tsao_blurRadius() { return TSAO_BLUR_RADIUS > 0 ? TSAO_BLUR_RADIUS : pc.radius; }
float tsao_loadBlurFrames(ivec2 p) { return TSAO_BLUR_BY_HISTORY ? imageLoad(historyTex, p).z : 0.0f; }

#include "shared/blur_taps.h"

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (tsao_outside(p)) {
    return;
  }
  float v = tsao_blurAtPixel(p, TSAO_BLUR_AXIS == 0 ? ivec2(1, 0) : ivec2(0, 1), tsao_blurRadius(), k);
  if (TSAO_BLUR_AXIS == 1) {
    v = tsao_outputValue(v, k);
  }
  imageStore(dst, p, vec4(v));
}
