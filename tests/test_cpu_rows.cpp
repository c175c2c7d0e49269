// Which of the CPU backend's row loops a frame runs. The temporal pass has a row loop with the
// defaults' option bits compiled in (the one g++ vectorizes) beside the generic one; both run the
// shared code, and the Vulkan parity tests compare each against the GPU (the folded one under
// the default settings, the generic one under the others). The sliced estimators run a row in
// passes (src/cpu/sliced.cpp): they must give what the shared per-pixel function gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "core/frame_constants.h"
#include "cpu/kernels.h"
#include "cpu/stages.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/lab_scenes.h"
#include "test_util.h"

namespace {

using namespace tsao;

TsaoConstants constantsWith(const Settings& s, bool historyValid) {
  FrameCamera cam;
  cam.projection = cam.prevProjection = glm::perspective(1.0f, 16.0f / 9.0f, 0.1f, 100.0f);
  FrameShape shape{64, 36, false, false, historyValid};
  TsaoConstants k{};
  const Status st = deriveConstants(s, cam, shape, k);
  EXPECT_TRUE(st.ok()) << st.message();
  return k;
}

// kDefaultTemporalOptions is written out by hand: if a default changes, this says so (the frame
// would still be right, on the generic row, but slow under g++).
TEST(CpuTemporalRow, TheFoldedRowServesTheDefaultsWithEitherFilterAndHistoryFetch) {
  Settings s;
  EXPECT_TRUE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
  s.temporalFilter = TemporalFilter::Accumulate;
  EXPECT_TRUE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
  s.cubicHistory = true;
  EXPECT_TRUE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
  for (Quality q : {Quality::Low, Quality::Medium, Quality::High, Quality::Ultra}) {
    EXPECT_TRUE(cpu::temporalOptionsFold(constantsWith(qualitySettings(q), true).options.x)) << static_cast<int>(q);
  }
}

TEST(CpuTemporalRow, AnyOtherTemporalBitTakesTheGenericRow) {
  EXPECT_FALSE(cpu::temporalOptionsFold(constantsWith(Settings{}, false).options.x));  // a reset
  Settings s;
  s.historyConfidence = !s.historyConfidence;
  EXPECT_FALSE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
  s = Settings{};
  s.depthRatio = s.depthRatio == DepthRatio::Printed ? DepthRatio::Symmetric : DepthRatio::Printed;
  EXPECT_FALSE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
  s = Settings{};
  s.combine = s.combine == SimilarityCombine::Printed ? SimilarityCombine::Normalized : SimilarityCombine::Printed;
  EXPECT_FALSE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
}

// GTAO and the bitmask, with bent normals and without, on the corner at 96x54: the row passes
// (one slice a pixel) against tsao_effectAoAtPixel a pixel at a time, and the converged
// reference's fixed pattern (several slices, slice after slice) against tsao_gtaoAtPixel, over
// every output. The bitmask's rows sum its sectors' boundaries where the pixel walks its runs
// (gtao.h): equal up to float rounding.
TEST(CpuSlicedRows, TheRowPassesGiveWhatThePixelFunctionGives) {
  harness::GBufferSource source(harness::cornerScene(), harness::DepthConvention::Standard);
  ASSERT_TRUE(source.status().ok()) << source.status().message();
  harness::GBuffer gb;
  const int w = 96;
  const int h = 54;
  source.render(3, w, h, gb);
  const CpuFrameInputs in = gb.inputs(false);
  cpu::GtaoPattern fixed;
  fixed.slices = 5;
  fixed.steps = 3;
  const cpu::GtaoPattern* patterns[] = {nullptr, &fixed};
  for (const cpu::GtaoPattern* pattern : patterns) {
    for (Estimator e : {Estimator::Gtao, Estimator::Bitmask}) {
      for (bool bent : {false, true}) {
        Settings s = tsao::test::saoSettings();
        s.estimator = e;
        s.bentNormals = bent;
        TsaoConstants k{};
        ASSERT_TRUE(deriveConstants(s, in.camera, FrameShape{w, h, false, false, true}, k).ok());
        ASSERT_EQ(k.gtaoCounts.x, 1);  // the row passes' case
        std::vector<Image> levels(static_cast<std::size_t>(k.size.z));
        for (int l = 0; l < k.size.z; ++l) {
          levels[static_cast<std::size_t>(l)].resize(mipExtent(w, l), mipExtent(h, l));
        }
        Image moving;
        moving.resize(w, h);
        cpu::buildCsz(in, k, levels[0], moving);
        cpu::buildMips(k, levels);
        Image ao, linear, movingTaps, mip;
        for (Image* im : {&ao, &linear, &movingTaps, &mip}) {
          im->resize(w, h);
        }
        std::vector<float> moments(static_cast<std::size_t>(3 * w * h));  // three planes
        std::vector<float> flat;
        const double taps = cpu::computeGtao(
            in, k, levels, pattern, cpu::AoImages{&ao, &linear, &movingTaps, &mip, bent ? &moments : nullptr}, flat);
        std::vector<float> flat2;
        const shader::AoKernel kern = cpu::flatKernel(in, levels, flat2);
        double expectedTaps = 0;
        float worst = 0.0f;
        float worstBent = 0.0f;
        int exact = 0;
        for (int y = 0; y < h; ++y) {
          for (int x = 0; x < w; ++x) {
            const glm::ivec2 p(x, y);
            const shader::TsaoAoResult r = pattern != nullptr ? shader::AoKernel(kern).tsao_gtaoAtPixel(
                                                                    p, 0.5f, 0.5f, pattern->slices, pattern->steps, k)
                                                              : shader::AoKernel(kern).tsao_effectAoAtPixel(p, k);
            expectedTaps += r.taps;
            const float d =
                std::max({std::abs(ao.at(x, y) - r.ao), std::abs(linear.at(x, y) - r.linear),
                          std::abs(movingTaps.at(x, y) - r.movingTaps), std::abs(mip.at(x, y) - r.meanMip)});
            worst = std::max(worst, d);
            exact += d == 0.0f ? 1 : 0;
            if (bent) {
              const std::size_t i = static_cast<std::size_t>(y * w + x);
              const std::size_t plane = static_cast<std::size_t>(w * h);
              const glm::vec3 m(moments[i], moments[plane + i], moments[2 * plane + i]);
              worstBent = std::max(worstBent, glm::length(m - r.bent));
            }
          }
        }
        const std::string what = std::string(e == Estimator::Gtao ? "gtao" : "bitmask") + (bent ? " bent" : "") +
                                 (pattern != nullptr ? ", the reference's fixed pattern" : "");
        EXPECT_EQ(taps, expectedTaps) << what;
        EXPECT_LE(worst, 2e-6f) << what;
        EXPECT_LE(worstBent, 2e-6f) << what;
        if (e == Estimator::Gtao) {
          EXPECT_EQ(exact, w * h) << what << ": the same float operations, in SIMD lanes";
        }
      }
    }
  }
}

// The history fix (historyFixStride) in the CPU's blur rows: a young pixel's taps reach
// historyFixStride / (1 + n) pixels out and lean on neighbours with a longer history; a pixel
// with a long history blurs as without the fix.
TEST(CpuBlurRows, TheHistoryFixReachesFartherWhileTheHistoryIsShort) {
  Settings s;
  s.blurRadius = 2;
  s.blurStride = 1;
  s.historyFixStride = 4.0f;
  const TsaoConstants fix = constantsWith(s, true);
  s.historyFixStride = 0.0f;
  const TsaoConstants plain = constantsWith(s, true);
  const int w = fix.size.x;
  const int h = fix.size.y;
  Image csz;
  csz.resize(w, h);
  std::fill(csz.pixels.begin(), csz.pixels.end(), 5.0f);  // one flat surface
  const cpu::CszView view{csz.pixels.data(), w};
  // A dark column 8 pixels right of column 20: 2 taps at a spacing of 4 reach it, taps 1 apart
  // do not.
  Image ao;
  ao.resize(w, h);
  std::fill(ao.pixels.begin(), ao.pixels.end(), 1.0f);
  for (int y = 0; y < h; ++y) {
    ao.at(28, y) = 0.0f;
  }
  auto blurred = [&](const TsaoConstants& k, float frames) {
    Image count;
    count.resize(w, h);
    std::fill(count.pixels.begin(), count.pixels.end(), frames);
    Image tmp;
    Image out;
    tmp.resize(w, h);
    out.resize(w, h);
    cpu::blurImage(k, ao, view, &count, tmp, out);
    return out;
  };
  const int y = h / 2;
  EXPECT_EQ(blurred(plain, 1.0f).at(20, y), 1.0f);
  EXPECT_LT(blurred(fix, 1.0f).at(20, y), 0.99f) << "history 0: taps at 4 and 8 pixels";
  EXPECT_LT(blurred(fix, 2.0f).at(24, y), 0.99f) << "history 1: taps at 2 and 4 pixels";
  EXPECT_EQ(blurred(fix, 2.0f).at(20, y), 1.0f) << "history 1: the column is beyond 2 taps of 2";
  const Image old = blurred(fix, 40.0f);
  const Image unfixed = blurred(plain, 40.0f);
  EXPECT_EQ(old.pixels, unfixed.pixels) << "a long history: the blur without the fix";

  // A young pixel between an old neighbour and a young one takes more from the old one.
  Image count;
  count.resize(w, h);
  std::fill(count.pixels.begin(), count.pixels.end(), 1.0f);
  for (int yy = 0; yy < h; ++yy) {
    count.at(28, yy) = 8.0f;  // the dark column has the longer history
  }
  Image tmp;
  Image favoured;
  tmp.resize(w, h);
  favoured.resize(w, h);
  cpu::blurImage(fix, ao, view, &count, tmp, favoured);
  EXPECT_LT(favoured.at(24, y), blurred(fix, 1.0f).at(24, y));
}

}  // namespace
