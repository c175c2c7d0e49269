// CpuEffect: runs the passes of src/cpu/stages.h in order and owns the history.
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include <fmt/format.h>

#include "core/frame_constants.h"
#include "cpu/kernels.h"
#include "cpu/stages.h"
#include "tsao/cpu.h"

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace tsao {

using shader::ivec2;
using shader::vec2;
using shader::vec3;

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace

struct CpuEffect::Impl {
  CpuFrameResult result;
  std::vector<Image> levels;  // CSZ mip chain
  Image linearAo;             // this frame's accumulation input (tsao_accumulationInput); after
                              // the temporal pass, the blur's intermediate
  Image accumulated;          // temporal output before the blur
  // History: the previous frame's AO, samples term and camera distance.
  Image historyAo;
  Image historySamples;
  Image historyCount;  // frames each pixel's history holds
  Image historyZ;
  std::vector<float> flatCsz;  // the chain's levels end to end, for the tap loop (cpu::computeAo)
  // The second depth layer's chain and its flat copy (empty while no layer is given).
  std::vector<Image> layerLevels;
  std::vector<float> layerFlat;
  // Bent normals (Settings::bentNormals): this frame's moments, after the temporal step, and the
  // history's (empty while the setting is off).
  std::vector<float> bentCurrent;  // three planes (cpu::AoImages::bent)
  std::vector<glm::vec3> bentFiltered;
  std::vector<glm::vec3> historyBent;
  cpu::YoungScratch youngScratch;  // the young tiles' further evaluations (youngEvaluations)
  bool haveHistory = false;
  bool lastBent = false;  // the history holds bent normals too
  std::uint64_t lastFrameIndex = 0;
  // Half resolution: the kept child of each 2x2 block of the caller's inputs, and the AO before
  // the upsample (at full resolution the pipeline writes result.ao and these stay empty).
  cpu::HalfInputs halfInputs;
  Image pipelineAo;
  bool lastHalf = false;  // the history's resolution, and the frame it was computed for
  int lastInputWidth = 0;
  int lastInputHeight = 0;
  OutputRect lastRect;

  void releaseHalfInputs() {
    if (!halfInputs.depth.empty()) {
      halfInputs = {};
    }
  }

  // Every image of the pipeline's size (the output's, or the half output's; not its guard
  // band): the result's debug images, the intermediates and the history. The history exists at
  // every size (zeros until a frame is stored): the temporal step reads it unconditionally and
  // selects, so it must be addressable even when not valid.
  std::array<Image*, 15> pipelineImages() {
    return {&result.rawAo,
            &result.depthSimilarity,
            &result.velocitySimilarity,
            &result.samplesSimilarity,
            &result.similarity,
            &result.moving,
            &result.movingTaps,
            &result.mipLevel,
            &linearAo,
            &accumulated,
            &result.historyFrames,
            &historyAo,
            &historySamples,
            &historyCount,
            &historyZ};
  }

  // Sizes the images, side by side on the worker threads: on a new size the zero-fill is the
  // first touch of every page (about 150 MB at 1080p), whose page faults cost more than a
  // frame's work (docs/log/PERFORMANCE.md, the first frame).
  // The CSZ chain covers the frame and its guard band: chainW x chainH at level 0.
  void allocate(int w, int h, int chainW, int chainH, int mipLevels) {
    struct Resize {
      Image* image;
      int width;
      int height;
    };
    std::vector<Resize> todo;
    for (Image* im : pipelineImages()) {
      if (im->width != w || im->height != h) {
        todo.push_back({im, w, h});
      }
    }
    levels.resize(static_cast<std::size_t>(mipLevels));
    for (int l = 0; l < mipLevels; ++l) {
      Image& im = levels[static_cast<std::size_t>(l)];
      const int lw = mipExtent(chainW, l);
      const int lh = mipExtent(chainH, l);
      if (im.width != lw || im.height != lh) {
        todo.push_back({&im, lw, lh});
      }
    }
    std::size_t chain = 0;
    for (int l = 0; l < mipLevels; ++l) {
      chain += static_cast<std::size_t>(mipExtent(chainW, l)) * static_cast<std::size_t>(mipExtent(chainH, l));
    }
    const bool flatToo = flatCsz.size() != chain;
    cpu::parallelRows(static_cast<int>(todo.size()) + (flatToo ? 1 : 0), [&](int i) {
      if (i == static_cast<int>(todo.size())) {
        flatCsz = freshBuffer(chain);
        return;
      }
      const Resize& r = todo[static_cast<std::size_t>(i)];
      r.image->pixels = freshBuffer(static_cast<std::size_t>(r.width) * static_cast<std::size_t>(r.height));
      r.image->width = r.width;
      r.image->height = r.height;
    });
  }

  // A zero-filled buffer of n floats which, on Linux, asks for transparent huge pages before
  // its first touch: one fault per 2 MiB instead of per 4 KiB where the kernel allows it
  // (transparent_hugepage "madvise" or "always"; elsewhere the advice is ignored).
  static std::vector<float> freshBuffer(std::size_t n) {
    std::vector<float> fresh;
    fresh.reserve(n);
#ifdef __linux__
    constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
    const auto begin = reinterpret_cast<std::uintptr_t>(fresh.data());
    const std::uintptr_t from = (begin + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t to = (begin + n * sizeof(float)) & ~(kHuge - 1);
    if (to > from) {
      madvise(reinterpret_cast<void*>(from), to - from, MADV_HUGEPAGE);
    }
#endif
    fresh.assign(n, 0.0f);
    return fresh;
  }

  // `in`: the frame's part of the pipeline's inputs (cpu::frameInputs).
  shader::TemporalImages temporalImages(const CpuFrameInputs& in, const TsaoConstants& k) const {
    shader::TemporalImages images;
    images.currentData = linearAo.pixels.data();
    images.movingTapsData = result.movingTaps.pixels.data();
    const cpu::CszView csz = cpu::frameCsz(levels[0], k);
    images.cszData = csz.data;
    images.cszStride = csz.stride;
    images.motionData = in.motion.data;
    images.motionStride = in.motion.stride ? in.motion.stride : in.motion.width;
    images.motionScale = vec2(k.motionScale.x, k.motionScale.y);
    images.historyAoData = historyAo.pixels.data();
    images.historySamplesData = historySamples.pixels.data();
    images.historyCountData = historyCount.pixels.data();
    images.historyZData = historyZ.pixels.data();
    images.width = k.size.x;
    return images;
  }

  void temporalPass(const CpuFrameInputs& in, const TsaoConstants& k) {
    const shader::TemporalImages images = temporalImages(in, k);
    // The row loop for this frame's filter, history fetch and clamp window, with the other
    // option bits folded where they are the defaults' (see temporalRow).
    using Row = decltype(&temporalRow<false, false, 1, false>);
    constexpr Row kArticle[2][2] = {{&temporalRow<false, false, 1, false>, &temporalRow<true, false, 1, false>},
                                    {&temporalRow<false, false, 1, true>, &temporalRow<true, false, 1, true>}};
    constexpr Row kAccumulate[2][2][2] = {{{&temporalRow<false, true, 1, false>, &temporalRow<true, true, 1, false>},
                                           {&temporalRow<false, true, 2, false>, &temporalRow<true, true, 2, false>}},
                                          {{&temporalRow<false, true, 1, true>, &temporalRow<true, true, 1, true>},
                                           {&temporalRow<false, true, 2, true>, &temporalRow<true, true, 2, true>}}};
    const int cubic = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_CUBIC_HISTORY) ? 1 : 0;
    const int folded = cpu::temporalOptionsFold(k.options.x) ? 1 : 0;
    const Row row = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_ACCUMULATE)
                        ? kAccumulate[folded][shader::tsao_clampRadius(k) == 2 ? 1 : 0][cubic]
                        : kArticle[folded][cubic];
    cpu::parallelRows(k.size.y, [&](int y) {
      const std::size_t first = static_cast<std::size_t>(y) * static_cast<std::size_t>(k.size.x);
      row(images, k, y, k.size.x, accumulated.pixels.data() + first, result.samplesSimilarity.pixels.data() + first,
          result.depthSimilarity.pixels.data() + first, result.velocitySimilarity.pixels.data() + first,
          result.similarity.pixels.data() + first, result.historyFrames.pixels.data() + first);
    });
  }

  // The shared temporal step over a row in SIMD lanes: out of line, restrict-qualified outputs,
  // a straight-line tsao_temporalAtPixel (see tapsOverRow in stages.cpp). The history filter
  // (kCubic) and the temporal filter (kAccumulate) are constants of each instance: a vectorizer
  // would otherwise evaluate both at every pixel and select. So is the clamp window's radius
  // (kRadius): a loop bound the vectorizer cannot see stops it. kFolded: the other option bits
  // are the defaults' (cpu::kDefaultTemporalOptions), constants here; g++ cannot vectorize a
  // select on a loop-invariant condition, so only the folded instances run in its SIMD lanes.
  template <bool kCubic, bool kAccumulate, int kRadius, bool kFolded>
  __attribute__((noinline)) static void temporalRow(const shader::TemporalImages& images, const TsaoConstants& k0,
                                                    int y, int w, float* __restrict ao, float* __restrict samples,
                                                    float* __restrict depthSim, float* __restrict velocitySim,
                                                    float* __restrict similarity, float* __restrict count) {
    shader::TemporalKernelT<kRadius> kern;
    static_cast<shader::TemporalImages&>(kern) = images;  // a local copy: its fields stay in registers
    TsaoConstants k = k0;
    k.options.x =
        kCubic ? (k.options.x | shader::TSAO_OPT_CUBIC_HISTORY) : (k.options.x & ~shader::TSAO_OPT_CUBIC_HISTORY);
    k.options.x =
        kAccumulate ? (k.options.x | shader::TSAO_OPT_ACCUMULATE) : (k.options.x & ~shader::TSAO_OPT_ACCUMULATE);
    if constexpr (kFolded) {
      k.options.x = (k.options.x & ~cpu::kTemporalOptionBits) | cpu::kDefaultTemporalOptions |
                    (k.options.x & (shader::TSAO_OPT_CUBIC_HISTORY | shader::TSAO_OPT_ACCUMULATE));
    }
    TSAO_ROW_LOOP
    for (int x = 0; x < w; ++x) {
      const shader::TsaoTemporalTerms t = kern.tsao_temporalAtPixel(ivec2(x, y), k);
      ao[x] = t.ao;
      samples[x] = t.samplesSim;
      depthSim[x] = t.depthSim;
      velocitySim[x] = t.velocitySim;
      similarity[x] = t.similarity;
      count[x] = t.count;
    }
  }

  void storeHistory(const Settings& s, const TsaoConstants& k) {
    const Image& ao = s.blurHistory ? (s.resolution == Resolution::Half ? pipelineAo : result.ao) : accumulated;
    historyAo = ao;
    historySamples = result.samplesSimilarity;
    historyCount = result.historyFrames;
    if (s.bentNormals) {
      historyBent.swap(bentFiltered);
    } else if (!historyBent.empty()) {
      historyBent = {};
      bentCurrent = {};
      bentFiltered = {};
    }
    lastBent = s.bentNormals;
    // The frame's camera distances (not the guard band's: the history covers the output only).
    const cpu::CszView csz = cpu::frameCsz(levels[0], k);
    if (historyZ.width != k.size.x || historyZ.height != k.size.y) {
      historyZ.resize(k.size.x, k.size.y);
    }
    for (int y = 0; y < k.size.y; ++y) {
      float* row = &historyZ.at(0, y);
      for (int x = 0; x < k.size.x; ++x) {
        row[x] = std::abs(csz.at(x, y));
      }
    }
    haveHistory = true;
  }

  // This frame's constants for the pipeline's frame of `layout`.
  Status frameConstants(const Settings& settings, const CpuFrameInputs& in, const FrameLayout& layout,
                        TsaoConstants& k) const;
  // The estimator, the temporal filter and the blur (or its copy) into `out`, each timed.
  // `src`: the pipeline's inputs, which cover the CSZ chain (the frame and its band).
  void estimateAndFilter(const Settings& settings, const CpuFrameInputs& src, const TsaoConstants& k, Image& out);
};

