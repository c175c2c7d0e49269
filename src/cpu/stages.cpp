#include "cpu/stages.h"

#include <atomic>
#include <cmath>
#include <numeric>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "cpu/kernels.h"

namespace tsao::cpu {

using shader::ivec2;
using shader::vec2;
using shader::vec3;

void parallelRows(int height, const std::function<void(int)>& body) {
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y) {
      body(y);
    }
  });
}

namespace {

template <class T>
Status checkSize(const ImageView<T>& v, std::string_view name, int w, int h) {
  if (v.width != w || v.height != h) {
    return Status::error(
        ErrorCode::InvalidInput,
        fmt::format("{} image is {}x{} but the depth image is {}x{}: sizes must match", name, v.width, v.height, w, h));
  }
  if (v.stride != 0 && v.stride < v.width) {
    return Status::error(ErrorCode::InvalidInput,
                         fmt::format("{} image: stride {} is smaller than its width {}", name, v.stride, v.width));
  }
  return {};
}

// Row scans for validateInputs: branch-free over the row's floats (& on bools; v - v == 0 is
// false exactly for an infinite or NaN v), so that they run in SIMD lanes.
__attribute__((noinline)) static bool depthRowBad(const float* __restrict row, int w) {
  int any = 0;
#pragma omp simd reduction(| : any)
  for (int x = 0; x < w; ++x) {
    any |= ((row[x] >= 0.0f) & (row[x] <= 1.0f)) ? 0 : 1;
  }
  return any != 0;
}

__attribute__((noinline)) static bool notFiniteRow(const float* __restrict row, int n) {
  int any = 0;
#pragma omp simd reduction(| : any)
  for (int i = 0; i < n; ++i) {
    any |= (row[i] - row[i]) == 0.0f ? 0 : 1;
  }
  return any != 0;
}

__attribute__((noinline)) static bool zeroLengthRow(const float* __restrict row, int w) {
  int any = 0;
#pragma omp simd reduction(| : any)
  for (int x = 0; x < w; ++x) {
    const float l = row[3 * x] * row[3 * x] + row[3 * x + 1] * row[3 * x + 1] + row[3 * x + 2] * row[3 * x + 2];
    any |= l > 0.0f ? 0 : 1;
  }
  return any != 0;
}

// First pixel (x, y) of a w x h image where `bad(x, y)` holds, or (-1, -1). Rows are scanned in
// parallel by `rowBad(y)` (every frame checks every input pixel: docs/log/PERFORMANCE.md has the
// cost); only the first row it flags is searched pixel by pixel.
template <class RowBad, class F>
ivec2 firstBadPixel(int w, int h, RowBad rowBad, F bad) {
  std::atomic<int> firstRow{h};
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end() && y < firstRow.load(std::memory_order_relaxed); ++y) {
      if (rowBad(y)) {
        int seen = firstRow.load();
        while (y < seen && !firstRow.compare_exchange_weak(seen, y)) {
        }
        return;
      }
    }
  });
  const int y = firstRow.load();
  for (int x = 0; y < h && x < w; ++x) {
    if (bad(x, y)) {
      return ivec2(x, y);
    }
  }
  return ivec2(-1, -1);
}

// The same over one view: `rowBad` scans a row's floats, `bad` tests a texel.
template <class T, class RowBad, class F>
ivec2 findBad(const ImageView<T>& v, RowBad rowBad, F bad) {
  const int stride = v.stride ? v.stride : v.width;
  return firstBadPixel(
      v.width, v.height,
      [&](int y) {
        return rowBad(reinterpret_cast<const float*>(v.data + static_cast<std::size_t>(y) * stride), v.width);
      },
      [&](int x, int y) { return bad(v.at(x, y)); });
}

}  // namespace

