#version 450
// Pass 4 of the accumulating filter (temporalFilter = accumulate): the reprojection, the
// history's depth footprint, the clamp to this frame's local statistics and the running mean.
// Its own dispatch, after the AO pass, because the clamp reads this frame's AO around each
// pixel, which the fused AO+temporal pass (ao.comp, TSAO_FUSED_TEMPORAL) does not have. Reads
// the raw AO ((2r + 1)^2 texels of 8 B, mostly cached), this frame's camera distance (5 texels
// of 4 B), motion (4-8 B), the history (4 texels of 8 B; Catmull-Rom: 16) and the previous
// camera distance (4 texels of 4 B); writes the new history (AO, samples term, frames: 8 B) and,
// for callers that ask, the four terms (8 B).
#include "frame.glsl"
#include "shared/depth.h"
#include "shared/temporal.h"
layout(set = 0, binding = 1, rgba16f) uniform readonly image2D rawAo;  // (accumulation input, moving taps, ...)
layout(set = 0, binding = 2, r32f) uniform readonly image2D cszAtlas;  // this frame's; level 0 at the origin
layout(set = 0, binding = 3) uniform sampler2D motionTex;
layout(set = 0, binding = 4, rgba16f) uniform readonly image2D historyTex;
layout(set = 0, binding = 5, r32f) uniform readonly image2D prevCszTex;
layout(set = 0, binding = 6, rgba16f) uniform writeonly image2D historyOut;
layout(set = 0, binding = 7, rgba16f) uniform writeonly image2D termsOut;
// With bent normals on: the AO pass's moment, to which this pass adds the history weight (.w).
layout(set = 0, binding = 8, rgba16f) uniform image2D bentRaw;
layout(push_constant) uniform Push { uint writeDebug; } pc;

vec2 tsao_loadCurrent(ivec2 p) { return imageLoad(rawAo, p).xy; }
float tsao_loadCurrentZ(ivec2 p) { return abs(imageLoad(cszAtlas, tsao_bandTexel(p)).x); }
vec2 tsao_loadMotion(ivec2 p) { return tsao_frameMotion(texelFetch(motionTex, tsao_bandTexel(p), 0).xy); }
vec3 tsao_loadHistory(ivec2 p) { return imageLoad(historyTex, p).xyz; }
float tsao_loadPrevZ(ivec2 p) { return abs(imageLoad(prevCszTex, tsao_bandTexel(p)).x); }
int tsao_clampWindow() { return tsao_clampRadius(k); }

#include "shared/temporal_taps.h"

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (tsao_outside(p)) {
    return;
  }
  TsaoTemporalTerms t = tsao_temporalAtPixel(p, k);
  imageStore(historyOut, p, vec4(t.ao, t.samplesSim, t.count, 0.0f));
  if (tsao_option(k, TSAO_OPT_BENT_NORMALS)) {
    imageStore(bentRaw, p, vec4(imageLoad(bentRaw, p).xyz, t.similarity));
  }
  if (pc.writeDebug != 0u) {
    imageStore(termsOut, p, vec4(t.depthSim, t.velocitySim, t.samplesSim, t.similarity));
  }
}