CpuEffect::CpuEffect() : impl_(std::make_unique<Impl>()) {}
CpuEffect::~CpuEffect() = default;

const CpuFrameResult& CpuEffect::result() const { return impl_->result; }

std::uint64_t CpuEffect::memoryBytes() const {
  Impl& m = *impl_;
  std::uint64_t total = 0;
  for (const Image* im : m.pipelineImages()) {
    total += im->pixels.capacity() * sizeof(float);
  }
  for (const Image& level : m.levels) {
    total += level.pixels.capacity() * sizeof(float);
  }
  total += m.flatCsz.capacity() * sizeof(float);
  for (const Image& level : m.layerLevels) {
    total += level.pixels.capacity() * sizeof(float);
  }
  total += m.layerFlat.capacity() * sizeof(float);
  total += m.bentCurrent.capacity() * sizeof(float);
  const cpu::YoungScratch& y = m.youngScratch;
  total += (y.ao.pixels.capacity() + y.accumulate.pixels.capacity() + y.movingTaps.pixels.capacity() +
            y.mipLevel.pixels.capacity() + y.bent.capacity()) *
           sizeof(float);
  total += (m.bentFiltered.capacity() + m.historyBent.capacity() + m.result.bentNormals.pixels.capacity()) *
           sizeof(glm::vec3);
  total += (m.result.ao.pixels.capacity() + m.pipelineAo.pixels.capacity()) * sizeof(float);
  const cpu::HalfInputs& hi = m.halfInputs;
  total += hi.depth.capacity() * sizeof(float) + hi.motion.capacity() * sizeof(glm::vec2) +
           hi.normals.capacity() * sizeof(glm::vec3) + hi.mask.capacity() + hi.kept.capacity() * sizeof(int) +
           hi.second.capacity() * sizeof(float);
  return total;
}

