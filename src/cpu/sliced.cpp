// The sliced estimators on the CPU: GTAO and the visibility bitmask (shaders/shared/ao_taps.h,
// gtao.h). With one slice a pixel (the presets': 6 taps, 3 steps a side) each row runs in
// passes, as SAO's does (stages.cpp), each in SIMD lanes: the set-up, the pattern numbers, the
// slice's frame, each of its taps, the bitmask's sectors (summed over every boundary, where the
// GPU walks their runs: tsao_bitmaskSliceSum), the finish (GTAO's arcs, the bent moment) and the
// power. The converged reference's fixed pattern runs the same passes slice after slice
// (fixedPatternRow); more slices in the effect run the whole pixel at a time (tsao_gtaoAtPixel).
// docs/log/PERFORMANCE.md, 2026-12-23 (later), has the numbers.
#include <algorithm>
#include <array>
#include <numeric>
#include <utility>

#include "cpu/kernels.h"
#include "cpu/stages.h"

namespace tsao::cpu {

using shader::ivec2;
using shader::uint;
using shader::vec2;
using shader::vec3;

namespace {

// Each pixel's pattern numbers (tsao_patternNumbers: the slice's turn and the step offset), for
// sample sequence kSequence (a constant here, as in stages.cpp's beginRow).
template <int kSequence>
__attribute__((noinline)) void numbersRow(const TsaoConstants& k0, int y, int x0, int w, float shift,
                                          float* __restrict turn, float* __restrict stepOffset) {
  TsaoConstants k = k0;
  k.sequence.x = kSequence;
  if (shift == 0.0f) {  // this frame's numbers (a young tile's further evaluations: shifted)
    TSAO_ROW_LOOP
    for (int x = 0; x < w; ++x) {
      const vec2 u = shader::tsao_patternNumbers(ivec2(x0 + x, y), k);
      turn[x] = u.x;
      stepOffset[x] = u.y;
    }
    return;
  }
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    const vec2 u = shader::tsao_patternNumbersShifted(ivec2(x0 + x, y), shift, k);
    turn[x] = u.x;
    stepOffset[x] = u.y;
  }
}

using NumbersRow = decltype(&numbersRow<0>);

NumbersRow numbersRowFor(int sequence) {
  constexpr NumbersRow kRows[] = {&numbersRow<shader::TSAO_SEQ_HALTON_BAYER>, &numbersRow<shader::TSAO_SEQ_IGN>,
                                  &numbersRow<shader::TSAO_SEQ_R2_BLUE>, &numbersRow<shader::TSAO_SEQ_STBN>,
                                  &numbersRow<shader::TSAO_SEQ_HILBERT_R2>};
  return kRows[sequenceSlot(sequence)];
}

// A pixel's slice from structures of arrays, field by field: an aggregate's load would keep the
// row loops out of SIMD lanes. (Always inlined: the callers' restrict pointers then hold.)
__attribute__((always_inline)) inline shader::TsaoGtaoSamples samplesAt(int x, const float* dirX, const float* dirY,
                                                                        const float* gamma, const float* cosGamma,
                                                                        const float* sinGamma, const float* projected,
                                                                        const float* horizonX, const float* horizonY,
                                                                        uint occluded, const float* moving,
                                                                        const float* mipSum) {
  shader::TsaoGtaoSamples g;
  g.s.screenDir = vec2(dirX[x], dirY[x]);
  g.s.gamma = gamma[x];
  g.s.cosGamma = cosGamma[x];
  g.s.sinGamma = sinGamma[x];
  g.s.projectedLength = projected[x];
  g.horizon = vec2(horizonX[x], horizonY[x]);
  g.occluded = occluded;
  g.moving = moving[x];
  g.mipSum = mipSum[x];
  return g;
}

// One row's slices (TsaoGtaoSamples) as structures of arrays.
struct SliceRows {
  float* dirX;  // TsaoGtaoSlice
  float* dirY;
  float* gamma;
  float* cosGamma;
  float* sinGamma;
  float* projected;
  float* horizonX;  // GTAO
  float* horizonY;
  uint* occluded;  // the bitmask
  float* moving;
  float* mipSum;

