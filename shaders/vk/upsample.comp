#version 450
// Half resolution, the last pass: the half-resolution AO to the caller's output, a joint
// bilateral filter on depth (tsao_upsampleAo), in the output's format TSAO_OUT_FORMAT.
// One invocation writes a 2x2 block of output pixels, 2b to 2b + 1: their four footprints
// (tsao_upsampleTap) lie in the 3x3 half texels b - 1 to b + 1, which it reads once each (AO,
// 2 B, and CSZ, 4 B) with the block's four full-resolution depths (4 B each), instead of four
// half texels for every output pixel: on lavapipe the downsample and this pass took about 30%
// of the half-resolution levels' frame (docs/log/PERFORMANCE.md, 2026-12-25). Each pixel's
// arithmetic is the one tsao_upsampleAo gives it alone, so the output is the same.
#include "frame.glsl"
#include "shared/resolution.h"
layout(set = 0, binding = 1) uniform sampler2D depthTex;
layout(set = 0, binding = 2, r16f) uniform readonly image2D aoTex;
layout(set = 0, binding = 3, r32f) uniform readonly image2D cszTex;
layout(set = 0, binding = 4, TSAO_OUT_FORMAT) uniform writeonly image2D dst;

// Half texel q, clamped as tsao_upsampleTexel clamps it: (camera distance, AO).
vec2 halfTexel(ivec2 q) {
  ivec2 c = tsao_clampToHalfFrame(q, k);
  return vec2(tsao_cszDistance(imageLoad(cszTex, tsao_bandTexel(c)).x), imageLoad(aoTex, c).x);
}

// Output pixel p from its footprint's corners (tsao_blockTexel's order: (0,0), (1,0), (0,1),
// (1,1)), unless p lies past an odd edge of the output.
void writePixel(ivec2 p, ivec2 full, vec2 c0, vec2 c1, vec2 c2, vec2 c3) {
  if (p.x >= full.x || p.y >= full.y) {
    return;
  }
  // The caller's depth under output pixel p: the input band further in (shared/constants.h).
  float zFull = tsao_cameraDistance(texelFetch(depthTex, p + ivec2(k.inputBand.x, k.inputBand.y), 0).x, k.cszInfo);
  vec4 z = vec4(c0.x, c1.x, c2.x, c3.x);
  vec4 ao = vec4(c0.y, c1.y, c2.y, c3.y);
  imageStore(dst, p, vec4(tsao_upsampleAo(zFull, z, ao, tsao_upsampleTap(p).f)));
}

void main() {
  ivec2 b = ivec2(gl_GlobalInvocationID.xy);
  ivec2 full = tsao_fullSize(k);
  ivec2 p = 2 * b;
  if (p.x >= full.x || p.y >= full.y) {
    return;
  }
  // tXY: half texel b + (X - 1, Y - 1). Pixel 2b + d's footprint starts at b - 1 + d.
  vec2 t00 = halfTexel(b + ivec2(-1, -1));
  vec2 t10 = halfTexel(b + ivec2(0, -1));
  vec2 t20 = halfTexel(b + ivec2(1, -1));
  vec2 t01 = halfTexel(b + ivec2(-1, 0));
  vec2 t11 = halfTexel(b);
  vec2 t21 = halfTexel(b + ivec2(1, 0));
  vec2 t02 = halfTexel(b + ivec2(-1, 1));
  vec2 t12 = halfTexel(b + ivec2(0, 1));
  vec2 t22 = halfTexel(b + ivec2(1, 1));
  writePixel(p, full, t00, t10, t01, t11);
  writePixel(p + ivec2(1, 0), full, t10, t20, t11, t21);
  writePixel(p + ivec2(0, 1), full, t01, t11, t02, t12);
  writePixel(p + ivec2(1, 1), full, t11, t21, t12, t22);
}
