#version 450
#extension GL_KHR_shader_subgroup_arithmetic : require
// Pass 3: the spiral taps. Reads CSZ (4 B + N taps of 4 B, mostly cached), normals (optional);
// adds the taps it took to a counter, a subgroup's sum at a time (subgroupAdd, one atomic per
// subgroup into one of TSAO_TAP_LANES counters: shared/dispatch.h), without a barrier.
//   Without TSAO_FUSED_TEMPORAL (temporal accumulation off): writes (accumulation input, moving
//   taps, mean mip, clamped AO) as RGBA16F (8 B), which the blur reads.
//   With TSAO_FUSED_TEMPORAL (pass 3+4, accumulation on): also runs the reprojection and the
//   similarity blend on the AO it just computed, in registers: reads motion (4-8 B), history
//   (4 B, bilinear: 4 texels, mostly cached) and previous CSZ (4 B); writes the new history
//   (AO, samples term: 4 B). The RGBA16F raw AO and the four terms (8 B each) are written only
//   when the caller asked for the debug images.
//   With TSAO_OPT_YOUNG_TAPS: a group with a young pixel (its reprojected history short:
//   tsao_youngPixel reads motion, the previous history and CSZ at one texel) takes aoStep.z
//   more evaluations at every pixel (tsao_youngEvaluations).
#include "frame.glsl"
#include "shared/ao.h"
#include "shared/temporal.h"  // the fused step, and the young-tile rule (tsao_youngPixel)
// Internal images are read with imageLoad: on lavapipe a storage load costs about half a
// sampler texelFetch (docs/log/PERFORMANCE.md).
layout(set = 0, binding = 1, r32f) uniform readonly image2D cszAtlas;  // every level, see mipOrigin
layout(set = 0, binding = 2) uniform sampler2D normalTex;
layout(set = 0, binding = 3, rgba16f) uniform writeonly image2D aoOut;
layout(std430, set = 0, binding = 4) buffer Taps { uint taps[]; };
layout(push_constant) uniform Push { uint tapSlot; uint writeDebug; } pc;

float tsao_loadCsz(ivec2 t, int mip) { return imageLoad(cszAtlas, tsao_levelOrigin(mip, k) + t).x; }
// The second depth layer's chain, laid out as the CSZ atlas (chain.comp); a stand-in without one.
#ifdef TSAO_FUSED_TEMPORAL
#define TSAO_LAYER_BINDING 11
#else
#define TSAO_LAYER_BINDING 6
#endif
layout(set = 0, binding = TSAO_LAYER_BINDING, r32f) uniform readonly image2D layerAtlas;
float tsao_loadLayer(ivec2 t, int mip) { return imageLoad(layerAtlas, tsao_levelOrigin(mip, k) + t).x; }
ivec2 tsao_mipSize(int mip) { return tsao_levelSize(mip, k); }
vec3 tsao_loadNormal(ivec2 p) { return texelFetch(normalTex, tsao_bandTexel(p), 0).xyz; }

#include "shared/ao_taps.h"

// With bent normals on (TSAO_OPT_BENT_NORMALS): this frame's moment (.xyz) and, after the fused
// temporal step, the AO's history weight (.w), which bent.comp reads (8 B).
#ifdef TSAO_FUSED_TEMPORAL
#define TSAO_BENT_BINDING 10
#else
#define TSAO_BENT_BINDING 5
#endif
layout(set = 0, binding = TSAO_BENT_BINDING, rgba16f) uniform writeonly image2D bentOut;