Status validateInputs(const CpuFrameInputs& in) {
  if (in.depth.empty()) {
    return Status::error(ErrorCode::InvalidInput, "depth image is missing: it is required");
  }
  if (in.motion.empty()) {
    return Status::error(ErrorCode::InvalidInput,
                         "motion image is missing: it is required (use zeros for a static camera and scene)");
  }
  const int w = in.depth.width;
  const int h = in.depth.height;
  if (w <= 0 || h <= 0) {
    return Status::error(ErrorCode::InvalidInput,
                         fmt::format("depth image is {}x{}: width and height must be positive", w, h));
  }
  if (in.depth.stride != 0 && in.depth.stride < w) {
    return Status::error(ErrorCode::InvalidInput,
                         fmt::format("depth image: stride {} is smaller than its width {}", in.depth.stride, w));
  }
  if (Status st = checkSize(in.motion, "motion", w, h); !st) {
    return st;
  }
  if (!in.movingMask.empty()) {
    if (Status st = checkSize(in.movingMask, "moving mask", w, h); !st) {
      return st;
    }
  }
  if (!in.normals.empty()) {
    if (Status st = checkSize(in.normals, "normals", w, h); !st) {
      return st;
    }
  }
  if (!in.secondDepth.empty()) {
    if (Status st = checkSize(in.secondDepth, "second depth layer", w, h); !st) {
      return st;
    }
    const ivec2 q = findBad(in.secondDepth, depthRowBad, [](float d) { return !(d >= 0.0f && d <= 1.0f); });
    if (q.x >= 0) {
      return Status::error(ErrorCode::InvalidInput,
                           fmt::format("second depth layer image: pixel ({}, {}) holds {}; hardware depth must be "
                                       "finite and in [0, 1]",
                                       q.x, q.y, in.secondDepth.at(q.x, q.y)));
    }
  }
  ivec2 p = findBad(in.depth, depthRowBad, [](float d) { return !(d >= 0.0f && d <= 1.0f); });
  if (p.x >= 0) {
    return Status::error(
        ErrorCode::InvalidInput,
        fmt::format("depth image: pixel ({}, {}) holds {}; hardware depth must be finite and in [0, 1]", p.x, p.y,
                    in.depth.at(p.x, p.y)));
  }
  p = findBad(
      in.motion, [](const float* row, int n) { return notFiniteRow(row, 2 * n); },
      [](glm::vec2 m) { return !std::isfinite(m.x) || !std::isfinite(m.y); });
  if (p.x >= 0) {
    return Status::error(ErrorCode::InvalidInput, fmt::format("motion image: pixel ({}, {}) is not finite", p.x, p.y));
  }
  if (!in.normals.empty()) {
    p = findBad(
        in.normals, [](const float* row, int n) { return notFiniteRow(row, 3 * n) || zeroLengthRow(row, n); },
        [](glm::vec3 n) {
          return !std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z) || !(glm::dot(n, n) > 0.0f);
        });
    if (p.x >= 0) {
      return Status::error(ErrorCode::InvalidInput,
                           fmt::format("normals image: pixel ({}, {}) is not a finite non-zero vector", p.x, p.y));
    }
  }
  return {};
}

CszView frameCsz(const Image& level0, const TsaoConstants& k) {
  return {level0.pixels.data() + static_cast<std::ptrdiff_t>(k.band.y) * level0.width + k.band.x, level0.width};
}

namespace {

template <class T>
ImageView<T> subView(const ImageView<T>& v, int x, int y, int w, int h) {
  if (v.empty()) {
    return v;
  }
  const int stride = v.stride ? v.stride : v.width;
  return {v.data + static_cast<std::ptrdiff_t>(y) * stride + x, w, h, stride};
}

}  // namespace

CpuFrameInputs rectInputs(const CpuFrameInputs& in, const OutputRect& r) {
  CpuFrameInputs v = in;
  v.depth = subView(in.depth, r.x, r.y, r.width, r.height);
  v.motion = subView(in.motion, r.x, r.y, r.width, r.height);
  v.movingMask = subView(in.movingMask, r.x, r.y, r.width, r.height);
  v.normals = subView(in.normals, r.x, r.y, r.width, r.height);
  v.secondDepth = subView(in.secondDepth, r.x, r.y, r.width, r.height);
  v.output = {};
  return v;
}

CpuFrameInputs frameInputs(const CpuFrameInputs& chainInputs, const TsaoConstants& k) {
  return rectInputs(chainInputs, OutputRect{k.band.x, k.band.y, k.size.x, k.size.y});
}

