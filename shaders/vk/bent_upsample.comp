#version 450
// Half resolution with bent normals: the half frame's filtered moments to the caller's
// full-resolution bent normals (octahedral RG16_SNORM), weighted as the AO's upsample weighs
// its texels (tsao_bentUpsample). Reads the full-resolution depth (4 B) and four half texels'
// moments (8 B) and CSZ (4 B), mostly cached; writes 4 B per output pixel.
#include "frame.glsl"
#include "shared/bent.h"
layout(set = 0, binding = 1) uniform sampler2D depthTex;
layout(set = 0, binding = 2, rgba16f) uniform readonly image2D bentTex;
layout(set = 0, binding = 3, r32f) uniform readonly image2D cszTex;
layout(set = 0, binding = 4, rg16_snorm) uniform writeonly image2D dst;

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  ivec2 full = tsao_fullSize(k);
  if (p.x >= full.x || p.y >= full.y) {
    return;
  }
  TsaoUpsampleTap tap = tsao_upsampleTap(p);
  vec4 z;
  vec3 m[4];
  for (int c = 0; c < 4; ++c) {
    ivec2 q = tsao_upsampleTexel(tap, c, k);
    z[c] = tsao_cszDistance(imageLoad(cszTex, tsao_bandTexel(q)).x);
    m[c] = imageLoad(bentTex, q).xyz;
  }
  // The caller's depth under output pixel p: the input band further in (shared/constants.h).
  float zFull = tsao_cameraDistance(texelFetch(depthTex, p + ivec2(k.inputBand.x, k.inputBand.y), 0).x, k.cszInfo);
  vec3 d = tsao_bentUpsample(zFull, z, m[0], m[1], m[2], m[3], tap.f);
  imageStore(dst, p, vec4(tsao_octahedralEncode(d), 0.0f, 0.0f));
}
