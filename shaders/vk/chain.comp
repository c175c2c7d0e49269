#version 450
// Passes 1 and 2 in one dispatch: the depth chain. Each invocation computes one texel of level
// 0 (camera-space Z with the moving bit, from depth 4 B and motion 4-8 B or the mask 1 B; with a
// second layer also the layer's distance, never nearer than the CSZ, from 4 B more) and writes
// it (4 B, twice with the layer). SAO's rotated grid makes every texel of level L a copy of one
// texel of level L-1, so of one texel of level 0: the invocation whose texel a level copies
// writes that level's texel too, walking down the levels while its texel is the one copied. An
// invocation writes 1 + 1/3 texels on average, reads nothing back, and no invocation waits for
// another. With movingBitMips = or a level's bit needs all four children: this dispatch then
// writes level 0 (pc.levels 1) and mip.comp the levels below it, one dispatch each.
#include "frame.glsl"
#include "shared/depth.h"
layout(set = 0, binding = 1) uniform sampler2D depthTex;
layout(set = 0, binding = 2) uniform sampler2D motionTex;
layout(set = 0, binding = 3) uniform usampler2D maskTex;
layout(set = 0, binding = 4, r32f) uniform writeonly image2D cszAtlas;
layout(set = 0, binding = 5) uniform sampler2D secondTex;
layout(set = 0, binding = 6, r32f) uniform writeonly image2D layerAtlas;
// levels: how many levels this dispatch writes; layer: 1 with a second depth layer.
layout(push_constant) uniform Push {
  int levels;
  int layer;
} pc;

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);  // a chain texel: the frame and its guard band
  if (tsao_outsideChain(p)) {
    return;
  }
  // With a mask the motion is not needed here: fetch one or the other.
  bool haveMask = tsao_option(k, TSAO_OPT_MASK_INPUT);
  bool masked = haveMask && texelFetch(maskTex, p, 0).x != 0u;
  vec2 mv = haveMask ? vec2(0.0f) : tsao_frameMotion(texelFetch(motionTex, p, 0).xy);
  float csz = tsao_cszFromInputs(p - ivec2(k.band.x, k.band.y), texelFetch(depthTex, p, 0).x, masked, mv, k);
  imageStore(cszAtlas, p, vec4(csz));
  bool layer = pc.layer != 0;
  float z2 = 0.0f;
  if (layer) {
    z2 = max(tsao_cameraDistance(texelFetch(secondTex, p, 0).x, k.cszInfo), tsao_cszDistance(csz));
    imageStore(layerAtlas, p, vec4(z2));
  }
  // Down the levels while this texel is the one the next level copies (mip.comp's clamped rule).
  ivec2 t = p;
  for (int level = 1; level < pc.levels; ++level) {
    ivec2 q = t >> 1;
    ivec2 size = tsao_levelSize(level, k);
    ivec2 last = tsao_levelSize(level - 1, k) - ivec2(1);
    if (q.x >= size.x || q.y >= size.y || min(tsao_mipSourceTexel(q), last) != t) {
      break;
    }
    ivec2 at = tsao_levelOrigin(level, k) + q;
    imageStore(cszAtlas, at, vec4(csz));
    if (layer) {
      imageStore(layerAtlas, at, vec4(z2));
    }
    t = q;
  }
}
