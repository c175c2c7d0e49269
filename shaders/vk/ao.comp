#version 450
// Pass 3: the spiral taps. Reads CSZ (4 B + N taps of 4 B, mostly cached), normals (optional);
// writes (accumulation input, moving taps, mean mip, clamped AO) as RGBA16F (8 B), and adds
// the taps it took to a counter.
#include "frame.glsl"
#include "shared/ao.h"
// Internal images are read with imageLoad: on lavapipe a storage load costs about half a
// sampler texelFetch (docs/PERFORMANCE.md).
layout(set = 0, binding = 1, r32f) uniform readonly image2D cszAtlas;  // every level, see mipOrigin
layout(set = 0, binding = 2) uniform sampler2D normalTex;
layout(set = 0, binding = 3, rgba16f) uniform writeonly image2D aoOut;
layout(std430, set = 0, binding = 4) buffer Taps { uint taps[]; };
layout(push_constant) uniform Push { uint tapSlot; } pc;

float tsao_loadCsz(ivec2 t, int mip) { return imageLoad(cszAtlas, tsao_levelOrigin(mip, k) + t).x; }
ivec2 tsao_mipSize(int mip) { return tsao_levelSize(mip, k); }
vec3 tsao_loadNormal(ivec2 p) { return texelFetch(normalTex, p, 0).xyz; }

#include "shared/ao_taps.h"

shared uint groupTaps;

void main() {
  if (gl_LocalInvocationIndex == 0u) {
    groupTaps = 0u;
  }
  barrier();
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (!tsao_outside(p)) {
    TsaoAoResult r = tsao_aoAtPixel(p, tsao_effectPattern(p, k), k);
    imageStore(aoOut, p, vec4(tsao_accumulationInput(r, k), r.movingTaps, r.meanMip, r.ao));
    atomicAdd(groupTaps, uint(r.taps));
  }
  barrier();
  if (gl_LocalInvocationIndex == 0u) {
    atomicAdd(taps[pc.tapSlot], groupTaps);
  }
}
