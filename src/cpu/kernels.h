// C++ homes for the shared tap loops (shaders/shared/*_taps.h). Each struct defines the
// accessors a loop needs and then includes the loop, which becomes a member function; the
// GLSL entry points define the same accessors as functions.
#ifndef TSAO_CPU_KERNELS_H
#define TSAO_CPU_KERNELS_H

#include <vector>

#include "shared/ao.h"
#include "shared/bent.h"
#include "shared/blur.h"
#include "shared/temporal.h"
#include "tsao/cpu.h"

// Marks a row loop whose pixels are independent, so that it runs in SIMD lanes. clang: `omp
// simd` (and -Wpass-failed, an error under -Werror, when a loop does not vectorize). g++:
// `GCC ivdep` instead, since its `omp simd` turns each private struct of the shared code (a
// TsaoAoState, a vec2) into an array per lane that its vectorizer cannot widen, while under
// ivdep the structs are split into scalars and the loop vectorizes: the g++ steady frame at
// 1080p went from 2.9x the clang build's to the figure in docs/log/PERFORMANCE.md (2026-12-18, g++).
#if defined(__clang__)
#define TSAO_ROW_LOOP _Pragma("omp simd")
#else
#define TSAO_ROW_LOOP _Pragma("GCC ivdep")
#endif

namespace tsao::shader {

// Reads the CSZ mip chain (level 0 is full resolution) from one flat buffer, level l at
// offset[l] with row length width[l], so that a vectorized loop gathers from one base pointer;
// and the optional input normals.
struct AoKernel {
  const float* data = nullptr;
  const float* layer = nullptr;  // the second depth layer's chain, laid out as `data` (or null)
  int offset[TSAO_MAX_MIP_LEVELS] = {};
  int width[TSAO_MAX_MIP_LEVELS] = {};
  int height[TSAO_MAX_MIP_LEVELS] = {};
  const ImageView<glm::vec3>* normals = nullptr;

  float tsao_loadCsz(ivec2 t, int mip) const { return data[offset[mip] + t.y * width[mip] + t.x]; }
  ivec2 tsao_mipSize(int mip) const { return ivec2(width[mip], height[mip]); }
  float tsao_loadLayer(ivec2 t, int mip) const { return layer[offset[mip] + t.y * width[mip] + t.x]; }
  // The frame's pixel p (the normals: cpu::frameInputs, the frame's part of the inputs).
  vec3 tsao_loadNormal(ivec2 p) const {  // component loads (see TemporalKernel::tsao_loadMotion)
    const float* n = &normals->at(p.x, p.y).x;
    return vec3(n[0], n[1], n[2]);
  }

#include "shared/ao_taps.h"
};

// Reads (ao, camera distance) for the bilateral blur from two images of the frame (the CSZ with
// its row stride: cpu::CszView), and each pixel's history length from a third (plain pointers,
// so that a vectorized row loop can gather).
struct BlurKernel {
  const float* ao = nullptr;
  const float* csz = nullptr;
  int cszStride = 0;
  const float* frames = nullptr;  // the history's frame count; null: none (0 frames)
  int width = 0;

  vec2 tsao_loadBlurTap(ivec2 p) const { return vec2(ao[p.y * width + p.x], abs(csz[p.y * cszStride + p.x])); }
  float tsao_loadBlurFrames(ivec2 p) const { return frames != nullptr ? frames[p.y * width + p.x] : 0.0f; }

#include "shared/blur_taps.h"
};

// What the temporal pass reads: this frame's AO and depth, the motion and the history (plain
// pointers to images of the pipeline's frame; the CSZ and the motion with their row strides,
// since with a guard band they are the frame's part of larger images: cpu::CszView,
// cpu::frameInputs).
struct TemporalImages {
  const float* currentData = nullptr;  // accumulation input (tsao_accumulationInput)
  const float* movingTapsData = nullptr;
  const float* cszData = nullptr;
  int cszStride = 0;
  const glm::vec2* motionData = nullptr;
  int motionStride = 0;
  vec2 motionScale = vec2(1.0f);  // TsaoConstants.motionScale.xy
  const float* historyAoData = nullptr;
  const float* historySamplesData = nullptr;
  const float* historyCountData = nullptr;
  const float* historyZData = nullptr;
  int width = 0;
  int clampWindow = 1;  // the clamp window of TemporalKernel (kWindow 0); the CPU effect's rows fix theirs
};

// The temporal pass over TemporalImages. kWindow > 0: the clamp window's radius as a constant of
// the code (a row loop's; g++ unrolls the window only then, and vectorizes the row only
// unrolled: a radius read from a field, even one set just before the loop, it does not fold).
template <int kWindow>
struct TemporalKernelT : TemporalImages {
  vec2 tsao_loadCurrent(ivec2 p) const {
    const int i = p.y * width + p.x;
    return vec2(currentData[i], movingTapsData[i]);
  }
  float tsao_loadCurrentZ(ivec2 p) const { return abs(cszData[p.y * cszStride + p.x]); }
  // Component loads: a whole-vec2 load is an aggregate the vectorizer cannot widen.
  vec2 tsao_loadMotion(ivec2 p) const {
    const float* m = &motionData[p.y * motionStride + p.x].x;
    return vec2(m[0] * motionScale.x, m[1] * motionScale.y);
  }
  vec3 tsao_loadHistory(ivec2 p) const {
    const int i = p.y * width + p.x;
    return vec3(historyAoData[i], historySamplesData[i], historyCountData[i]);
  }
  float tsao_loadPrevZ(ivec2 p) const { return historyZData[p.y * width + p.x]; }
  int tsao_clampWindow() const { return kWindow > 0 ? kWindow : clampWindow; }

#include "shared/temporal_taps.h"
};
using TemporalKernel = TemporalKernelT<0>;

// The bent normal's temporal step (shared/bent_taps.h): the temporal pass's images and the
// moments, this frame's (three planes of `plane` floats) and the history's. kInside: every pixel
// it runs at has its window inside the image (a row's inside, away from the first and last rows
// and columns), so that the window's texels need no clamp and the vectorizer loads each of its
// columns from the planes as a run of consecutive pixels instead of lane by lane.
template <bool kInside>
struct BentKernelT : TemporalKernel {
  const float* currentBent = nullptr;
  int plane = 0;
  const float* historyBent = nullptr;  // glm::vec3 each, as flat floats

  vec3 tsao_loadCurrentBent(ivec2 p) const {
    const int i = p.y * width + p.x;
    return vec3(currentBent[i], currentBent[plane + i], currentBent[2 * plane + i]);
  }
  ivec2 tsao_bentWindowTexel(ivec2 q, ivec2 last) const { return kInside ? q : clamp(q, ivec2(0), last); }
  // Component loads at a float index (3 i + c): a gather's index scales by 1, 2, 4 or 8 bytes,
  // so a vec3's stride of 12 keeps g++ from gathering them and the row loop from its SIMD lanes.
  vec3 tsao_loadHistoryBent(ivec2 p) const {
    const int i = 3 * (p.y * width + p.x);
    return vec3(historyBent[i], historyBent[i + 1], historyBent[i + 2]);
  }

#include "shared/bent_taps.h"
};
using BentKernel = BentKernelT<false>;

}  // namespace tsao::shader

#endif