void buildCsz(const CpuFrameInputs& in, const TsaoConstants& k, Image& csz, Image& moving) {
  const bool haveMask = !in.movingMask.empty();
  const ivec2 chain = shader::tsao_chainSize(k);
  const vec2 scale(k.motionScale.x, k.motionScale.y);
  parallelRows(chain.y, [&](int y) {
    for (int x = 0; x < chain.x; ++x) {
      const bool masked = haveMask && in.movingMask.at(x, y) != 0;
      const ivec2 p(x - k.band.x, y - k.band.y);  // the frame's pixel
      const float v = shader::tsao_cszFromInputs(p, in.depth.at(x, y), masked, in.motion.at(x, y) * scale, k);
      csz.at(x, y) = v;
      if (p.x >= 0 && p.y >= 0 && p.x < k.size.x && p.y < k.size.y) {
        moving.at(p.x, p.y) = shader::tsao_cszMoving(v) ? 1.0f : 0.0f;
      }
    }
  });
}

void buildLayerChain(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<Image>& levels,
                     std::vector<Image>& layer) {
  layer.resize(levels.size());
  for (std::size_t l = 0; l < levels.size(); ++l) {
    if (layer[l].width != levels[l].width || layer[l].height != levels[l].height) {
      layer[l].resize(levels[l].width, levels[l].height);
    }
  }
  const ivec2 chain = shader::tsao_chainSize(k);
  const Image& csz = levels[0];
  parallelRows(chain.y, [&](int y) {
    for (int x = 0; x < chain.x; ++x) {
      const float z2 = shader::tsao_cameraDistance(in.secondDepth.at(x, y), k.cszInfo);
      layer[0].at(x, y) = std::max(z2, shader::tsao_cszDistance(csz.at(x, y)));
    }
  });
  buildMips(k, layer);
}

Status checkLayerBehind(const CpuFrameInputs& in, const TsaoConstants& k) {
  // Nearer is a smaller hardware depth with the far plane at 1, a larger one with it at 0.
  const bool standard = k.cszInfo.w > 0.5f;
  auto inFront = [&](int x, int y) {
    const float d = in.depth.at(x, y);
    const float d2 = in.secondDepth.at(x, y);
    return standard ? d2 < d : d2 > d;
  };
  const ivec2 p = firstBadPixel(
      in.depth.width, in.depth.height,
      [&](int y) {
        for (int x = 0; x < in.depth.width; ++x) {
          if (inFront(x, y)) {
            return true;
          }
        }
        return false;
      },
      inFront);
  if (p.x < 0) {
    return {};
  }
  return Status::error(ErrorCode::InvalidInput,
                       fmt::format("second depth layer image: pixel ({}, {}) holds {}, in front of the depth image's "
                                   "{}: the second layer must lie at or behind the first",
                                   p.x, p.y, in.secondDepth.at(p.x, p.y), in.depth.at(p.x, p.y)));
}

void buildMips(const TsaoConstants& k, std::vector<Image>& levels) {
  const bool orMoving = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_MOVING_OR);
  for (int l = 1; l < k.size.z; ++l) {
    const Image& src = levels[static_cast<std::size_t>(l - 1)];
    Image& dst = levels[static_cast<std::size_t>(l)];
    const int sx = src.width - 1;
    const int sy = src.height - 1;
    parallelRows(dst.height, [&](int y) {
      for (int x = 0; x < dst.width; ++x) {
        ivec2 s = shader::tsao_mipSourceTexel(ivec2(x, y));
        int x0 = std::min(2 * x, sx);
        int x1 = std::min(2 * x + 1, sx);
        int y0 = std::min(2 * y, sy);
        int y1 = std::min(2 * y + 1, sy);
        dst.at(x, y) = shader::tsao_mipValue(src.at(std::min(s.x, sx), std::min(s.y, sy)), src.at(x0, y0),
                                             src.at(x1, y0), src.at(x0, y1), src.at(x1, y1), orMoving);
      }
    });
  }
}

