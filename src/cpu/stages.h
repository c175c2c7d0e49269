// The passes of the CPU pipeline, in order. Each fills images the caller owns; all run in
// parallel over rows. Shared by CpuEffect and the converged reference.
#ifndef TSAO_CPU_STAGES_H
#define TSAO_CPU_STAGES_H

#include <functional>
#include <vector>

#include "core/frame_constants.h"
#include "shared/ao.h"
#include "shared/resolution.h"
#include "tsao/cpu.h"

namespace tsao::shader {
struct TemporalImages;  // cpu/kernels.h
struct AoKernel;        // cpu/kernels.h
}  // namespace tsao::shader

namespace tsao::cpu {

// The option bits the temporal pass reads (shaders/shared/temporal*.h).
inline constexpr int kTemporalOptionBits =
    shader::TSAO_OPT_DEPTH_TERM | shader::TSAO_OPT_VELOCITY_TERM | shader::TSAO_OPT_SAMPLES_TERM |
    shader::TSAO_OPT_SAMPLES_MAX | shader::TSAO_OPT_COMBINE_PRINTED | shader::TSAO_OPT_DEPTH_RATIO_PRINTED |
    shader::TSAO_OPT_USE_HISTORY | shader::TSAO_OPT_TEMPORAL | shader::TSAO_OPT_SAMPLES_DISOCCLUSION |
    shader::TSAO_OPT_CONFIDENCE | shader::TSAO_OPT_CUBIC_HISTORY | shader::TSAO_OPT_ACCUMULATE;
// Those bits in a frame with history under the library's defaults, whichever temporal filter
// and history fetch (TSAO_OPT_ACCUMULATE, TSAO_OPT_CUBIC_HISTORY) are chosen. The CPU's
// temporal pass compiles its row loop with them as constants as well as generically (a test
// checks them against deriveConstants): g++ vectorizes only the folded loop (docs/log/PERFORMANCE.md,
// 2026-12-18, g++).
inline constexpr int kDefaultTemporalOptions = shader::TSAO_OPT_DEPTH_TERM | shader::TSAO_OPT_VELOCITY_TERM |
                                               shader::TSAO_OPT_SAMPLES_TERM | shader::TSAO_OPT_SAMPLES_MAX |
                                               shader::TSAO_OPT_USE_HISTORY | shader::TSAO_OPT_TEMPORAL |
                                               shader::TSAO_OPT_CONFIDENCE;
// Whether a frame's constants may run the folded temporal row.
inline bool temporalOptionsFold(int options) {
  const int chosen = shader::TSAO_OPT_CUBIC_HISTORY | shader::TSAO_OPT_ACCUMULATE;
  return (options & kTemporalOptionBits & ~chosen) == kDefaultTemporalOptions;
}

// Where sample sequence `sequence` (TSAO_SEQ_*) sits in a table of row-loop instances, one per
// sequence in noise.h's order: its own slot, or for any other value the last's.
inline int sequenceSlot(int sequence) {
  return sequence >= 0 && sequence < shader::TSAO_SEQ_HILBERT_R2 ? sequence : shader::TSAO_SEQ_HILBERT_R2;
}

// Level 0 of a CSZ chain as the pipeline's frame sees it: with a guard band the frame is a
// rectangle of the chain (its pixel p is the chain's p + band), without one the whole chain.
struct CszView {
  const float* data = nullptr;  // the frame's pixel (0, 0)
  int stride = 0;               // the chain's row length
  float at(int x, int y) const { return data[static_cast<std::ptrdiff_t>(y) * stride + x]; }
};
CszView frameCsz(const Image& level0, const TsaoConstants& k);

// The frame's part of the pipeline's inputs (the caller's, or the half-resolution ones, which
// cover the chain): views of k.size starting at the band, with the inputs' strides.
CpuFrameInputs frameInputs(const CpuFrameInputs& chainInputs, const TsaoConstants& k);
// The output rect's part of the caller's full-resolution inputs.
CpuFrameInputs rectInputs(const CpuFrameInputs& in, const OutputRect& rect);

// Runs body(y) for every row y in [0, height), in parallel.
void parallelRows(int height, const std::function<void(int)>& body);

// Checks sizes and values of every given input; names the image, the pixel and the problem.
Status validateInputs(const CpuFrameInputs& in);

// Level 0 of the CSZ chain over the whole chain (the frame and its guard band; `in` covers the
// chain): camera distance with the moving bit (sign). `moving`, the frame's size, gets 1/0.
void buildCsz(const CpuFrameInputs& in, const TsaoConstants& k, Image& csz, Image& moving);

// Levels 1.. of the chain from level 0 by the rotated-grid rule; `levels` has k.size.z images.
void buildMips(const TsaoConstants& k, std::vector<Image>& levels);

// The second depth layer's chain (`in.secondDepth`, over the chain as buildCsz), sized as the
// first's `levels`: level 0 the layer's camera distance, never nearer than the first layer's,
// then buildMips, whose rule keeps the same texel as the first layer's chain.
void buildLayerChain(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<Image>& levels,
                     std::vector<Image>& layer);
// The second depth layer lies at or behind the first at every pixel; the error names the pixel.
Status checkLayerBehind(const CpuFrameInputs& in, const TsaoConstants& k);

struct AoImages {
  Image* ao = nullptr;                 // SAO's clamped visibility
  Image* accumulate = nullptr;         // optional: what the temporal pass accumulates
  Image* movingTaps = nullptr;         // optional
  Image* mipLevel = nullptr;           // optional
  std::vector<float>* bent = nullptr;  // optional (GTAO, TSAO_OPT_BENT_NORMALS): the bent
                                       // normal's moment, as three planes of w x h (x, y, z)
};

// AO at every pixel, with the effect's tap pattern (tsao_effectPattern) or, when `fixedPattern`
// is given, that pattern at every pixel. Returns the depth taps taken. The tap loop reads the
// chain from one copy of its levels end to end: `flat`, resized as needed (a caller that keeps
// it from frame to frame allocates it once; see CpuEffect's first frame).
// `layer`: the second depth layer's chain (TSAO_OPT_LAYER_INPUT), copied into `layerFlat`.
struct LayerChain {
  const std::vector<Image>* levels = nullptr;
  std::vector<float>* flat = nullptr;
};
double computeAo(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<Image>& levels,
                 const shader::TsaoTapPattern* fixedPattern, const AoImages& out, std::vector<float>& flat,
                 LayerChain layer = {});

// Shared by the AO passes (stages.cpp for SAO, sliced.cpp for GTAO and the bitmask):
// The AO kernel over one flat copy of the CSZ chain (1.33x level 0), so that a vectorized tap
// loop gathers from one base pointer; `flat` keeps the copy alive. `copied`: the copies are
// this frame's already (an AO pass made them), only the kernel is wanted.
shader::AoKernel flatKernel(const CpuFrameInputs& in, const std::vector<Image>& levels, std::vector<float>& flat,
                            LayerChain layer = {}, bool copied = false);
// More taps where the history is short (TSAO_OPT_YOUNG_TAPS; shaders/vk/ao.comp does the same
// per workgroup): in each TSAO_GROUP_SIZE-square tile of the frame with a young pixel
// (tsao_youngPixel, on `history`: the temporal pass's images before it runs), every pixel's
// result gains tsao_youngEvaluations' shifted patterns' evaluations, averaged and stored over
// the AO pass's. Returns the taps it added. `flat` and `layer`: the AO pass's copies.
// With linear accumulation (the images then hold each pixel's whole result) the further
// evaluations run as the AO pass's row loops (aoSpan, oneSliceSpan) over each run of young tiles,
// into `scratch`; otherwise, and for GTAO at more than one slice, per pixel in scalar code.
struct YoungScratch {
  Image ao, accumulate, movingTaps, mipLevel;
  std::vector<float> bent;
};
double youngTiles(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<Image>& levels,
                  const shader::TemporalImages& history, const AoImages& out, std::vector<float>& flat,
                  LayerChain layer, YoungScratch& scratch);
// Writes one pixel's result into the images the caller asked for.
void storeAo(const shader::TsaoAoResult& r, const TsaoConstants& k, const AoImages& out, int x, int y);
// One row's per-pixel set-up (tsao_aoSetup), in SIMD lanes, as structures of arrays of w.
struct AoRows {
  float* cx;  // view position
  float* cy;
  float* cz;
  float* nx;  // normal
  float* ny;
  float* nz;
  float* radius;      // ssRadius
  float* background;  // 1 or 0
};
// Pixels [x0, x0 + w) of row y.
void setupAoRow(const shader::AoKernel& kern, const TsaoConstants& k, int y, int x0, int w, const AoRows& rows);
// The estimators' row passes over pixels [x0, x0 + w) of row y, stored into `out` there, with
// the effect's pattern shifted by `shift` (tsao_effectPatternShifted, tsao_patternNumbersShifted;
// 0: this frame's): SAO's spiral (or `fixedPattern` at every pixel), and GTAO or the bitmask at
// one slice a pixel. computeAo and computeGtao run them over whole rows, cpu::youngTiles over
// the young tiles. Each returns the depth taps taken.
double aoSpan(const shader::AoKernel& kernel, const TsaoConstants& k, int y, int x0, int w, float shift,
              const shader::TsaoTapPattern* fixedPattern, const AoImages& out);
double oneSliceSpan(const shader::AoKernel& kern, const TsaoConstants& k, int y, int x0, int w, float shift,
                    const AoImages& out);

// The converged GTAO reference's pattern: slices over the half turn at fixed angles, steps at
// fixed offsets.
struct GtaoPattern {
  int slices = 16;
  int steps = 8;
};

// GTAO at every pixel (shaders/shared/gtao.h), with the effect's slices and steps this frame or,
// when `fixedPattern` is given, that pattern. Returns the depth taps taken.
double computeGtao(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<Image>& levels,
                   const GtaoPattern* fixedPattern, const AoImages& out, std::vector<float>& flat,
                   LayerChain layer = {});

// Half resolution's downsampled inputs (shaders/shared/resolution.h): the kept child of each
// 2x2 block with its motion in half-frame UV units, normal and mask.
struct HalfInputs {
  std::vector<float> depth;
  std::vector<glm::vec2> motion;
  std::vector<glm::vec3> normals;  // empty without input normals
  std::vector<std::uint8_t> mask;  // empty without a mask
  std::vector<float> second;       // the kept child's second depth layer; empty without one
  std::vector<int> kept;           // scratch: each half pixel's kept child, as an index into the inputs