void CpuEffect::resetHistory() { impl_->haveHistory = false; }

Status CpuEffect::Impl::frameConstants(const Settings& settings, const CpuFrameInputs& in, const FrameLayout& layout,
                                       TsaoConstants& k) const {
  const bool half = settings.resolution == Resolution::Half;
  const bool sizeMatches = historyAo.width == layout.width && historyAo.height == layout.height;
  FrameShape shape;
  layout.fill(shape);
  shape.normalsGiven = !in.normals.empty();
  shape.maskGiven = !in.movingMask.empty();
  shape.layerGiven = !in.secondDepth.empty();
  // Both histories hold the same frames: switching bent normals on starts the history over; so
  // does moving the output rect.
  shape.historyValid = haveHistory && sizeMatches && !in.camera.resetHistory && half == lastHalf &&
                       in.depth.width == lastInputWidth && in.depth.height == lastInputHeight &&
                       layout.rect == lastRect && (lastBent || !settings.bentNormals);
  return deriveConstants(settings, layout.pipelineCamera(in.camera), shape, k);
}

void CpuEffect::Impl::estimateAndFilter(const Settings& settings, const CpuFrameInputs& src, const TsaoConstants& k,
                                        Image& out) {
  CpuFrameResult& r = result;
  const int w = k.size.x;
  const int h = k.size.y;
  auto t = Clock::now();
  const bool bent = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_BENT_NORMALS);
  if (bent) {
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    bentCurrent.resize(3 * n);
    historyBent.resize(n, glm::vec3(0.0f));  // read (and unused) before the first frame is stored
  }
  const cpu::AoImages images{&r.rawAo, &linearAo, &r.movingTaps, &r.mipLevel, bent ? &bentCurrent : nullptr};
  const CpuFrameInputs frame = cpu::frameInputs(src, k);  // the normals and motion the frame's pixels read
  const cpu::LayerChain layer = src.secondDepth.empty() ? cpu::LayerChain{} : cpu::LayerChain{&layerLevels, &layerFlat};
  double taps = slicedEstimator(settings.estimator)
                    ? cpu::computeGtao(frame, k, levels, nullptr, images, flatCsz, layer)
                    : cpu::computeAo(frame, k, levels, nullptr, images, flatCsz, layer);
  if (shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_YOUNG_TAPS)) {
    taps += cpu::youngTiles(frame, k, levels, temporalImages(frame, k), images, flatCsz, layer, youngScratch);
  } else if (youngScratch.ao.width != 0) {
    youngScratch = {};  // held only while the setting is on
  }
  r.tapsPerPixel = taps / (static_cast<double>(w) * h);
  r.times.ao = msSince(t);

  t = Clock::now();
  temporalPass(frame, k);
  r.historyUsed = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_USE_HISTORY);
  if (bent) {
    cpu::bentTemporal(temporalImages(frame, k), k, {&bentCurrent, &historyBent, &r.similarity, r.historyUsed},
                      bentFiltered);
  }
  r.times.temporal = msSince(t);

  t = Clock::now();
  if (settings.blur) {
    cpu::blurImage(k, accumulated, cpu::frameCsz(levels[0], k), &result.historyFrames, linearAo, out);
  } else {
    out.pixels = accumulated.pixels;
  }
  for (float& v : out.pixels) {
    v = shader::tsao_outputValue(v, k);
  }
  r.times.blur = msSince(t);
}