// The taps of one row of pixels, tap index outer and pixels inner (see computeAo). Kept out of
// line with restrict-qualified row parameters: that is what lets the vectorizer (clang 14) run
// the shared tap step in SIMD lanes; inlined into the row lambda, or with local restrict
// pointers, it does not.
template <bool kLayerTaps>
__attribute__((noinline)) static void tapsOverRow(const shader::AoKernel& kern0, const TsaoConstants& k0, int y, int x0,
                                                  int w, int count, vec2 step, float invCount,
                                                  const float* __restrict cx, const float* __restrict cy,
                                                  const float* __restrict cz, const float* __restrict nx,
                                                  const float* __restrict ny, const float* __restrict nz,
                                                  const float* __restrict radius, const float* __restrict offset,
                                                  float* __restrict dx, float* __restrict dy, float* __restrict sum,
                                                  float* __restrict moving, float* __restrict mipSum) {
  shader::AoKernel kern = kern0;  // a local copy: its fields stay in registers
  // So do the constants': g++ would otherwise load an option bit that a tap reads under a
  // condition as a masked load per lane, which it cannot vectorize. Whether the taps read the
  // second depth layer is a constant of each instance, for the same reason.
  TsaoConstants k = k0;
  k.options.x = kLayerTaps ? (k.options.x | shader::TSAO_OPT_LAYER_TAPS | shader::TSAO_OPT_LAYER_INPUT)
                           : (k.options.x & ~shader::TSAO_OPT_LAYER_TAPS);
  for (int t = 0; t < count; ++t) {
    TSAO_ROW_LOOP
    // Two vectors of pixels at a time: their emulated gathers overlap (AO pass 9% faster,
    // docs/log/PERFORMANCE.md, 2026-12-17).
#ifdef __clang__
#pragma clang loop interleave_count(2)
#endif
    for (int x = 0; x < w; ++x) {
      shader::TsaoAoState s;
      s.dir = vec2(dx[x], dy[x]);
      s.sum = sum[x];
      s.moving = moving[x];
      s.mipSum = mipSum[x];
      s = kern.tsao_aoTap(s, t, ivec2(x0 + x, y), vec3(cx[x], cy[x], cz[x]), vec3(nx[x], ny[x], nz[x]), radius[x],
                          offset[x], invCount, step, k);
      dx[x] = s.dir.x;
      dy[x] = s.dir.y;
      sum[x] = s.sum;
      moving[x] = s.moving;
      mipSum[x] = s.mipSum;
    }
  }
}

// The per-pixel set-up of one row (tsao_aoSetup), shaped like tapsOverRow. Whether the normals
// are an input (kNormals) is a constant of each instance: g++ would otherwise load the input
// normals as masked gathers, which it cannot vectorize.
template <bool kNormals>
__attribute__((noinline)) static void setupRow(const shader::AoKernel& kern0, const TsaoConstants& k0, int y, int x0,
                                               int w, float* __restrict cx, float* __restrict cy, float* __restrict cz,
                                               float* __restrict nx, float* __restrict ny, float* __restrict nz,
                                               float* __restrict radius, float* __restrict background) {
  shader::AoKernel kern = kern0;
  TsaoConstants k = k0;
  k.options.x =
      kNormals ? (k.options.x | shader::TSAO_OPT_NORMALS_INPUT) : (k.options.x & ~shader::TSAO_OPT_NORMALS_INPUT);
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    const shader::TsaoAoPixel px = kern.tsao_aoSetup(ivec2(x0 + x, y), k);
    cx[x] = px.c.x;
    cy[x] = px.c.y;
    cz[x] = px.c.z;
    nx[x] = px.n.x;
    ny[x] = px.n.y;
    nz[x] = px.n.z;
    radius[x] = px.ssRadius;
    background[x] = px.background ? 1.0f : 0.0f;
  }
}

void setupAoRow(const shader::AoKernel& kern, const TsaoConstants& k, int y, int x0, int w, const AoRows& rows) {
  const auto setup =
      shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_NORMALS_INPUT) ? setupRow<true> : setupRow<false>;
  setup(kern, k, y, x0, w, rows.cx, rows.cy, rows.cz, rows.nx, rows.ny, rows.nz, rows.radius, rows.background);
}