  shader::TsaoGtaoSamples load(int x) const {
    return samplesAt(x, dirX, dirY, gamma, cosGamma, sinGamma, projected, horizonX, horizonY, occluded[x], moving,
                     mipSum);
  }
  void store(int x, const shader::TsaoGtaoSamples& g) const {
    dirX[x] = g.s.screenDir.x;
    dirY[x] = g.s.screenDir.y;
    gamma[x] = g.s.gamma;
    cosGamma[x] = g.s.cosGamma;
    sinGamma[x] = g.s.sinGamma;
    projected[x] = g.s.projectedLength;
    horizonX[x] = g.horizon.x;
    horizonY[x] = g.horizon.y;
    occluded[x] = g.occluded;
    moving[x] = g.moving;
    mipSum[x] = g.mipSum;
  }
};

vec3 position(const AoRows& px, int x) { return vec3(px.cx[x], px.cy[x], px.cz[x]); }
vec3 normal(const AoRows& px, int x) { return vec3(px.nx[x], px.ny[x], px.nz[x]); }

// Each pixel's frame of slice `slice` of `slices` (tsao_gtaoSliceBegin), in SIMD lanes.
__attribute__((noinline)) void sliceBeginRow(int w, const AoRows& px, const float* turn, int slice, int slices,
                                             const SliceRows& out) {
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    const vec3 viewVec = normalize(-position(px, x));
    out.store(x,
              shader::tsao_gtaoSliceBegin(shader::tsao_gtaoSliceAngle(slice, slices, turn[x]), viewVec, normal(px, x)));
  }
}

// One tap (step j on side kSide) over a row, in SIMD lanes; the estimator (kBitmask) and the
// side are constants of each instance, so that only the estimator's own tap is computed. Each
// array its own restrict pointer, so that the vectorizer knows the stores alias no load.
template <bool kBitmask, int kSide, int kLayer>
__attribute__((noinline)) void tapOverRow(const shader::AoKernel& kern0, const TsaoConstants& k0, int y, int x0, int w,
                                          int j, int steps, const float* __restrict cx, const float* __restrict cy,
                                          const float* __restrict cz, const float* __restrict radius,
                                          const float* __restrict stepOffset, const float* __restrict dirX,
                                          const float* __restrict dirY, const float* __restrict gamma,
                                          const float* __restrict cosGamma, const float* __restrict sinGamma,
                                          const float* __restrict projected, float* __restrict horizonX,
                                          float* __restrict horizonY, uint* __restrict occluded,
                                          float* __restrict moving, float* __restrict mipSum) {
  shader::AoKernel kern = kern0;  // a local copy: its fields stay in registers
  TsaoConstants k = k0;
  k.options.x = kBitmask ? (k.options.x | shader::TSAO_OPT_BITMASK) : (k.options.x & ~shader::TSAO_OPT_BITMASK);
  // The second depth layer's uses (kLayer: bit 0 taps, bit 1 thickness), constants here too.
  constexpr int kLayerBits = ((kLayer & 1) != 0 ? shader::TSAO_OPT_LAYER_TAPS : 0) |
                             ((kLayer & 2) != 0 ? shader::TSAO_OPT_LAYER_THICKNESS : 0) |
                             (kLayer != 0 ? shader::TSAO_OPT_LAYER_INPUT : 0);
  k.options.x =
      (k.options.x & ~(shader::TSAO_OPT_LAYER_TAPS | shader::TSAO_OPT_LAYER_THICKNESS | shader::TSAO_OPT_LAYER_INPUT)) |
      kLayerBits;
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    shader::TsaoAoPixel p;
    p.c = vec3(cx[x], cy[x], cz[x]);
    p.n = vec3(0.0f, 0.0f, 1.0f);  // a tap reads the slice's frame, not the normal
    p.ssRadius = radius[x];
    p.background = false;  // a background pixel's taps are taken, and not used
    shader::TsaoGtaoSamples g =
        samplesAt(x, dirX, dirY, gamma, cosGamma, sinGamma, projected, horizonX, horizonY, occluded[x], moving, mipSum);
    g = kern.tsao_gtaoSliceTap(g, ivec2(x0 + x, y), p, normalize(-p.c), j, steps, kSide, stepOffset[x], k);
    horizonX[x] = g.horizon.x;
    horizonY[x] = g.horizon.y;
    occluded[x] = g.occluded;
    moving[x] = g.moving;
    mipSum[x] = g.mipSum;
  }
}

