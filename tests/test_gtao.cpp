// GTAO (estimator=gtao): the shared slice math against closed forms, and the estimator on a
// scene against the ray-traced visibility it estimates.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "harness/metrics/metrics.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/lab_scenes.h"
#include "shared/gtao.h"
#include "test_util.h"
#include "tsao/cpu.h"

namespace tsao {
namespace {

using shader::vec2;
using shader::vec3;

TEST(Gtao, AcosMatchesTheLibraryEverywhere) {
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const float x = -1.0f + static_cast<float>(i) / 100000.0f;
    worst = std::max(worst, std::abs(static_cast<double>(shader::tsao_acos(x)) - std::acos(static_cast<double>(x))));
  }
  EXPECT_LT(worst, 2e-5);
}

// With no occluder (horizons at the tangent plane) the mean over a half turn of slices is 1
// for any normal facing the viewer (one slice's value is not: a slice holding a tilted normal
// counts for more than one across it). With a horizon straight up on both sides nothing is visible.
TEST(Gtao, OpenHemisphereIsFullyVisibleAndAClosedOneIsNot) {
  const vec3 viewVec(0.0f, 0.0f, 1.0f);
  for (vec3 n : {vec3(0.0f, 0.0f, 1.0f), vec3(0.6f, 0.0f, 0.8f), vec3(0.3f, -0.5f, std::sqrt(0.66f))}) {
    double mean = 0.0;
    const int slices = 256;
    for (int i = 0; i < slices; ++i) {
      const float angle = (static_cast<float>(i) + 0.5f) / slices * std::numbers::pi_v<float>;
      const shader::TsaoGtaoSlice s = shader::tsao_gtaoSlice(angle, viewVec, n);
      mean += shader::tsao_gtaoSliceVisibility(s, shader::tsao_gtaoLowHorizons(s)) / slices;
      EXPECT_NEAR(shader::tsao_gtaoSliceVisibility(s, vec2(1.0f, 1.0f)), 0.0f, 1e-4f);
    }
    EXPECT_NEAR(mean, 1.0, 2e-3) << "normal " << n.x << " " << n.y << " " << n.z;
  }
}

// A normal facing the viewer, one side's horizon at elevation e (its angle from the view vector
// pi/2 - e, cosine sin e): that side keeps the integral of cos t sin t up to pi/2 - e, cos^2(e)
// / 2, of the open side's 1/2.
TEST(Gtao, OneRaisedHorizonHidesItsCosineWeightedShare) {
  const vec3 viewVec(0.0f, 0.0f, 1.0f);
  const vec3 n(0.0f, 0.0f, 1.0f);
  const shader::TsaoGtaoSlice s = shader::tsao_gtaoSlice(0.0f, viewVec, n);
  for (float e : {0.0f, 0.3f, 0.7f, 1.2f}) {
    const float v = shader::tsao_gtaoSliceVisibility(s, vec2(std::sin(e), 0.0f));
    EXPECT_NEAR(v, 0.5f + 0.5f * std::cos(e) * std::cos(e), 1e-4f) << "elevation " << e;
  }
}

// On the corner scene the converged GTAO estimate is close to the ray-traced visibility and
// closer to it than SAO's converged obscurance is; open floor far from the walls is unoccluded.
TEST(Gtao, ConvergedEstimateTracksTheRayTracedVisibility) {
  harness::GBufferSource source(harness::cornerScene(), harness::DepthConvention::Standard);
  const test::TracedFrame traced = test::tracedFrame(source, 0, 320, 180, 512);
  const harness::GBuffer& gb = traced.gb;
  const harness::TruthImages& truth = traced.truth;
  const auto mask = harness::geometryMask(gb.depth, 1.0f);

  Settings gtao = tsao::test::saoSettings();
  gtao.estimator = Estimator::Gtao;
  Image gtaoRef;
  ASSERT_TRUE(convergedReference(gtao, gb.inputs(false), 256, gtaoRef).ok());
  Image saoRef;
  ASSERT_TRUE(convergedReference(tsao::test::saoSettings(), gb.inputs(false), 256, saoRef).ok());
  const double gtaoError = harness::rmse(gtaoRef, truth.visibility, mask);
  const double saoError = harness::rmse(saoRef, truth.visibility, mask);
  RecordProperty("gtao_rmse", std::to_string(gtaoError));
  RecordProperty("sao_rmse", std::to_string(saoError));
  EXPECT_LT(gtaoError, 0.05);
  EXPECT_LT(gtaoError, 0.6 * saoError);

  // Unoccluded pixels (no ray hit anything): GTAO sees them as open.
  const test::OpenMean open = test::meanWhereOpen(gtaoRef, truth, mask);
  ASSERT_GT(open.pixels, 1000);
  EXPECT_GT(open.mean, 0.97);
}

// Six taps a frame (one slice of three steps a side) accumulated through time on a still view
// reach the converged estimate: the slice angles cover the half turn evenly over frames and
// the unclamped mean is what accumulates, so the history's error ends far below one frame's.
TEST(Gtao, TemporalAccumulationConvergesToTheConvergedEstimate) {
  harness::GBufferSource source(harness::cornerScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  Settings s;
  s.estimator = Estimator::Gtao;
  s.blur = false;
  CpuEffect cpu;
  Image ref;
  double firstRaw = 0.0;
  for (int f = 0; f < 48; ++f) {
    source.render(f, 160, 90, gb);
    ASSERT_TRUE(cpu.render(s, gb.inputs(false)).ok());
    if (f == 0) {
      ASSERT_TRUE(convergedReference(s, gb.inputs(false), 256, ref).ok());
      firstRaw = harness::rmse(cpu.result().rawAo, ref, harness::geometryMask(gb.depth, 1.0f));
    }
  }
  const double accumulated = harness::rmse(cpu.result().ao, ref, harness::geometryMask(gb.depth, 1.0f));
  EXPECT_GT(firstRaw, 0.05);
  EXPECT_LT(accumulated, 0.35 * firstRaw);
}

// Frame 0 of the corner scene at 160x90: where the reference tests compute their references.
harness::GBuffer cornerFrame() {
  harness::GBufferSource source(harness::cornerScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  source.render(0, 160, 90, gb);
  return gb;
}

// The harness computes SAO's reference once at intensity 1 and derives every configuration's
// from it: that must equal computing each directly, including where the clamp at 0 bites.
TEST(Reference, SaoIsLinearInTheIntensityBeforeItsClamp) {
  const harness::GBuffer gb = cornerFrame();
  Settings one = tsao::test::saoSettings();
  one.intensity = 1.0f;
  Image clampedOne;
  Image linear;
  ASSERT_TRUE(convergedReference(one, gb.inputs(false), 256, clampedOne, &linear).ok());
  ASSERT_EQ(linear.pixels.size(), clampedOne.pixels.size());
  int clampedPixels = 0;
  for (float intensity : {0.36f, 0.4f, 3.0f}) {
    Settings s = tsao::test::saoSettings();
    s.intensity = intensity;
    Image direct;
    ASSERT_TRUE(convergedReference(s, gb.inputs(false), 256, direct).ok());
    double worst = 0.0;
    for (std::size_t i = 0; i < direct.pixels.size(); ++i) {
      const float derived = std::max(0.0f, 1.0f - intensity * (1.0f - linear.pixels[i]));
      worst = std::max(worst, static_cast<double>(std::abs(derived - direct.pixels[i])));
      clampedPixels += direct.pixels[i] == 0.0f ? 1 : 0;
    }
    EXPECT_LT(worst, 1e-5) << "intensity " << intensity;
  }
  EXPECT_GT(clampedPixels, 0);  // intensity 3 darkens the corner's crease to 0: the clamp is exercised
}

// The unclamped value must come back whatever the configuration accumulates: a configuration
// without temporal accumulation (plain SAO, `seed-no-temporal`) once got SAO's clamped value
// at intensity 1 instead, so its derived reference was too bright wherever the unit-intensity
// obscurance passes 1, and a comparison that listed it first scored every configuration against
// that (48-tap SAO: 0.0404 instead of 0.0175 on the hall; docs/log/DECISIONS.md).
TEST(Reference, UnclampedValueDoesNotDependOnTemporalAccumulation) {
  const harness::GBuffer gb = cornerFrame();
  Settings accumulating = tsao::test::saoSettings();
  accumulating.intensity = 1.0f;
  Settings still = accumulating;
  still.temporal = false;
  Image clamped;
  Image linearAccumulating;
  Image linearStill;
  ASSERT_TRUE(convergedReference(accumulating, gb.inputs(false), 256, clamped, &linearAccumulating).ok());
  ASSERT_TRUE(convergedReference(still, gb.inputs(false), 256, clamped, &linearStill).ok());
  ASSERT_EQ(linearStill.pixels.size(), linearAccumulating.pixels.size());
  int belowZero = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < linearStill.pixels.size(); ++i) {
    worst = std::max(worst, static_cast<double>(std::abs(linearStill.pixels[i] - linearAccumulating.pixels[i])));
    belowZero += linearAccumulating.pixels[i] < 0.0f ? 1 : 0;
  }
  EXPECT_EQ(worst, 0.0);
  EXPECT_GT(belowZero, 0);  // the corner's crease is obscured past 1 at intensity 1: the clamp would bite
}

}  // namespace
}  // namespace tsao