// The start of one row's tap loop: the tap pattern at each pixel (`fixed`, or the effect's
// with sample sequence kSequence: a constant here, so that the sequence's branches fold away
// and the loop runs in SIMD lanes) and tsao_aoBegin.
template <int kSequence>
__attribute__((noinline)) static void beginRow(const TsaoConstants& k0, int y, int x0, int w, float shift,
                                               const shader::TsaoTapPattern* fixed, float* __restrict radiusOffset,
                                               float* __restrict dx, float* __restrict dy, float* __restrict sum,
                                               float* __restrict moving, float* __restrict mipSum) {
  auto put = [&](int x, const shader::TsaoTapPattern& pat) {
    const shader::TsaoAoState s = shader::tsao_aoBegin(pat.startRotation);
    radiusOffset[x] = pat.radiusOffset;
    dx[x] = s.dir.x;
    dy[x] = s.dir.y;
    sum[x] = s.sum;
    moving[x] = s.moving;
    mipSum[x] = s.mipSum;
  };
  if (fixed != nullptr) {  // one pattern for the whole frame (a harness study's)
    const shader::TsaoTapPattern pat = *fixed;
    for (int x = 0; x < w; ++x) {
      put(x, pat);
    }
    return;
  }
  TsaoConstants k = k0;
  k.sequence.x = kSequence;
  if (shift == 0.0f) {  // this frame's pattern (a young tile's further evaluations: shifted)
    TSAO_ROW_LOOP
    for (int x = 0; x < w; ++x) {
      put(x, shader::tsao_effectPattern(ivec2(x0 + x, y), k));
    }
    return;
  }
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    put(x, shader::tsao_effectPatternShifted(ivec2(x0 + x, y), shift, k));
  }
}

namespace {

// The levels end to end into `flat`, in parallel.
void copyFlat(const std::vector<Image>& levels, const shader::AoKernel& kernel, std::vector<float>& flat) {
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const float* from = levels[l].pixels.data();
    float* to = flat.data() + kernel.offset[l];
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, levels[l].pixels.size(), std::size_t{1} << 16),
        [&](const tbb::blocked_range<std::size_t>& r) { std::copy(from + r.begin(), from + r.end(), to + r.begin()); });
  }
}

}  // namespace

shader::AoKernel flatKernel(const CpuFrameInputs& in, const std::vector<Image>& levels, std::vector<float>& flat,
                            LayerChain layer, bool copied) {
  shader::AoKernel kernel;
  int offset = 0;
  for (std::size_t l = 0; l < levels.size(); ++l) {
    kernel.offset[l] = offset;
    kernel.width[l] = levels[l].width;
    kernel.height[l] = levels[l].height;
    offset += levels[l].width * levels[l].height;
  }
  if (!copied) {
    flat.resize(static_cast<std::size_t>(offset));
    copyFlat(levels, kernel, flat);
  }
  kernel.data = flat.data();
  if (layer.levels != nullptr) {
    if (!copied) {
      layer.flat->resize(static_cast<std::size_t>(offset));
      copyFlat(*layer.levels, kernel, *layer.flat);
    }
    kernel.layer = layer.flat->data();
  }
  kernel.normals = &in.normals;
  return kernel;
}

void storeAo(const shader::TsaoAoResult& r, const TsaoConstants& k, const AoImages& out, int x, int y) {
  out.ao->at(x, y) = r.ao;
  if (out.accumulate != nullptr) {
    out.accumulate->at(x, y) = shader::tsao_accumulationInput(r, k);
  }
  if (out.movingTaps != nullptr) {
    out.movingTaps->at(x, y) = r.movingTaps;
  }
  if (out.mipLevel != nullptr) {
    out.mipLevel->at(x, y) = r.meanMip;
  }
  if (out.bent != nullptr) {
    const std::size_t plane = static_cast<std::size_t>(k.size.x) * static_cast<std::size_t>(k.size.y);
    const std::size_t i =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(k.size.x) + static_cast<std::size_t>(x);
    (*out.bent)[i] = r.bent.x;
    (*out.bent)[plane + i] = r.bent.y;
    (*out.bent)[2 * plane + i] = r.bent.z;
  }
}