template <bool kBitmask, int kSide, int kLayer>
void tapRow(const shader::AoKernel& kern, const TsaoConstants& k, int y, int x0, int w, const AoRows& px,
            const float* stepOffset, int j, int steps, const SliceRows& s) {
  tapOverRow<kBitmask, kSide, kLayer>(kern, k, y, x0, w, j, steps, px.cx, px.cy, px.cz, px.radius, stepOffset, s.dirX,
                                      s.dirY, s.gamma, s.cosGamma, s.sinGamma, s.projected, s.horizonX, s.horizonY,
                                      s.occluded, s.moving, s.mipSum);
}

// tsao_bitmaskSliceSum with its loop written out (a fold over the boundaries), so that each
// boundary's angle is a constant and the row loop around it one straight-line body: clang does
// not unroll 33 boundaries inside a row loop by itself.
template <bool kMoment, int... kBoundary>
__attribute__((always_inline)) inline vec3 boundarySum(const shader::TsaoGtaoSlice& s, uint occluded,
                                                       std::integer_sequence<int, kBoundary...>) {
  constexpr float kStep = shader::TSAO_PI / float(shader::TSAO_BITMASK_SECTORS);
  vec3 sum(0.0f);
  ((sum +=
    shader::tsao_bitmaskBoundaryTerm(s, occluded, kBoundary, shader::tsao_cosSin(float(kBoundary) * kStep), kMoment)),
   ...);
  return sum;
}

// The bitmask's integrals over a row's slices (tsao_bitmaskSliceSum, equal to its walk), in
// SIMD lanes; with the bent moment or without (kMoment).
template <bool kMoment>
__attribute__((noinline)) void sumRow(int w, const float* __restrict gamma, const float* __restrict cosGamma,
                                      const float* __restrict sinGamma, const uint* __restrict occluded,
                                      float* __restrict walkX, float* __restrict walkY, float* __restrict walkZ) {
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    shader::TsaoGtaoSlice s;
    s.screenDir = vec2(1.0f, 0.0f);  // the integrals read the projected normal's angle alone
    s.gamma = gamma[x];
    s.cosGamma = cosGamma[x];
    s.sinGamma = sinGamma[x];
    s.projectedLength = 1.0f;
    const vec3 m =
        boundarySum<kMoment>(s, occluded[x], std::make_integer_sequence<int, shader::TSAO_BITMASK_SECTORS + 1>());
    walkX[x] = m.x;
    walkY[x] = m.y;
    walkZ[x] = m.z;
  }
}

