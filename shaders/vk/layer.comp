#version 450
// Pass 1b, with a second depth layer (FrameImages::secondDepth; docs/ALGORITHM.md, "8. Second
// depth layer"): level 0 of the layer's chain, its camera distance, never nearer than the first
// layer's (this frame's CSZ). Its mips then come from mip.comp on its own atlas, which keeps the
// same texels as the first chain's. Reads the second depth (4 B) and the CSZ (4 B); writes 4 B
// per chain texel.
#include "frame.glsl"
#include "shared/depth.h"
layout(set = 0, binding = 1) uniform sampler2D secondTex;
layout(set = 0, binding = 2, r32f) uniform readonly image2D cszAtlas;  // level 0 at the origin
layout(set = 0, binding = 3, r32f) uniform writeonly image2D layerOut;

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);  // a chain texel: the frame and its guard band
  if (tsao_outsideChain(p)) {
    return;
  }
  float z2 = tsao_cameraDistance(texelFetch(secondTex, p, 0).x, k.cszInfo);
  imageStore(layerOut, p, vec4(max(z2, tsao_cszDistance(imageLoad(cszAtlas, p).x))));
}
