// The accumulating filter (temporalFilter=accumulate; docs/ALGORITHM.md, 4b) rule by rule: the
// running mean and its cap, anti-lag, the dangerous-samples cap, the depth footprint, the clamp
// to this frame's statistics, and the blur's strength against the history's length.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "cpu/kernels.h"
#include "shared/blur.h"
#include "shared/temporal.h"

namespace {

using namespace tsao::shader;

constexpr int kW = 8;
constexpr int kH = 8;

TsaoConstants accumulateConstants(float maxFrames, float clampSigma, float antiLag, int extra = 0) {
  TsaoConstants k{};
  k.samplesParams = vec4(0.5f, 0.1f, 0.9f, 0.25f);
  k.accumParams = vec4(maxFrames, clampSigma, 0.01f, antiLag);
  k.accumBlur = vec4(0.0f, 0.0f, 1.0f, 0.0f);
  k.size = ivec4(kW, kH, 1, 0);
  k.options = ivec4(TSAO_OPT_ACCUMULATE | TSAO_OPT_TEMPORAL | TSAO_OPT_USE_HISTORY | extra, 0, 0, 0);
  return k;
}

// A still pixel averages its frames equally up to the cap, then keeps (n - 1) / n.
TEST(AccumulateBlend, IsARunningMeanUpToTheCap) {
  const TsaoConstants k = accumulateConstants(8.0f, 0.0f, 0.0f);
  float history = 0.0f;
  float frames = 0.0f;
  double sum = 0.0;
  for (int f = 0; f < 20; ++f) {
    const float current = f % 2 == 0 ? 0.2f : 0.8f;
    sum += current;
    const TsaoTemporalTerms t =
        tsao_accumulateBlend(current, 0.0f, history, frames, 0.0f, 1.0f, 1.0f, 0.0f, 0.0f, f > 0, k);
    if (f < 8) {
      EXPECT_NEAR(t.ao, sum / (f + 1), 1e-5) << "frame " << f;
      EXPECT_FLOAT_EQ(t.count, static_cast<float>(f + 1));
    } else {
      EXPECT_FLOAT_EQ(t.similarity, 7.0f / 8.0f) << "frame " << f;
      EXPECT_FLOAT_EQ(t.count, 8.0f);
    }
    history = t.ao;
    frames = t.count;
  }
}

// Anti-lag: a history the clamp moved by its whole half-width restarts the mean; by half of
// it, keeps half its frames. The samples term caps the weight at 1 - s. The footprint's
// quality scales the frames.
TEST(AccumulateBlend, AntiLagSamplesAndFootprintShortenTheHistory) {
  const TsaoConstants k = accumulateConstants(32.0f, 1.5f, 1.0f, TSAO_OPT_SAMPLES_TERM | TSAO_OPT_SAMPLES_MAX);
  TsaoTemporalTerms t = tsao_accumulateBlend(0.5f, 0.0f, 0.7f, 15.0f, 0.0f, 0.1f, 1.0f, 0.0f, 0.0f, true, k);
  EXPECT_FLOAT_EQ(t.similarity, 15.0f / 16.0f);
  t = tsao_accumulateBlend(0.5f, 0.0f, 0.7f, 15.0f, 0.1f, 0.1f, 1.0f, 0.0f, 0.0f, true, k);
  EXPECT_FLOAT_EQ(t.similarity, 0.0f) << "moved by the whole half-width";
  EXPECT_FLOAT_EQ(t.ao, 0.5f);
  t = tsao_accumulateBlend(0.5f, 0.0f, 0.7f, 16.0f, 0.05f, 0.1f, 1.0f, 0.0f, 0.0f, true, k);
  EXPECT_NEAR(t.count, 9.0f, 1e-5f) << "half of 16 frames, plus this one";
  EXPECT_NEAR(t.velocitySim, 0.5f, 1e-6f) << "the clamp's debug term";
  // Every tap moving: s = 0.9 (1 - MOVING_SAMPLES_MIN_SIMILARITY), weight at most 0.1.
  t = tsao_accumulateBlend(0.5f, 6.0f, 0.7f, 15.0f, 0.0f, 0.1f, 1.0f, 0.0f, 0.0f, true, k);
  EXPECT_NEAR(t.samplesSim, 0.9f, 1e-6f);
  EXPECT_NEAR(t.similarity, 0.1f, 1e-5f);
  // Half the footprint on another surface: half the frames.
  t = tsao_accumulateBlend(0.5f, 0.0f, 0.7f, 16.0f, 0.0f, 0.1f, 0.5f, 0.0f, 0.0f, true, k);
  EXPECT_NEAR(t.count, 9.0f, 1e-5f);
  EXPECT_FLOAT_EQ(t.depthSim, 0.5f);
  // No valid history: this frame alone.
  t = tsao_accumulateBlend(0.5f, 0.0f, 0.7f, 16.0f, 0.0f, 0.1f, 1.0f, 0.0f, 0.0f, false, k);
  EXPECT_FLOAT_EQ(t.similarity, 0.0f);
  EXPECT_FLOAT_EQ(t.count, 1.0f);
}

// A still 8x8 frame on the CPU's temporal kernel: current AO, distances and the history in
// plain arrays.
struct Frame {
  std::vector<float> current = std::vector<float>(kW * kH, 0.5f);
  std::vector<float> movingTaps = std::vector<float>(kW * kH, 0.0f);
  std::vector<float> csz = std::vector<float>(kW * kH, 4.0f);
  std::vector<glm::vec2> motion = std::vector<glm::vec2>(kW * kH, glm::vec2(0.0f));
  std::vector<float> historyAo = std::vector<float>(kW * kH, 0.5f);
  std::vector<float> historySamples = std::vector<float>(kW * kH, 0.0f);
  std::vector<float> historyCount = std::vector<float>(kW * kH, 8.0f);
  std::vector<float> historyZ = std::vector<float>(kW * kH, 4.0f);

