// C++ homes for the shared tap loops (shaders/shared/*_taps.h). Each struct defines the
// accessors a loop needs and then includes the loop, which becomes a member function; the
// GLSL entry points define the same accessors as functions.
#ifndef TSAO_CPU_KERNELS_H
#define TSAO_CPU_KERNELS_H

#include <vector>

#include "shared/ao.h"
#include "shared/blur.h"
#include "shared/temporal.h"
#include "tsao/cpu.h"

namespace tsao::shader {

// Reads the CSZ mip chain (level 0 is full resolution) and the optional input normals.
struct AoKernel {
  const Image* levels = nullptr;
  const ImageView<glm::vec3>* normals = nullptr;

  float tsao_loadCsz(ivec2 t, int mip) const { return levels[mip].at(t.x, t.y); }
  ivec2 tsao_mipSize(int mip) const { return ivec2(levels[mip].width, levels[mip].height); }
  vec3 tsao_loadNormal(ivec2 p) const { return normals->at(p.x, p.y); }

#include "shared/ao_taps.h"
};

// Reads (ao, camera distance) for the bilateral blur.
struct BlurKernel {
  const Image* ao = nullptr;
  const Image* csz = nullptr;

  vec2 tsao_loadBlurTap(ivec2 p) const { return vec2(ao->at(p.x, p.y), abs(csz->at(p.x, p.y))); }

#include "shared/blur_taps.h"
};

// Reads this frame's AO and depth, the motion and the history for the temporal pass.
struct TemporalKernel {
  const Image* currentImage = nullptr;  // accumulation input (tsao_accumulationInput)
  const Image* movingTapsImage = nullptr;
  const Image* cszImage = nullptr;
  const ImageView<glm::vec2>* motionImage = nullptr;
  const Image* historyAoImage = nullptr;
  const Image* historySamplesImage = nullptr;
  const Image* historyZImage = nullptr;

  vec2 tsao_loadCurrent(ivec2 p) const { return vec2(currentImage->at(p.x, p.y), movingTapsImage->at(p.x, p.y)); }
  float tsao_loadCurrentZ(ivec2 p) const { return abs(cszImage->at(p.x, p.y)); }
  vec2 tsao_loadMotion(ivec2 p) const { return motionImage->at(p.x, p.y); }
  vec2 tsao_loadHistory(ivec2 p) const {
    return vec2(historyAoImage->at(p.x, p.y), historySamplesImage->at(p.x, p.y));
  }
  float tsao_loadPrevZ(ivec2 p) const { return historyZImage->at(p.x, p.y); }

#include "shared/temporal_taps.h"
};

}  // namespace tsao::shader

#endif