// The row's results from its slices and walks (tsao_gtaoSumWalked, tsao_gtaoFinish), in SIMD
// lanes; the estimator (kBitmask) and the bent normals (kBent) are constants of each instance.
// (The power is applied after it.) A background pixel's result is selected field by field (a whole struct's select
// keeps the loop out of SIMD lanes).
template <bool kBitmask, bool kBent>
__attribute__((noinline)) void finishRow(
    const TsaoConstants& k0, int w, int steps, const float* __restrict cx, const float* __restrict cy,
    const float* __restrict cz, const float* __restrict nx, const float* __restrict ny, const float* __restrict nz,
    const float* __restrict background, const float* __restrict dirX, const float* __restrict dirY,
    const float* __restrict gamma, const float* __restrict cosGamma, const float* __restrict sinGamma,
    const float* __restrict projected, const float* __restrict horizonX, const float* __restrict horizonY,
    const float* __restrict moving, const float* __restrict mipSum, const float* __restrict walkX,
    const float* __restrict walkY, const float* __restrict walkZ, float* __restrict linear, float* __restrict movingOut,
    float* __restrict meanMip, float* __restrict bentX, float* __restrict bentY, float* __restrict bentZ) {
  TsaoConstants k = k0;
  k.options.x = kBitmask ? (k.options.x | shader::TSAO_OPT_BITMASK) : (k.options.x & ~shader::TSAO_OPT_BITMASK);
  k.options.x = kBent ? (k.options.x | shader::TSAO_OPT_BENT_NORMALS) : (k.options.x & ~shader::TSAO_OPT_BENT_NORMALS);
  const shader::TsaoAoResult none = shader::tsao_gtaoBackground();
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    const shader::TsaoGtaoSamples g = samplesAt(x, dirX, dirY, gamma, cosGamma, sinGamma, projected, horizonX, horizonY,
                                                0u /* walked already */, moving, mipSum);
    const vec3 viewVec = normalize(-vec3(cx[x], cy[x], cz[x]));
    const shader::TsaoGtaoSum t =
        shader::tsao_gtaoSumWalked(shader::tsao_gtaoSumBegin(), g, vec3(walkX[x], walkY[x], walkZ[x]), viewVec, k);
    const shader::TsaoAoResult r = shader::tsao_gtaoFinish(t, vec3(nx[x], ny[x], nz[x]), 1, steps, k);
    const bool bg = background[x] != 0.0f;
    linear[x] = bg ? none.linear : r.linear;
    movingOut[x] = bg ? none.movingTaps : r.movingTaps;
    meanMip[x] = bg ? none.meanMip : r.meanMip;
    bentX[x] = bg ? none.bent.x : r.bent.x;
    bentY[x] = bg ? none.bent.y : r.bent.y;
    bentZ[x] = bg ? none.bent.z : r.bent.z;
  }
}

// Every tap of each pixel's slice (`steps` a side) over a row, in SIMD lanes: the instance of the
// estimator, the side and the second depth layer's uses (taps, thickness).
void sliceTaps(const shader::AoKernel& kern, const TsaoConstants& k, int y, int x0, int w, const AoRows& px,
               const float* stepOffset, int steps, const SliceRows& slice) {
  using Tap = decltype(&tapRow<false, 0, 0>);
  constexpr Tap kTaps[2][2][4] = {
      {{&tapRow<false, 0, 0>, &tapRow<false, 0, 1>, &tapRow<false, 0, 0>, &tapRow<false, 0, 1>},
       {&tapRow<false, 1, 0>, &tapRow<false, 1, 1>, &tapRow<false, 1, 0>, &tapRow<false, 1, 1>}},
      {{&tapRow<true, 0, 0>, &tapRow<true, 0, 1>, &tapRow<true, 0, 2>, &tapRow<true, 0, 3>},
       {&tapRow<true, 1, 0>, &tapRow<true, 1, 1>, &tapRow<true, 1, 2>, &tapRow<true, 1, 3>}}};
  const bool haveLayer = kern.layer != nullptr;
  const int layer = (haveLayer && shader::tsao_layerUse(shader::TSAO_OPT_LAYER_TAPS, k) ? 1 : 0) |
                    (haveLayer && shader::tsao_layerUse(shader::TSAO_OPT_LAYER_THICKNESS, k) ? 2 : 0);
  const int b = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_BITMASK) ? 1 : 0;
  for (int j = 0; j < steps; ++j) {
    kTaps[b][0][layer](kern, k, y, x0, w, px, stepOffset, j, steps, slice);
    kTaps[b][1][layer](kern, k, y, x0, w, px, stepOffset, j, steps, slice);
  }
}