  TemporalKernel kernel() const {
    TemporalKernel t;
    t.currentData = current.data();
    t.movingTapsData = movingTaps.data();
    t.cszData = csz.data();
    t.cszStride = kW;
    t.motionData = motion.data();
    t.motionStride = kW;
    t.historyAoData = historyAo.data();
    t.historySamplesData = historySamples.data();
    t.historyCountData = historyCount.data();
    t.historyZData = historyZ.data();
    t.width = kW;
    return t;
  }
};

// The footprint keeps only the texels on the same surface: with the reprojected point between
// four texels, one of them 2 m behind, that texel's AO never mixes in and the quality is the
// other three's bilinear share.
TEST(AccumulateFootprint, DropsTexelsOfAnotherSurfaceAndRenormalizes) {
  Frame f;
  const int at = 3 * kW + 3;
  f.historyAo[at] = 0.0f;  // another surface's AO
  f.historyZ[at] = 6.0f;
  f.historyAo[at + 1] = 0.6f;
  f.historyAo[at + kW] = 0.6f;
  f.historyAo[at + kW + 1] = 0.6f;
  const TsaoConstants k = accumulateConstants(32.0f, 0.0f, 0.0f);
  TemporalKernel kern = f.kernel();
  // Pixel position (4, 4) is the corner shared by texels (3..4, 3..4): equal bilinear weights.
  TsaoFootprint fp = kern.tsao_historyFootprint(vec2(4.0f, 4.0f), 4.0f, 0.04f, k);
  EXPECT_FLOAT_EQ(fp.ao, 0.6f);
  EXPECT_FLOAT_EQ(fp.quality, 0.75f);
  EXPECT_FALSE(fp.full);
  fp = kern.tsao_historyFootprint(vec2(5.0f, 5.0f), 4.0f, 0.04f, k);  // texels (4..5, 4..5): all valid
  EXPECT_TRUE(fp.full);
  EXPECT_FLOAT_EQ(fp.quality, 1.0f);
}

// The clamp: a history far outside this frame's statistics around the pixel (a shadow that
// moved away) is pulled into mean +- sigma * k and, with anti-lag, restarts the mean; one
// inside the box is left alone.
TEST(AccumulateClamp, CatchesAStaleHistoryAndLeavesAGoodOneAlone) {
  Frame f;
  for (int i = 0; i < kW * kH; ++i) {
    f.current[static_cast<std::size_t>(i)] = (i % 2 == 0) ? 0.85f : 0.95f;  // mean 0.9, sigma 0.05
    f.historyAo[static_cast<std::size_t>(i)] = 0.2f;                        // stale: a shadow left
  }
  const TsaoConstants k = accumulateConstants(32.0f, 1.5f, 1.0f);
  TemporalKernel kern = f.kernel();
  const ivec2 p(4, 4);
  const vec2 cur = kern.tsao_loadCurrent(p);
  TsaoTemporalTerms t =
      kern.tsao_accumulateAtPixel(p, cur, 4.0f, vec3(0.0f, 0.0f, -4.0f), vec2(4.5f, 4.5f), 4.0f, true, k);
  EXPECT_FLOAT_EQ(t.similarity, 0.0f) << "moved far beyond its half-width: the mean restarts";
  EXPECT_NEAR(t.ao, cur.x, 1e-6f);
  EXPECT_FLOAT_EQ(t.velocitySim, 1.0f);
  for (float& h : f.historyAo) {
    h = 0.91f;  // a good history: inside 0.9 +- 0.085
  }
  TemporalKernel good = f.kernel();
  t = good.tsao_accumulateAtPixel(p, cur, 4.0f, vec3(0.0f, 0.0f, -4.0f), vec2(4.5f, 4.5f), 4.0f, true, k);
  EXPECT_FLOAT_EQ(t.velocitySim, 0.0f);
  EXPECT_FLOAT_EQ(t.similarity, 8.0f / 9.0f);
  EXPECT_NEAR(t.ao, cur.x + (0.91f - cur.x) * 8.0f / 9.0f, 1e-6f);
  // Without the clamp the stale history passes.
  const TsaoConstants open = accumulateConstants(32.0f, 0.0f, 1.0f);
  t = kern.tsao_accumulateAtPixel(p, cur, 4.0f, vec3(0.0f, 0.0f, -4.0f), vec2(4.5f, 4.5f), 4.0f, true, open);
  EXPECT_FLOAT_EQ(t.similarity, 8.0f / 9.0f);
}

// The view change: a camera that moved 5 cm sideways sees a point 4 m ahead from 0.716 degrees
// apart; one that moved 4 cm toward it sees it 1% nearer (0.57 degree by the rule); a still
// camera, nothing.
TEST(AccumulateViewChange, IsTheRaysAngleAndTheDistancesChangeInDegrees) {
  const vec3 point(0.0f, 0.0f, -4.0f);
  EXPECT_NEAR(tsao_viewChange(point, vec3(0.05f, 0.0f, 0.0f), 4.0003f, 4.0f), 0.716f, 0.01f);
  EXPECT_NEAR(tsao_viewChange(point, vec3(0.0f, 0.0f, 0.04f), 4.04f, 4.0f), 0.573f, 0.005f);
  EXPECT_FLOAT_EQ(tsao_viewChange(point, vec3(0.0f), 4.0f, 4.0f), 0.0f);
  // It divides the frames a history may hold: 32 / (1 + 8 * 0.716) = 4.7.
  TsaoConstants k = accumulateConstants(32.0f, 0.0f, 0.0f);
  k.accumBlur.w = 8.0f;
  const TsaoTemporalTerms t = tsao_accumulateBlend(0.5f, 0.0f, 0.7f, 31.0f, 0.0f, 1.0f, 1.0f, 0.0f, 0.716f, true, k);
  EXPECT_NEAR(t.count, 32.0f / (1.0f + 8.0f * 0.716f), 1e-4f);
}

// The blur's strength: 1 / sqrt(1 + n * scale) of the centre's frames, never under the floor,
// 1 without accumulation (the history is not written then) or with scale 0.
TEST(BlurStrength, FallsWithTheHistorysLengthToItsFloor) {
  TsaoConstants k{};
  k.options = ivec4(TSAO_OPT_TEMPORAL, 0, 0, 0);
  k.accumBlur = vec4(1.0f, 0.25f, 1.0f, 0.0f);
  EXPECT_FLOAT_EQ(tsao_blurStrength(0.0f, k), 1.0f);
  EXPECT_FLOAT_EQ(tsao_blurStrength(3.0f, k), 0.5f);
  EXPECT_FLOAT_EQ(tsao_blurStrength(100.0f, k), 0.25f);
  k.accumBlur.x = 0.0f;
  EXPECT_FLOAT_EQ(tsao_blurStrength(100.0f, k), 1.0f);
  k.accumBlur.x = 1.0f;
  k.options.x = 0;
  EXPECT_FLOAT_EQ(tsao_blurStrength(100.0f, k), 1.0f);
}

}  // namespace
