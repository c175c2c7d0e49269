#version 450
// Pass 4: reprojection and the similarity blend. Reads this frame's AO (8 B) and CSZ (4 B),
// motion (4-8 B), history (4 B, bilinear: 4 texels, mostly cached) and previous CSZ (4 B);
// writes the new history (AO, samples term: 4 B) and, when asked, the four terms (8 B).
#include "frame.glsl"
#include "shared/depth.h"
#include "shared/temporal.h"
// Internal images by imageLoad (cheaper than texelFetch on lavapipe); the caller's motion sampled.
layout(set = 0, binding = 1, rgba16f) uniform readonly image2D aoTex;
layout(set = 0, binding = 2, r32f) uniform readonly image2D cszTex;
layout(set = 0, binding = 3) uniform sampler2D motionTex;
layout(set = 0, binding = 4, rg16f) uniform readonly image2D historyTex;
layout(set = 0, binding = 5, r32f) uniform readonly image2D prevCszTex;
layout(set = 0, binding = 6, rg16f) uniform writeonly image2D historyOut;
layout(set = 0, binding = 7, rgba16f) uniform writeonly image2D termsOut;
layout(push_constant) uniform Push { uint writeTerms; } pc;

vec2 tsao_loadCurrent(ivec2 p) { return imageLoad(aoTex, p).xy; }
float tsao_loadCurrentZ(ivec2 p) { return abs(imageLoad(cszTex, p).x); }
vec2 tsao_loadMotion(ivec2 p) { return texelFetch(motionTex, p, 0).xy; }
vec2 tsao_loadHistory(ivec2 p) { return imageLoad(historyTex, p).xy; }
float tsao_loadPrevZ(ivec2 p) { return abs(imageLoad(prevCszTex, p).x); }

#include "shared/temporal_taps.h"

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (tsao_outside(p)) {
    return;
  }
  TsaoTemporalTerms t = tsao_temporalAtPixel(p, k);
  imageStore(historyOut, p, vec4(t.ao, t.samplesSim, 0.0f, 0.0f));
  if (pc.writeTerms != 0u) {
    imageStore(termsOut, p, vec4(t.depthSim, t.velocitySim, t.samplesSim, t.similarity));
  }
}