// Each pixel's walk over its slice's sectors (the bitmask's integrals, with the bent moment when
// asked); GTAO's are 0.
void sliceWalks(const TsaoConstants& k, int w, const SliceRows& slice, float* walkX, float* walkY, float* walkZ) {
  if (shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_BITMASK)) {
    const bool bent = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_BENT_NORMALS);
    (bent ? sumRow<true> : sumRow<false>)(w, slice.gamma, slice.cosGamma, slice.sinGamma, slice.occluded, walkX, walkY,
                                          walkZ);
  } else {
    std::fill_n(walkX, w, 0.0f);
    std::fill_n(walkY, w, 0.0f);
    std::fill_n(walkZ, w, 0.0f);
  }
}

// A row's working arrays, w floats each, kept per thread between rows: the pixels' set-up (rows
// 0-7), their slices (8-17), the pattern numbers (18, 19) and 10 more for the caller (20-29).
struct RowBuffers {
  static constexpr int kRows = 30;
  explicit RowBuffers(int w) {
    for (auto& r : rows()) {
      r.resize(static_cast<std::size_t>(w));
    }
    occluded().resize(static_cast<std::size_t>(w));
    px = {row(0), row(1), row(2), row(3), row(4), row(5), row(6), row(7)};
    slice = {row(8), row(9), row(10), row(11), row(12), row(13), row(14), row(15), occluded().data(), row(16), row(17)};
  }
  static std::array<std::vector<float>, kRows>& rows() {
    thread_local std::array<std::vector<float>, kRows> r;
    return r;
  }
  static std::vector<uint>& occluded() {
    thread_local std::vector<uint> o;
    return o;
  }
  float* row(int i) const { return rows()[static_cast<std::size_t>(i)].data(); }
  float* turn() const { return row(18); }
  float* stepOffset() const { return row(19); }
  AoRows px{};
  SliceRows slice{};
};

}  // namespace

// One slice a pixel: the span's passes. Returns its depth taps.
double oneSliceSpan(const shader::AoKernel& kern, const TsaoConstants& k, int y, int x0, int w, float shift,
                    const AoImages& out) {
  const int steps = shader::tsao_gtaoSteps(k);
  const bool bitmask = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_BITMASK);
  const bool bent = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_BENT_NORMALS);
  RowBuffers buf(w);
  auto row = [&](int i) { return buf.row(i); };
  const AoRows& px = buf.px;
  const SliceRows& slice = buf.slice;
  float* turn = buf.turn();
  float* stepOffset = buf.stepOffset();
  setupAoRow(kern, k, y, x0, w, px);
  numbersRowFor(k.sequence.x)(k, y, x0, w, shift, turn, stepOffset);
  sliceBeginRow(w, px, turn, 0, 1, slice);
  sliceTaps(kern, k, y, x0, w, px, stepOffset, steps, slice);
  // The walks (the bitmask's; GTAO's are 0) reuse the pattern numbers' rows.
  float* walkX = turn;
  float* walkY = stepOffset;
  float* walkZ = row(20);
  sliceWalks(k, w, slice, walkX, walkY, walkZ);
  constexpr decltype(&finishRow<false, false>) kFinish[2][2] = {{&finishRow<false, false>, &finishRow<false, true>},
                                                                {&finishRow<true, false>, &finishRow<true, true>}};
  float* ao = row(21);
  float* linear = row(22);
  float* movingOut = row(23);
  float* meanMip = row(24);
  float* bentX = row(25);
  float* bentY = row(26);
  float* bentZ = row(27);
  kFinish[bitmask][bent](k, w, steps, px.cx, px.cy, px.cz, px.nx, px.ny, px.nz, px.background, slice.dirX, slice.dirY,
                         slice.gamma, slice.cosGamma, slice.sinGamma, slice.projected, slice.horizonX, slice.horizonY,
                         slice.moving, slice.mipSum, walkX, walkY, walkZ, linear, movingOut, meanMip, bentX, bentY,
                         bentZ);
  // The power apart: g++ cannot call powf from SIMD lanes (clang calls libmvec's), and the
  // finish's loop then runs in them under both compilers.
  TSAO_ROW_LOOP  // g++: scalar (powf)
  for (int x = 0; x < w; ++x) {
    ao[x] = px.background[x] != 0.0f ? shader::tsao_gtaoBackground().ao : shader::tsao_gtaoPowered(linear[x], k);
  }
  double taps = 0;
  for (int x = 0; x < w; ++x) {
    shader::TsaoAoResult r;
    r.ao = ao[x];
    r.linear = linear[x];
    r.movingTaps = movingOut[x];
    r.meanMip = meanMip[x];
    r.bent = vec3(bentX[x], bentY[x], bentZ[x]);
    r.taps = px.background[x] != 0.0f ? 0.0f : float(2 * steps);
    storeAo(r, k, out, x0 + x, y);
    taps += r.taps;
  }
  return taps;
}

