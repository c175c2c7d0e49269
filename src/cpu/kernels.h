// C++ homes for the shared tap loops (shaders/shared/*_taps.h). Each struct defines the
// accessors a loop needs and then includes the loop, which becomes a member function; the
// GLSL entry points define the same accessors as functions.
#ifndef TSAO_CPU_KERNELS_H
#define TSAO_CPU_KERNELS_H

#include <vector>

#include "shared/ao.h"
#include "shared/blur.h"
#include "tsao/cpu.h"

namespace tsao::shader {

// Reads the CSZ mip chain (level 0 is full resolution).
struct AoKernel {
  const Image* levels = nullptr;

  float tsao_loadCsz(ivec2 t, int mip) const { return levels[mip].at(t.x, t.y); }
  ivec2 tsao_mipSize(int mip) const { return ivec2(levels[mip].width, levels[mip].height); }

#include "shared/ao_taps.h"
};

// Reads (ao, camera distance) for the bilateral blur.
struct BlurKernel {
  const Image* ao = nullptr;
  const Image* csz = nullptr;

  vec2 tsao_loadBlurTap(ivec2 p) const { return vec2(ao->at(p.x, p.y), abs(csz->at(p.x, p.y))); }

#include "shared/blur_taps.h"
};

}  // namespace tsao::shader

#endif