double aoSpan(const shader::AoKernel& kernel, const TsaoConstants& k, int y, int x0, int w, float shift,
              const shader::TsaoTapPattern* fixedPattern, const AoImages& out) {
  const auto tapRow = shader::tsao_layerUse(shader::TSAO_OPT_LAYER_TAPS, k) && kernel.layer != nullptr
                          ? &tapsOverRow<true>
                          : &tapsOverRow<false>;
  const int count = fixedPattern ? fixedPattern->count : static_cast<int>(k.aoPattern.y);
  const vec2 step = fixedPattern ? fixedPattern->stepRotation : vec2(k.aoStep.x, k.aoStep.y);
  const float invCount = 1.0f / static_cast<float>(count);
  // beginRow for this frame's sequence (sequenceSlot).
  constexpr decltype(&beginRow<0>) kBeginRow[] = {
      &beginRow<shader::TSAO_SEQ_HALTON_BAYER>, &beginRow<shader::TSAO_SEQ_IGN>, &beginRow<shader::TSAO_SEQ_R2_BLUE>,
      &beginRow<shader::TSAO_SEQ_STBN>, &beginRow<shader::TSAO_SEQ_HILBERT_R2>};
  const auto begin = kBeginRow[sequenceSlot(k.sequence.x)];
  // The shared per-pixel steps (tsao_aoAtPixel = set-up, taps, finish), each run over the
  // span: taps outer, pixels inner, so that a vectorizing compiler runs the span's pixels in
  // SIMD lanes (clang does; docs/log/PERFORMANCE.md). Rows are structures of arrays.
  shader::AoKernel kern = kernel;  // a local copy: its fields stay in registers
  thread_local std::vector<float> rows[15];
  for (auto& r : rows) {
    r.resize(static_cast<std::size_t>(w));
  }
  float* __restrict cx = rows[0].data();
  float* __restrict cy = rows[1].data();
  float* __restrict cz = rows[2].data();
  float* __restrict nx = rows[3].data();
  float* __restrict ny = rows[4].data();
  float* __restrict nz = rows[5].data();
  float* __restrict radius = rows[6].data();
  float* __restrict radiusOffset = rows[7].data();
  float* __restrict dx = rows[8].data();
  float* __restrict dy = rows[9].data();
  float* __restrict sum = rows[10].data();
  float* __restrict moving = rows[11].data();
  float* __restrict mipSum = rows[12].data();
  float* __restrict background = rows[13].data();
  setupAoRow(kern, k, y, x0, w, {cx, cy, cz, nx, ny, nz, radius, background});
  begin(k, y, x0, w, shift, fixedPattern, radiusOffset, dx, dy, sum, moving, mipSum);
  tapRow(kern, k, y, x0, w, count, step, invCount, cx, cy, cz, nx, ny, nz, radius, radiusOffset, dx, dy, sum, moving,
         mipSum);
  double taps = 0;
  for (int x = 0; x < w; ++x) {
    shader::TsaoAoState s;
    s.dir = vec2(dx[x], dy[x]);
    s.sum = sum[x];
    s.moving = moving[x];
    s.mipSum = mipSum[x];
    const shader::TsaoAoResult r = shader::tsao_aoFinish(s, background[x] != 0.0f, count, k);
    storeAo(r, k, out, x0 + x, y);
    taps += r.taps;
  }
  return taps;
}

double computeAo(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<Image>& levels,
                 const shader::TsaoTapPattern* fixedPattern, const AoImages& out, std::vector<float>& flat,
                 LayerChain layer) {
  const shader::AoKernel kernel = flatKernel(in, levels, flat, layer);
  std::vector<double> rowTaps(static_cast<std::size_t>(k.size.y), 0.0);
  parallelRows(k.size.y, [&](int y) {
    rowTaps[static_cast<std::size_t>(y)] = aoSpan(kernel, k, y, 0, k.size.x, 0.0f, fixedPattern, out);
  });
  return std::accumulate(rowTaps.begin(), rowTaps.end(), 0.0);
}