Status CpuEffect::render(const Settings& settings, const CpuFrameInputs& in) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  if (Status st = cpu::validateInputs(in); !st) {
    return st;
  }
  if (m.haveHistory && !in.camera.resetHistory && in.camera.frameIndex != m.lastFrameIndex + 1) {
    return Status::error(
        ErrorCode::InvalidInput,
        fmt::format("frame index {} follows {}: it must grow by exactly one per frame (set resetHistory to start over)",
                    in.camera.frameIndex, m.lastFrameIndex));
  }
  // The pipeline's frame: the output rect (the caller's whole inputs without a guard band), or
  // at half resolution ceil(w/2) x ceil(h/2) of it with the camera scaled to it
  // (shaders/shared/resolution.h); its CSZ chain also covers the band.
  const bool half = settings.resolution == Resolution::Half;
  FrameLayout layout;
  if (Status st = frameLayout(in.depth.width, in.depth.height, in.output, settings.resolution, layout); !st) {
    return st;
  }
  const int w = layout.width;
  const int h = layout.height;
  TsaoConstants k{};
  if (Status st = m.frameConstants(settings, in, layout, k); !st) {
    return st;
  }
  if (!in.secondDepth.empty()) {
    if (Status st = cpu::checkLayerBehind(in, k); !st) {
      return st;
    }
  }
  m.allocate(w, h, layout.chainWidth(), layout.chainHeight(), k.size.z);
  if (in.secondDepth.empty()) {  // the second layer's images are held only while one is given
    m.layerLevels = {};
    m.layerFlat = {};
  }
  CpuFrameResult& r = m.result;
  // The blur writes the pipeline's output: the result at full resolution, else the half AO
  // that the upsample reads.
  auto sized = [](Image& im, int iw, int ih) {
    if (im.width != iw || im.height != ih) {
      im.resize(iw, ih);
    }
  };
  sized(r.ao, layout.rect.width, layout.rect.height);
  sized(m.pipelineAo, half ? w : 0, half ? h : 0);
  Image& pipelineOut = half ? m.pipelineAo : r.ao;
  r.times = {};
  r.times.validate = msSince(t0);

  auto t = Clock::now();
  CpuFrameInputs halfView;
  if (half) {
    cpu::downsampleInputs(in, k, m.halfInputs);
    halfView = m.halfInputs.view(in, layout.chainWidth(), layout.chainHeight());
  } else {
    m.releaseHalfInputs();
  }
  const CpuFrameInputs& src = half ? halfView : in;
  r.times.resample = msSince(t);

  t = Clock::now();
  cpu::buildCsz(src, k, m.levels[0], r.moving);
  r.times.csz = msSince(t);

  t = Clock::now();
  cpu::buildMips(k, m.levels);
  if (!src.secondDepth.empty()) {  // the second layer's chain, texel for texel the first's
    cpu::buildLayerChain(src, k, m.levels, m.layerLevels);
  }
  r.times.mips = msSince(t);

  m.estimateAndFilter(settings, src, k, pipelineOut);

  const CpuFrameInputs output = cpu::rectInputs(in, layout.rect);  // the full-resolution depth under the output
  if (half) {
    t = Clock::now();
    cpu::upsampleAo(output, k, m.pipelineAo, cpu::frameCsz(m.levels[0], k), r.ao);
    r.times.resample += msSince(t);
  }
  if (settings.bentNormals) {
    t = Clock::now();
    cpu::bentOutput(output, k, m.bentFiltered, cpu::frameCsz(m.levels[0], k), r.bentNormals);
    (half ? r.times.resample : r.times.temporal) += msSince(t);
  } else if (r.bentNormals.width != 0) {
    r.bentNormals = {};
  }

  m.storeHistory(settings, k);
  m.lastFrameIndex = in.camera.frameIndex;
  m.lastHalf = half;
  m.lastInputWidth = in.depth.width;
  m.lastInputHeight = in.depth.height;
  m.lastRect = layout.rect;
  r.times.total = msSince(t0);
  return {};
}

