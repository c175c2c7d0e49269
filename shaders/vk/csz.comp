#version 450
// Pass 1: camera-space Z with the moving bit, level 0 of the CSZ chain.
// Reads depth (4 B), motion (4-8 B), mask (1 B, optional); writes CSZ (4 B) per pixel.
#include "frame.glsl"
#include "shared/depth.h"
layout(set = 0, binding = 1) uniform sampler2D depthTex;
layout(set = 0, binding = 2) uniform sampler2D motionTex;
layout(set = 0, binding = 3) uniform usampler2D maskTex;
layout(set = 0, binding = 4, r32f) uniform writeonly image2D cszOut;

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);  // a chain texel: the frame and its guard band
  if (tsao_outsideChain(p)) {
    return;
  }
  // With a mask the motion is not needed here: fetch one or the other.
  bool haveMask = tsao_hasFlag(tsao_options(k), TSAO_OPT_MASK_INPUT);
  bool masked = haveMask && texelFetch(maskTex, p, 0).x != 0u;
  vec2 mv = haveMask ? vec2(0.0f) : tsao_frameMotion(texelFetch(motionTex, p, 0).xy);
  ivec2 framePixel = p - ivec2(k.band.x, k.band.y);
  float csz = tsao_cszFromInputs(framePixel, texelFetch(depthTex, p, 0).x, masked, mv, k);
  imageStore(cszOut, p, vec4(csz));
}