namespace {

// Adds each pixel's slice (its horizons or, given its walk, its sectors) to its sums over the
// slices so far (tsao_gtaoSumWalked), in SIMD lanes; the estimator and the bent normals are
// constants of each instance.
template <bool kBitmask, bool kBent>
__attribute__((noinline)) void addSliceRow(
    const TsaoConstants& k0, int w, const float* __restrict cx, const float* __restrict cy, const float* __restrict cz,
    const float* __restrict dirX, const float* __restrict dirY, const float* __restrict gamma,
    const float* __restrict cosGamma, const float* __restrict sinGamma, const float* __restrict projected,
    const float* __restrict horizonX, const float* __restrict horizonY, const float* __restrict moving,
    const float* __restrict mipSum, const float* __restrict walkX, const float* __restrict walkY,
    const float* __restrict walkZ, float* __restrict visibility, float* __restrict movingSum,
    float* __restrict mipTotal, float* __restrict bentX, float* __restrict bentY, float* __restrict bentZ) {
  TsaoConstants k = k0;
  k.options.x = kBitmask ? (k.options.x | shader::TSAO_OPT_BITMASK) : (k.options.x & ~shader::TSAO_OPT_BITMASK);
  k.options.x = kBent ? (k.options.x | shader::TSAO_OPT_BENT_NORMALS) : (k.options.x & ~shader::TSAO_OPT_BENT_NORMALS);
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    const shader::TsaoGtaoSamples g = samplesAt(x, dirX, dirY, gamma, cosGamma, sinGamma, projected, horizonX, horizonY,
                                                0u /* walked already */, moving, mipSum);
    shader::TsaoGtaoSum t;
    t.visibility = visibility[x];
    t.moving = movingSum[x];
    t.mipSum = mipTotal[x];
    t.bent = vec3(bentX[x], bentY[x], bentZ[x]);
    t = shader::tsao_gtaoSumWalked(t, g, vec3(walkX[x], walkY[x], walkZ[x]), normalize(-vec3(cx[x], cy[x], cz[x])), k);
    visibility[x] = t.visibility;
    movingSum[x] = t.moving;
    mipTotal[x] = t.mipSum;
    bentX[x] = t.bent.x;
    bentY[x] = t.bent.y;
    bentZ[x] = t.bent.z;
  }
}

