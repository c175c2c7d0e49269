#version 450
// Bent normals (Settings::bentNormals; docs/ALGORITHM.md, "3d. Bent normals"), after the AO's
// temporal step: this frame's moments averaged over the same surface around each pixel, blended
// with the reprojected history under the AO's history weight (shared/bent_taps.h); writes the
// new history and, at full resolution, the output's octahedral bent normal (at half,
// bent_upsample.comp does). Reads the moments (3x3 texels of 8 B, mostly cached), this frame's
// camera distance (13 texels of 4 B, cached), motion (4-8 B), the history (4 texels of 8 B) and
// the previous camera distance (4 texels of 4 B); writes 8 B and the output's 4 B.
#include "frame.glsl"
#include "shared/bent.h"
#include "shared/depth.h"
#include "shared/temporal.h"
layout(set = 0, binding = 1, rgba16f) uniform readonly image2D bentRaw;  // (moment, the AO's history weight)
layout(set = 0, binding = 2, r32f) uniform readonly image2D cszAtlas;  // this frame's; level 0 at the origin
layout(set = 0, binding = 3) uniform sampler2D motionTex;
layout(set = 0, binding = 4, r32f) uniform readonly image2D prevCszTex;
layout(set = 0, binding = 5, rgba16f) uniform readonly image2D bentHistoryIn;
layout(set = 0, binding = 6, rgba16f) uniform writeonly image2D bentHistoryOut;
layout(set = 0, binding = 7, rg16_snorm) uniform writeonly image2D dst;

float tsao_loadCurrentZ(ivec2 p) { return abs(imageLoad(cszAtlas, tsao_bandTexel(p)).x); }
vec2 tsao_loadMotion(ivec2 p) { return tsao_frameMotion(texelFetch(motionTex, tsao_bandTexel(p), 0).xy); }
float tsao_loadPrevZ(ivec2 p) { return abs(imageLoad(prevCszTex, tsao_bandTexel(p)).x); }
// temporal_taps.h's AO accessors, which the bent step never calls.
vec2 tsao_loadCurrent(ivec2 p) { return vec2(0.0f); }
vec3 tsao_loadHistory(ivec2 p) { return vec3(0.0f); }
int tsao_clampWindow() { return 1; }
#include "shared/temporal_taps.h"

vec3 tsao_loadCurrentBent(ivec2 p) { return imageLoad(bentRaw, p).xyz; }
vec3 tsao_loadHistoryBent(ivec2 p) { return imageLoad(bentHistoryIn, p).xyz; }
ivec2 tsao_bentWindowTexel(ivec2 q, ivec2 last) { return clamp(q, ivec2(0), last); }
#include "shared/bent_taps.h"

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (tsao_outside(p)) {
    return;
  }
  vec3 m = tsao_bentTemporalAtPixel(p, imageLoad(bentRaw, p).w, k);
  imageStore(bentHistoryOut, p, vec4(m, 0.0f));
  if (k.options.z == 0) {  // full resolution: the output is this pixel's direction
    vec3 d = tsao_isBackground(tsao_loadCurrentZ(p)) ? vec3(0.0f, 0.0f, 1.0f) : tsao_bentDirection(m);
    imageStore(dst, p, vec4(tsao_octahedralEncode(d), 0.0f, 0.0f));
  }
}
