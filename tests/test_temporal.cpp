// Each similarity term against its formula, edge cases included.
#include <gtest/gtest.h>

#include <cmath>

#include "shared/temporal.h"

namespace {

using namespace tsao::shader;

TEST(DepthSimilarity, PrintedFormAtChosenPoints) {
  EXPECT_FLOAT_EQ(tsao_depthSimilarity(0.9f, 1.0f, 0.0f, true), std::pow(0.9f, 4.0f));
  EXPECT_FLOAT_EQ(tsao_depthSimilarity(0.5f, 1.0f, 0.1f, true), std::pow(0.5f, 4.0f) + 0.1f);
  EXPECT_FLOAT_EQ(tsao_depthSimilarity(1.0f, 1.0f, 0.0f, true), 1.0f);
}

TEST(DepthSimilarity, PrintedFormSaturatesWhenHistoryIsFarther) {
  // prev depth greater than current: as printed, the ratio exceeds 1 and passes as similar.
  EXPECT_FLOAT_EQ(tsao_depthSimilarity(2.0f, 1.0f, 0.0f, true), 1.0f);
  // The symmetric form rejects it as it rejects the nearer history.
  EXPECT_FLOAT_EQ(tsao_depthSimilarity(2.0f, 1.0f, 0.0f, false), std::pow(0.5f, 4.0f));
  EXPECT_FLOAT_EQ(tsao_depthSimilarity(1.0f, 2.0f, 0.0f, false), std::pow(0.5f, 4.0f));
}

TEST(VelocitySimilarity, ZeroVelocityIsZeroAndSaturates) {
  EXPECT_FLOAT_EQ(tsao_velocitySimilarity(0.0f, 0.05f), 0.0f);
  EXPECT_FLOAT_EQ(tsao_velocitySimilarity(10.0f, 0.05f), 0.5f);
  EXPECT_FLOAT_EQ(tsao_velocitySimilarity(100.0f, 0.05f), 1.0f);
}

TEST(SamplesSimilarity, CurrentTermAtChosenPoints) {
  const float low = 0.9f;
  const float minSim = 0.1f;
  EXPECT_FLOAT_EQ(tsao_currentSamplesTerm(0.0f, 0.5f, low, minSim), 0.0f);
  EXPECT_FLOAT_EQ(tsao_currentSamplesTerm(1.0f, 0.5f, low, minSim), 0.5f * (low - minSim));
  // Every tap moving: saturated.
  EXPECT_FLOAT_EQ(tsao_currentSamplesTerm(6.0f, 0.5f, low, minSim), low - minSim);
}

TEST(SamplesSimilarity, MinSmoothingCannotExceedCurrentMaxPersists) {
  // The object has passed (current 0) after a strong previous term.
  EXPECT_FLOAT_EQ(tsao_smoothSamplesTerm(0.0f, 0.8f, 0.9f, false), 0.0f);
  EXPECT_FLOAT_EQ(tsao_smoothSamplesTerm(0.0f, 0.8f, 0.9f, true), 0.72f);
  // Arriving (current high, prev 0): min ramps up slowly, max takes the current at once.
  EXPECT_FLOAT_EQ(tsao_smoothSamplesTerm(0.8f, 0.0f, 0.9f, false), 0.08f);
  EXPECT_FLOAT_EQ(tsao_smoothSamplesTerm(0.8f, 0.0f, 0.9f, true), 0.8f);
}

TEST(Combine, PrintedAndNormalizedForms) {
  const float low = 0.9f;
  const float high = 0.3f;
  // Still, unoccluded pixel: printed gives low * (low - high), normalized gives low.
  EXPECT_FLOAT_EQ(tsao_combineSimilarity(1.0f, 0.0f, 0.0f, low, high, true), low * (low - high));
  EXPECT_FLOAT_EQ(tsao_combineSimilarity(1.0f, 0.0f, 0.0f, low, high, false), low);
  // Fast pixel: normalized falls to high.
  EXPECT_FLOAT_EQ(tsao_combineSimilarity(1.0f, 1.0f, 0.0f, low, high, false), high);
  // Printed at velocity 1 goes negative before the subtraction and saturates to 0.
  EXPECT_FLOAT_EQ(tsao_combineSimilarity(1.0f, 1.0f, 0.0f, low, high, true), 0.0f);
  // The samples term subtracts and saturates.
  EXPECT_FLOAT_EQ(tsao_combineSimilarity(1.0f, 0.0f, 0.5f, low, high, false), 0.4f);
  EXPECT_FLOAT_EQ(tsao_combineSimilarity(1.0f, 0.0f, 2.0f, low, high, false), 0.0f);
  // Disocclusion scales the weight.
  EXPECT_FLOAT_EQ(tsao_combineSimilarity(0.5f, 0.0f, 0.0f, low, high, false), 0.45f);
}

TsaoConstants temporalConstants(int options) {
  TsaoConstants k{};
  k.temporalParams = vec4(0.0f, 0.05f, 0.9f, 0.3f);
  k.samplesParams = vec4(0.5f, 0.1f, 0.9f, 0.25f);
  k.options = ivec4(options, 0, 0, 0);
  return k;
}

TEST(TemporalBlend, BlendsTowardHistoryBySimilarity) {
  const int all = TSAO_OPT_DEPTH_TERM | TSAO_OPT_VELOCITY_TERM | TSAO_OPT_SAMPLES_TERM | TSAO_OPT_SAMPLES_MAX;
  TsaoConstants k = temporalConstants(all);
  TsaoTemporalTerms t = tsao_temporalBlend(0.2f, 0.0f, 4.0f, 4.0f, 0.6f, 0.0f, 0.0f, true, k);
  EXPECT_FLOAT_EQ(t.similarity, 0.9f);
  EXPECT_FLOAT_EQ(t.ao, 0.2f + (0.6f - 0.2f) * 0.9f);
  // Invalid history: weight 0, the current value passes through.
  t = tsao_temporalBlend(0.2f, 0.0f, 4.0f, 4.0f, 0.6f, 0.0f, 0.0f, false, k);
  EXPECT_FLOAT_EQ(t.similarity, 0.0f);
  EXPECT_FLOAT_EQ(t.ao, 0.2f);
  // A disabled term has no effect: velocity off at high speed keeps the still weight.
  k = temporalConstants(all & ~TSAO_OPT_VELOCITY_TERM);
  t = tsao_temporalBlend(0.2f, 0.0f, 4.0f, 4.0f, 0.6f, 0.0f, 50.0f, true, k);
  EXPECT_FLOAT_EQ(t.similarity, 0.9f);
  // Every tap moving, samples term on: weight falls to MOVING_SAMPLES_MIN_SIMILARITY.
  k = temporalConstants(all);
  t = tsao_temporalBlend(0.2f, 6.0f, 4.0f, 4.0f, 0.6f, 0.0f, 0.0f, true, k);
  EXPECT_NEAR(t.similarity, 0.1f, 1e-6f);
}

// With the history's frame count, a still pixel's output is the plain mean of its frames until
// it holds 1 / (1 - LOW) of them, then the exponential average at LOW; a disoccluded pixel
// starts over. Without it the weight is LOW from the second frame on.
TEST(HistoryConfidence, AStillPixelAveragesItsFirstFramesEquallyThenKeepsLow) {
  const int all = TSAO_OPT_DEPTH_TERM | TSAO_OPT_VELOCITY_TERM | TSAO_OPT_SAMPLES_TERM | TSAO_OPT_SAMPLES_MAX;
  for (bool confidence : {true, false}) {
    TsaoConstants k = temporalConstants(all | (confidence ? TSAO_OPT_CONFIDENCE : 0));
    float history = 0.0f;
    float count = 0.0f;
    double sum = 0.0;
    for (int f = 0; f < 30; ++f) {
      const float current = (f % 3 == 0) ? 0.3f : 0.6f + 0.01f * static_cast<float>(f);
      sum += current;
      const bool valid = f > 0;
      TsaoTemporalTerms t = tsao_temporalBlend(current, 0.0f, 4.0f, 4.0f, history, 0.0f, 0.0f, valid, k);
      t = tsao_historyConfidence(t, current, history, valid ? count : 0.0f, k);
      EXPECT_EQ(t.count, static_cast<float>(f + 1));
      if (confidence && f < 9) {
        EXPECT_NEAR(t.ao, sum / (f + 1), 1e-5) << "frame " << f;
        EXPECT_NEAR(t.similarity, f / (f + 1.0f), 1e-6f);
      } else {
        EXPECT_FLOAT_EQ(t.similarity, f == 0 ? 0.0f : 0.9f) << "frame " << f;
      }
      history = t.ao;
      count = t.count;
    }
    // Disoccluded (the stored distance is another surface's): the count starts over.
    TsaoTemporalTerms t = tsao_temporalBlend(0.5f, 0.0f, 4.0f, 16.0f, history, 0.0f, 0.0f, true, k);
    t = tsao_historyConfidence(t, 0.5f, history, count, k);
    EXPECT_LT(t.count, 1.2f);
  }
}

}  // namespace
