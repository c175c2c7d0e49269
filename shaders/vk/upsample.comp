#version 450
// Half resolution, the last pass: the half-resolution AO to the caller's output, a joint
// bilateral filter on depth (tsao_upsampleAo), in the output's format TSAO_OUT_FORMAT.
// Reads the full-resolution depth (4 B) and four half texels' AO (2 B) and CSZ (4 B), mostly
// cached (each is shared by 4x4 output pixels); writes the output (1-4 B) per output pixel.
#include "frame.glsl"
#include "shared/resolution.h"
layout(set = 0, binding = 1) uniform sampler2D depthTex;
layout(set = 0, binding = 2, r16f) uniform readonly image2D aoTex;
layout(set = 0, binding = 3, r32f) uniform readonly image2D cszTex;
layout(set = 0, binding = 4, TSAO_OUT_FORMAT) uniform writeonly image2D dst;

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  ivec2 full = tsao_fullSize(k);
  if (p.x >= full.x || p.y >= full.y) {
    return;
  }
  TsaoUpsampleTap tap = tsao_upsampleTap(p);
  vec4 z;
  vec4 ao;
  for (int c = 0; c < 4; ++c) {
    ivec2 q = tsao_upsampleTexel(tap, c, k);
    z[c] = tsao_cszDistance(imageLoad(cszTex, tsao_bandTexel(q)).x);
    ao[c] = imageLoad(aoTex, q).x;
  }
  // The caller's depth under output pixel p: the input band further in (shared/constants.h).
  float zFull = tsao_cameraDistance(texelFetch(depthTex, p + ivec2(k.inputBand.x, k.inputBand.y), 0).x, k.cszInfo);
  imageStore(dst, p, vec4(tsao_upsampleAo(zFull, z, ao, tap.f)));
}
