// Binding 0 of every pass: the per-frame constants (shaders/shared/constants.h), std140.
#extension GL_GOOGLE_include_directive : require
#include "shared/constants.h"
layout(std140, set = 0, binding = 0) uniform Frame { TsaoConstants k; };
layout(local_size_x = 8, local_size_y = 8) in;

bool tsao_outside(ivec2 p) { return p.x >= k.size.x || p.y >= k.size.y; }