// One blur tap (`r` taps from the centre) over a row, in SIMD lanes (see tapsOverRow). The axis
// is a constant of each instance: along columns the taps of a row are then one contiguous
// load, not a gather. So is whether the history fix is on (kFix): its per-pixel spacing makes
// every tap a gather.
template <bool kVertical, bool kFix>
__attribute__((noinline)) static void blurTapOverRow(const shader::BlurKernel& kern0, const TsaoConstants& k0, int y,
                                                     int w, int r, float gauss, const float* __restrict key,
                                                     const float* __restrict strength, const float* __restrict stride,
                                                     const float* __restrict frames, float* __restrict sum,
                                                     float* __restrict total) {
  shader::BlurKernel kern = kern0;
  TsaoConstants k = k0;
  k.blurParams.y = kFix ? k.blurParams.y : 0.0f;
  const ivec2 axis = kVertical ? ivec2(0, 1) : ivec2(1, 0);
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    shader::TsaoBlurState s;
    s.key = key[x];
    s.sum = sum[x];
    s.total = total[x];
    s.strength = strength[x];
    s.stride = stride[x];
    s.frames = frames[x];
    s = kern.tsao_blurTap(s, ivec2(x, y), axis, r, gauss, k);
    sum[x] = s.sum;
    total[x] = s.total;
  }
}

void blurImage(const TsaoConstants& k, const Image& src, CszView csz, const Image* frames, Image& tmp, Image& dst) {
  const int w = k.size.x;
  const int radius = static_cast<int>(k.blurParams.w);
  auto pass = [&](const Image& from, Image& to, ivec2 axis) {
    const bool fix = k.blurParams.y > 0.0f;
    const auto tapRow = axis.y != 0 ? (fix ? blurTapOverRow<true, true> : blurTapOverRow<true, false>)
                                    : (fix ? blurTapOverRow<false, true> : blurTapOverRow<false, false>);
    parallelRows(k.size.y, [&](int y) {
      shader::BlurKernel kernel;
      kernel.ao = from.pixels.data();
      kernel.csz = csz.data;
      kernel.cszStride = csz.stride;
      kernel.frames = frames != nullptr ? frames->pixels.data() : nullptr;
      kernel.width = w;
      // The shared blur (tsao_blurAtPixel = begin, taps, end) with taps outer, pixels inner.
      thread_local std::vector<float> rows[6];
      for (auto& r : rows) {
        r.resize(static_cast<std::size_t>(w));
      }
      float* key = rows[0].data();
      float* sum = rows[1].data();
      float* total = rows[2].data();
      float* strength = rows[3].data();
      float* stride = rows[4].data();
      float* centreFrames = rows[5].data();
      for (int x = 0; x < w; ++x) {
        const vec2 centre = kernel.tsao_loadBlurTap(ivec2(x, y));
        const shader::TsaoBlurState s =
            shader::tsao_blurBegin(centre.x, centre.y, kernel.tsao_blurCentreFrames(ivec2(x, y), k), k);
        key[x] = s.key;
        sum[x] = s.sum;
        total[x] = s.total;
        strength[x] = s.strength;
        stride[x] = s.stride;
        centreFrames[x] = s.frames;
      }
      for (int r = -radius; r <= radius; ++r) {
        if (r != 0) {
          tapRow(kernel, k, y, w, r, shader::tsao_blurGauss(r, k), key, strength, stride, centreFrames, sum, total);
        }
      }
      for (int x = 0; x < w; ++x) {
        const bool background = shader::tsao_isBackground(std::abs(csz.at(x, y)));
        shader::TsaoBlurState s;
        s.key = key[x];
        s.sum = sum[x];
        s.total = total[x];
        s.strength = strength[x];
        s.stride = stride[x];
        s.frames = centreFrames[x];
        to.at(x, y) = background ? 1.0f : shader::tsao_blurEnd(s);
      }
    });
  };
  pass(src, tmp, ivec2(1, 0));
  pass(tmp, dst, ivec2(0, 1));
}

}  // namespace tsao::cpu
