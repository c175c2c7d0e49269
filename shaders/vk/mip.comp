#version 450
// Pass 2: one level of the rotated-grid CSZ chain from the level above (4 B written, 4-20 B read).
#include "frame.glsl"
#include "shared/depth.h"
layout(set = 0, binding = 1, r32f) uniform coherent image2D atlas;
layout(push_constant) uniform Push { int level; } pc;  // the level written

float srcLoad(ivec2 t) { return imageLoad(atlas, tsao_levelOrigin(pc.level - 1, k) + t).x; }

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  ivec2 dstSize = tsao_levelSize(pc.level, k);
  if (p.x >= dstSize.x || p.y >= dstSize.y) {
    return;
  }
  ivec2 last = tsao_levelSize(pc.level - 1, k) - ivec2(1);
  ivec2 s = min(tsao_mipSourceTexel(p), last);
  ivec2 c0 = min(2 * p, last);
  ivec2 c1 = min(2 * p + ivec2(1), last);
  bool orMoving = tsao_option(k, TSAO_OPT_MOVING_OR);
  float v = srcLoad(s);
  if (orMoving) {
    v = tsao_mipValue(v, srcLoad(c0), srcLoad(ivec2(c1.x, c0.y)), srcLoad(ivec2(c0.x, c1.y)), srcLoad(c1), true);
  }
  imageStore(atlas, tsao_levelOrigin(pc.level, k) + p, vec4(v));
}
