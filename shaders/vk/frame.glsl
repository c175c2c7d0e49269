// Binding 0 of every pass: the per-frame constants (shaders/shared/constants.h), a read-only
// storage buffer (why not a uniform buffer: src/vulkan/pipelines.cpp, Binding). Every member is a
// vec4, ivec4 or mat4, so std430 lays it out as std140 does.
#extension GL_GOOGLE_include_directive : require
// The values that choose code (shared/constants.h, tsao_options and the others), as
// specialization constants 1-7: a pipeline built with TSAO_FOLDED true has them compiled in
// and every driver folds what they choose; with false (the default) it reads the buffer and
// runs any settings (src/vulkan/pipelines.cpp, PipelineSet::prepare). Constant 0 is the blur's.
#define TSAO_SPECIALIZED
layout(constant_id = 1) const bool TSAO_FOLDED = false;
layout(constant_id = 2) const int TSAO_FOLDED_OPTIONS = 0;
layout(constant_id = 3) const int TSAO_FOLDED_TAPS = 0;
layout(constant_id = 4) const int TSAO_FOLDED_SEQUENCE = 0;
layout(constant_id = 5) const int TSAO_FOLDED_GTAO_SLICES = 0;
layout(constant_id = 6) const int TSAO_FOLDED_GTAO_STEPS = 0;
layout(constant_id = 7) const int TSAO_FOLDED_CLAMP_RADIUS = 0;
#include "shared/constants.h"
#include "shared/dispatch.h"
layout(std430, set = 0, binding = 0) readonly buffer Frame {
  TsaoConstants k;
  uint tsao_noiseTable[];  // the blue-noise table (shared/noise.h), four bytes a word
};
uint tsao_blueNoiseByte(int index) { return (tsao_noiseTable[index >> 2] >> (8u * uint(index & 3))) & 255u; }
layout(local_size_x = TSAO_GROUP_SIZE, local_size_y = TSAO_GROUP_SIZE) in;

bool tsao_outside(ivec2 p) { return p.x >= k.size.x || p.y >= k.size.y; }
// The guard band (shared/constants.h, band): the frame's pixel p is texel p + band.xy of the CSZ
// chain and of the pipeline's inputs (the caller's at full resolution, the downsampled ones at
// half), which cover the chain; motion read there is scaled to the frame's UV.
ivec2 tsao_bandTexel(ivec2 p) { return p + ivec2(k.band.x, k.band.y); }
bool tsao_outsideChain(ivec2 p) {
  return p.x >= k.size.x + k.band.x + k.band.z || p.y >= k.size.y + k.band.y + k.band.w;
}
vec2 tsao_frameMotion(vec2 mv) { return vec2(mv.x * k.motionScale.x, mv.y * k.motionScale.y); }