Status convergedReference(const Settings& requested, const CpuFrameInputs& in, int taps, Image& out, Image* linear) {
  if (taps < 16 || taps > 4096) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("converged reference: {} taps is out of range [16, 4096]", taps));
  }
  if (Status st = cpu::validateInputs(in); !st) {
    return st;
  }
  FrameLayout layout;
  if (Status st = frameLayout(in.depth.width, in.depth.height, in.output, Resolution::Full, layout); !st) {
    return st;
  }
  FrameShape shape;
  layout.fill(shape);
  shape.normalsGiven = !in.normals.empty();
  shape.maskGiven = !in.movingMask.empty();
  shape.layerGiven = !in.secondDepth.empty();
  TsaoConstants k{};
  if (Status st = deriveConstants(requested, layout.pipelineCamera(in.camera), shape, k); !st) {
    return st;
  }
  if (shape.layerGiven) {
    if (Status st = cpu::checkLayerBehind(in, k); !st) {
      return st;
    }
  }
  if (linear != nullptr) {
    // What `linear` holds: 1 - obscurance before the clamp, whatever the configuration
    // accumulates (without temporal accumulation the bit is off, and the clamped value would
    // come back; docs/log/DECISIONS.md, "The 48-tap reference").
    k.options.x |= shader::TSAO_OPT_LINEAR;
  }
  std::vector<Image> levels(static_cast<std::size_t>(k.size.z));
  for (int l = 0; l < k.size.z; ++l) {
    levels[static_cast<std::size_t>(l)].resize(mipExtent(layout.chainWidth(), l), mipExtent(layout.chainHeight(), l));
  }
  Image moving;
  moving.resize(shape.width, shape.height);
  std::vector<float> flat;
  cpu::buildCsz(in, k, levels[0], moving);
  cpu::buildMips(k, levels);
  std::vector<Image> layerLevels;
  std::vector<float> layerFlat;
  cpu::LayerChain layer;
  if (shape.layerGiven) {
    cpu::buildLayerChain(in, k, levels, layerLevels);
    layer = {&layerLevels, &layerFlat};
  }
  const CpuFrameInputs frame = cpu::frameInputs(in, k);
  out.resize(shape.width, shape.height);
  if (linear != nullptr) {
    linear->resize(shape.width, shape.height);
  }
  if (slicedEstimator(requested.estimator)) {
    // Evenly turned slices and evenly placed steps: taps / 16 slices (at least 2), the rest steps.
    cpu::GtaoPattern pattern;
    pattern.slices = std::max(2, std::min(16, taps / 16));
    pattern.steps = std::max(1, taps / (2 * pattern.slices));
    cpu::computeGtao(frame, k, levels, &pattern, cpu::AoImages{&out, linear, nullptr, nullptr}, flat, layer);
    return {};
  }
  // Golden-angle spiral: radius fractions (i + 0.5) / taps, angles i * pi (3 - sqrt 5).
  const float golden = shader::TSAO_PI * (3.0f - std::sqrt(5.0f));
  const shader::TsaoTapPattern pattern =
      shader::tsao_makePattern(taps, 0.5f, 0.0f, shader::vec2(std::cos(golden), std::sin(golden)));
  cpu::computeAo(frame, k, levels, &pattern, cpu::AoImages{&out, linear, nullptr, nullptr}, flat, layer);
  return {};
}

}  // namespace tsao