  // The images above as the pipeline's inputs (the camera and the rest as in `full`).
  CpuFrameInputs view(const CpuFrameInputs& full, int w, int h) const;
};

// Fills `out` for the half frame's CSZ chain of `k` (the half frame and its band; options.zw: the
// full output's size) from the caller's full-resolution inputs.
void downsampleInputs(const CpuFrameInputs& in, const TsaoConstants& k, HalfInputs& out);

// The half frame's AO `halfAo` to the caller's output: tsao_upsampleAo on the full-resolution
// depth's camera distances (`in`: the output rect's inputs, rectInputs) and the kept children's
// (level 0 of the half CSZ chain).
void upsampleAo(const CpuFrameInputs& in, const TsaoConstants& k, const Image& halfAo, CszView halfCsz, Image& out);

// The bent normal's temporal step (shaders/shared/bent_taps.h): this frame's moments `current`
// blended with the history's under each pixel's AO history weight `similarity` (0 everywhere
// when `historyValid` is false) into `out`. `images` as the temporal pass read them.
struct TemporalBent {
  const std::vector<float>* current = nullptr;  // three planes (AoImages::bent)
  const std::vector<glm::vec3>* history = nullptr;
  const Image* similarity = nullptr;
  bool historyValid = false;
};
void bentTemporal(const shader::TemporalImages& images, const TsaoConstants& k, const TemporalBent& bent,
                  std::vector<glm::vec3>& out);

// The output's bent normals from the pipeline's filtered moments: their directions at full
// resolution; at half (k.options.zw: the full size) upsampled as the AO is (tsao_bentUpsample),
// on the full depth's camera distances and the half CSZ level 0.
void bentOutput(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<glm::vec3>& moments, CszView csz,
                NormalImage& out);

// Bilateral blur of `src` into `dst` along both axes (`tmp` is scratch); `frames`, when given,
// holds each pixel's history length, which sets its blur strength (tsao_blurStrength).
void blurImage(const TsaoConstants& k, const Image& src, CszView csz, const Image* frames, Image& tmp, Image& dst);

}  // namespace tsao::cpu

#endif
