#version 450
// Half resolution, pass 0: one child of each 2x2 block of the caller's inputs
// (tsao_downsampleChild) with its motion in half-frame UV units, its mask and its normal, over
// the half CSZ chain (the half frame and its guard band); what the passes after it read instead of the caller's images.
// Reads 4 depths (16 B) and the kept child's motion (4-8 B), mask (1 B) and normal (8 B, when
// given); writes 4 + 8 + 1 + 8 B per half-resolution pixel.
#include "frame.glsl"
#include "shared/resolution.h"
layout(set = 0, binding = 1) uniform sampler2D depthTex;
layout(set = 0, binding = 2) uniform sampler2D motionTex;
layout(set = 0, binding = 3) uniform usampler2D maskTex;
layout(set = 0, binding = 4) uniform sampler2D normalsTex;
layout(set = 0, binding = 5, r32f) uniform writeonly image2D depthOut;
layout(set = 0, binding = 6, rg32f) uniform writeonly image2D motionOut;
layout(set = 0, binding = 7, r8ui) uniform writeonly uimage2D maskOut;
layout(set = 0, binding = 8, rgba16f) uniform writeonly image2D normalsOut;
// With a second depth layer: the kept child's (4 B read, 4 B written).
layout(set = 0, binding = 9) uniform sampler2D secondTex;
layout(set = 0, binding = 10, r32f) uniform writeonly image2D secondOut;

void main() {
  ivec2 h = ivec2(gl_GlobalInvocationID.xy);  // a texel of the half CSZ chain: the frame and its band
  if (tsao_outsideChain(h)) {
    return;
  }
  ivec2 t0 = tsao_blockTexel(h, 0, k);
  ivec2 t1 = tsao_blockTexel(h, 1, k);
  ivec2 t2 = tsao_blockTexel(h, 2, k);
  ivec2 t3 = tsao_blockTexel(h, 3, k);
  vec4 d = vec4(texelFetch(depthTex, t0, 0).x, texelFetch(depthTex, t1, 0).x, texelFetch(depthTex, t2, 0).x,
                texelFetch(depthTex, t3, 0).x);
  int c = tsao_downsampleChild(d, h, k);
  ivec2 p = c == 0 ? t0 : (c == 1 ? t1 : (c == 2 ? t2 : t3));
  imageStore(depthOut, h, vec4(tsao_childValue(d, c)));
  imageStore(motionOut, h, vec4(tsao_halfMotion(texelFetch(motionTex, p, 0).xy, k), 0.0f, 0.0f));
  if (tsao_option(k, TSAO_OPT_MASK_INPUT)) {
    imageStore(maskOut, h, uvec4(texelFetch(maskTex, p, 0).x));
  }
  if (tsao_option(k, TSAO_OPT_LAYER_INPUT)) {
    imageStore(secondOut, h, vec4(texelFetch(secondTex, p, 0).x));
  }
  if (tsao_option(k, TSAO_OPT_NORMALS_INPUT)) {
    imageStore(normalsOut, h, texelFetch(normalsTex, p, 0));
  }
}