// The reprojection's inputs: the fused temporal step's, and without it the young-tile rule's
// (tsao_youngPixel reads the previous history's frame count and camera distance).
#ifdef TSAO_FUSED_TEMPORAL
layout(set = 0, binding = 5) uniform sampler2D motionTex;
layout(set = 0, binding = 6, rgba16f) uniform readonly image2D historyTex;
layout(set = 0, binding = 7, r32f) uniform readonly image2D prevCszTex;
layout(set = 0, binding = 8, rgba16f) uniform writeonly image2D historyOut;
layout(set = 0, binding = 9, rgba16f) uniform writeonly image2D termsOut;
#else
layout(set = 0, binding = 7) uniform sampler2D motionTex;
layout(set = 0, binding = 8, rgba16f) uniform readonly image2D historyTex;
layout(set = 0, binding = 9, r32f) uniform readonly image2D prevCszTex;
#endif

vec2 gCurrent;  // this pixel's (accumulation input, moving taps), just computed
vec2 tsao_loadCurrent(ivec2 p) { return gCurrent; }
float tsao_loadCurrentZ(ivec2 p) { return abs(imageLoad(cszAtlas, tsao_bandTexel(p)).x); }  // level 0 at the origin
vec2 tsao_loadMotion(ivec2 p) { return tsao_frameMotion(texelFetch(motionTex, tsao_bandTexel(p), 0).xy); }
vec3 tsao_loadHistory(ivec2 p) { return imageLoad(historyTex, p).xyz; }
float tsao_loadPrevZ(ivec2 p) { return abs(imageLoad(prevCszTex, tsao_bandTexel(p)).x); }
int tsao_clampWindow() { return tsao_clampRadius(k); }

#include "shared/temporal_taps.h"

shared uint groupYoung;  // some pixel of the group is young (TSAO_OPT_YOUNG_TAPS)

// The pixel's result, stored; returns its taps (counted in main).
uint finishPixel(ivec2 p, TsaoAoResult r) {
  vec4 raw = vec4(tsao_accumulationInput(r, k), r.movingTaps, r.meanMip, r.ao);
  bool bent = tsao_option(k, TSAO_OPT_BENT_NORMALS);
#ifdef TSAO_FUSED_TEMPORAL
  gCurrent = raw.xy;
  TsaoTemporalTerms t = tsao_temporalAtPixel(p, k);
  imageStore(historyOut, p, vec4(t.ao, t.samplesSim, t.count, 0.0f));
  if (bent) {
    imageStore(bentOut, p, vec4(r.bent, t.similarity));
  }
  if (pc.writeDebug != 0u) {
    imageStore(aoOut, p, raw);
    imageStore(termsOut, p, vec4(t.depthSim, t.velocitySim, t.samplesSim, t.similarity));
  }
#else
  imageStore(aoOut, p, raw);
  if (bent) {
    imageStore(bentOut, p, vec4(r.bent, 0.0f));  // temporal.comp writes .w where it runs
  }
#endif
  return uint(r.taps);
}

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  bool inside = !tsao_outside(p);
  uint pixelTaps = 0u;
  if (tsao_option(k, TSAO_OPT_YOUNG_TAPS)) {
    // The young tiles' evaluations: the whole group takes them or none does, so that its
    // invocations stay together (a uniform branch: the bit is folded or read from the buffer).
    if (gl_LocalInvocationIndex == 0u) {
      groupYoung = 0u;
    }
    barrier();
    TsaoAoResult r;
    if (inside) {
      r = tsao_effectAoAtPixel(p, k);
      if (tsao_youngPixel(p, k)) {
        atomicOr(groupYoung, 1u);
      }
    }
    barrier();
    if (inside) {
      pixelTaps = finishPixel(p, groupYoung != 0u ? tsao_youngEvaluations(r, p, k) : r);
    }
  } else if (inside) {
    pixelTaps = finishPixel(p, tsao_effectAoAtPixel(p, k));
  }
  // Every invocation of the subgroup reaches this (outside ones add 0).
  uint subgroupTaps = subgroupAdd(pixelTaps);
  if (subgroupElect()) {
    uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    uint lane = pc.tapSlot * uint(TSAO_TAP_LANES) + group % uint(TSAO_TAP_LANES);
    atomicAdd(taps[lane * uint(TSAO_TAP_STRIDE)], subgroupTaps);
  }
}