// The converged reference's fixed pattern (`pattern.slices` slices at fixed angles, its steps at
// fixed offsets: tsao_gtaoAtPixel(p, 0.5, 0.5, ...)) over a row: each slice's passes as
// oneSliceSpan's, its sums added, then the finish over every slice. Returns the row's depth taps.
double fixedPatternRow(const shader::AoKernel& kern, const TsaoConstants& k, int y, const GtaoPattern& pattern,
                       const AoImages& out) {
  const int w = k.size.x;
  RowBuffers buf(w);
  auto row = [&](int i) { return buf.row(i); };
  const AoRows& px = buf.px;
  const SliceRows& slice = buf.slice;
  float* turn = buf.turn();
  float* stepOffset = buf.stepOffset();
  float* walk[3] = {row(20), row(21), row(22)};
  float* sum[6] = {row(23), row(24), row(25), row(26), row(27), row(28)};  // visibility, moving, mips, bent
  setupAoRow(kern, k, y, 0, w, px);
  std::fill_n(turn, w, 0.5f);
  std::fill_n(stepOffset, w, 0.5f);
  for (float* r : sum) {
    std::fill_n(r, w, 0.0f);
  }
  const bool bitmask = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_BITMASK);
  const bool bent = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_BENT_NORMALS);
  constexpr decltype(&addSliceRow<false, false>) kAdd[2][2] = {{&addSliceRow<false, false>, &addSliceRow<false, true>},
                                                               {&addSliceRow<true, false>, &addSliceRow<true, true>}};
  for (int i = 0; i < pattern.slices; ++i) {
    sliceBeginRow(w, px, turn, i, pattern.slices, slice);
    sliceTaps(kern, k, y, 0, w, px, stepOffset, pattern.steps, slice);
    sliceWalks(k, w, slice, walk[0], walk[1], walk[2]);
    kAdd[bitmask][bent](k, w, px.cx, px.cy, px.cz, slice.dirX, slice.dirY, slice.gamma, slice.cosGamma, slice.sinGamma,
                        slice.projected, slice.horizonX, slice.horizonY, slice.moving, slice.mipSum, walk[0], walk[1],
                        walk[2], sum[0], sum[1], sum[2], sum[3], sum[4], sum[5]);
  }
  double taps = 0;
  for (int x = 0; x < w; ++x) {
    shader::TsaoAoResult r = shader::tsao_gtaoBackground();
    if (px.background[x] == 0.0f) {
      shader::TsaoGtaoSum t;
      t.visibility = sum[0][x];
      t.moving = sum[1][x];
      t.mipSum = sum[2][x];
      t.bent = vec3(sum[3][x], sum[4][x], sum[5][x]);
      r = shader::tsao_gtaoFinish(t, normal(px, x), pattern.slices, pattern.steps, k);
    }
    storeAo(r, k, out, x, y);
    taps += r.taps;
  }
  return taps;
}

}  // namespace

double computeGtao(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<Image>& levels,
                   const GtaoPattern* fixedPattern, const AoImages& out, std::vector<float>& flat, LayerChain layer) {
  const shader::AoKernel kernel = flatKernel(in, levels, flat, layer);
  std::vector<double> rowTaps(static_cast<std::size_t>(k.size.y), 0.0);
  const bool rowPasses = fixedPattern == nullptr && shader::tsao_gtaoSlices(k) == 1;
  parallelRows(k.size.y, [&](int y) {
    if (fixedPattern != nullptr) {
      rowTaps[static_cast<std::size_t>(y)] = fixedPatternRow(kernel, k, y, *fixedPattern, out);
      return;
    }
    if (rowPasses) {
      rowTaps[static_cast<std::size_t>(y)] = oneSliceSpan(kernel, k, y, 0, k.size.x, 0.0f, out);
      return;
    }
    shader::AoKernel kern = kernel;  // a local copy: its fields stay in registers
    double taps = 0;
    for (int x = 0; x < k.size.x; ++x) {
      const ivec2 p(x, y);
      const shader::TsaoAoResult r = kern.tsao_effectAoAtPixel(p, k);
      storeAo(r, k, out, x, y);
      taps += r.taps;
    }
    rowTaps[static_cast<std::size_t>(y)] = taps;
  });
  return std::accumulate(rowTaps.begin(), rowTaps.end(), 0.0);
}

}  // namespace tsao::cpu
