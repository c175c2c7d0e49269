// Binding 0 of every pass: the per-frame constants (shaders/shared/constants.h), a read-only
// storage buffer (why not a uniform buffer: src/vulkan/context.cpp, Binding). Every member is a
// vec4, ivec4 or mat4, so std430 lays it out as std140 does.
#extension GL_GOOGLE_include_directive : require
#include "shared/constants.h"
layout(std430, set = 0, binding = 0) readonly buffer Frame {
  TsaoConstants k;
  uint tsao_noiseTable[];  // the blue-noise table (shared/noise.h), four bytes a word
};
uint tsao_blueNoiseByte(int index) { return (tsao_noiseTable[index >> 2] >> (8u * uint(index & 3))) & 255u; }
layout(local_size_x = 8, local_size_y = 8) in;

bool tsao_outside(ivec2 p) { return p.x >= k.size.x || p.y >= k.size.y; }
