#version 450
// Pass 5, fused: both blur axes in one dispatch. Each workgroup (TSAO_GROUP_SIZE square,
// shared/dispatch.h) loads its tile and an apron of radius * stride (<= TSAO_APRON_MAX) texels
// into shared memory (AO 2-4 B + CSZ 4 B each),
// runs the shared x pass over the tile's rows, then the y pass, and writes the output
// (clamped, TSAO_OUT_FORMAT). Same arithmetic as two separate passes: edge clamping maps onto
// tile cells that hold the clamped texels.
#include "frame.glsl"
#include "shared/ao.h"
#include "shared/blur.h"
layout(set = 0, binding = 1, TSAO_SRC_FORMAT) uniform readonly image2D srcTex;  // .x: the AO to blur
layout(set = 0, binding = 2, r32f) uniform readonly image2D cszTex;             // CSZ atlas
layout(set = 0, binding = 3, TSAO_OUT_FORMAT) uniform writeonly image2D dst;
layout(push_constant) uniform Push { int radius; } pc;

shared float sAo[TSAO_TILE_MAX][TSAO_TILE_MAX];
shared float sZ[TSAO_TILE_MAX][TSAO_TILE_MAX];
shared float sX[TSAO_TILE_MAX][TSAO_GROUP_SIZE];

int gStage;      // 0: x pass reads sAo; 1: y pass reads sX
ivec2 gOrigin;   // image position of tile cell (0, 0)
int gApron;

vec2 tsao_loadBlurTap(ivec2 p) {
  ivec2 t = p - gOrigin;
  return vec2(gStage == 0 ? sAo[t.y][t.x] : sX[t.y][t.x - gApron], sZ[t.y][t.x]);
}

// The history's frame count at a pixel (its blur strength): srcTex is the history here.
// Specialization constant 0, as in blur.comp.
layout(constant_id = 0) const bool TSAO_BLUR_BY_HISTORY = false;
#define TSAO_BLUR_STRENGTH_ON TSAO_BLUR_BY_HISTORY
#define TSAO_HISTORY_FIX_ON TSAO_BLUR_BY_HISTORY
// Specialization constant 8: the radius compiled in (TSAO_BLUR_FOLDED_RADIUS, shared/dispatch.h),
// or 0: the push constant's.
layout(constant_id = 8) const int TSAO_BLUR_RADIUS = 0;
int tsao_blurRadius() { return TSAO_BLUR_RADIUS > 0 ? TSAO_BLUR_RADIUS : pc.radius; }
float tsao_loadBlurFrames(ivec2 p) { return TSAO_BLUR_BY_HISTORY ? imageLoad(srcTex, p).z : 0.0f; }

#include "shared/blur_taps.h"

void main() {
  int radius = tsao_blurRadius();
  // The history fix spaces a young pixel's taps up to blurParams.y apart, each between two
  // texels (blur.h, blur_taps.h).
  gApron = k.blurParams.y > 0.0f ? radius * int(max(k.blurParams.z, ceil(k.blurParams.y))) + 1
                                 : radius * int(k.blurParams.z);
  gOrigin = ivec2(gl_WorkGroupID.xy) * TSAO_GROUP_SIZE - ivec2(gApron);
  int size = TSAO_GROUP_SIZE + 2 * gApron;
  ivec2 last = ivec2(k.size.x - 1, k.size.y - 1);
  int lid = int(gl_LocalInvocationIndex);
  for (int i = lid; i < size * size; i += TSAO_GROUP_INVOCATIONS) {
    ivec2 t = ivec2(i % size, i / size);
    ivec2 g = clamp(gOrigin + t, ivec2(0), last);
    sAo[t.y][t.x] = imageLoad(srcTex, g).x;
    sZ[t.y][t.x] = abs(imageLoad(cszTex, tsao_bandTexel(g)).x);
  }
  barrier();
  gStage = 0;
  for (int i = lid; i < size * TSAO_GROUP_SIZE; i += TSAO_GROUP_INVOCATIONS) {
    ivec2 t = ivec2(i % TSAO_GROUP_SIZE + gApron, i / TSAO_GROUP_SIZE);
    sX[t.y][t.x - gApron] = tsao_blurAtPixel(clamp(gOrigin + t, ivec2(0), last), ivec2(1, 0), radius, k);
  }
  barrier();
  gStage = 1;
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (!tsao_outside(p)) {
    imageStore(dst, p, vec4(tsao_outputValue(tsao_blurAtPixel(p, ivec2(0, 1), radius, k), k)));
  }
}
