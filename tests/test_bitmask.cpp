// The visibility bitmask (estimator=bitmask): its sector math against closed forms (an open
// hemisphere, one raised horizon as GTAO has it, a thin plate that hides only its own span) and
// the estimator on scenes against the ray-traced visibility it estimates.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "harness/metrics/metrics.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/lab_scenes.h"
#include "shared/gtao.h"
#include "tsao/cpu.h"

namespace tsao {
namespace {

using shader::vec2;
using shader::vec3;
constexpr float kPi = std::numbers::pi_v<float>;

// With no sector occluded the slice's visibility is GTAO's with the tangent-plane horizons, for
// any normal; the mean over a half turn of slices is then 1. With every sector occluded it is 0.
TEST(Bitmask, OpenSlicesMatchGtaoAndAClosedSliceIsDark) {
  const vec3 viewVec(0.0f, 0.0f, 1.0f);
  for (vec3 n : {vec3(0.0f, 0.0f, 1.0f), vec3(0.6f, 0.0f, 0.8f), vec3(0.3f, -0.5f, std::sqrt(0.66f))}) {
    double mean = 0.0;
    const int slices = 256;
    for (int i = 0; i < slices; ++i) {
      const float angle = (static_cast<float>(i) + 0.5f) / slices * kPi;
      const shader::TsaoGtaoSlice s = shader::tsao_gtaoSlice(angle, viewVec, n);
      const float open = shader::tsao_bitmaskSliceVisibility(s, 0u);
      EXPECT_NEAR(open, shader::tsao_gtaoSliceVisibility(s, shader::tsao_gtaoLowHorizons(s)), 1e-5f);
      EXPECT_NEAR(shader::tsao_bitmaskSliceVisibility(s, 0xFFFFFFFFu), 0.0f, 1e-6f);
      mean += open / slices;
    }
    EXPECT_NEAR(mean, 1.0, 2e-3) << "normal " << n.x << " " << n.y << " " << n.z;
  }
}

// A normal facing the viewer and one side occluded from the tangent plane up to elevation e, by
// a wall thick enough to hide everything below its top (the back's angle past the tangent
// plane): GTAO's raised horizon, 1/2 + cos^2(e) / 2, to within the sector's rounding (the
// occluded span is widened to whole sectors of pi/32: at most one sector's weight).
TEST(Bitmask, AThickOccluderHidesWhatGtaosHorizonHides) {
  const vec3 viewVec(0.0f, 0.0f, 1.0f);
  const shader::TsaoGtaoSlice s = shader::tsao_gtaoSlice(0.0f, viewVec, vec3(0.0f, 0.0f, 1.0f));
  for (float e : {0.3f, 0.7f, 1.2f}) {
    // A sample on the + side (screen x, view +x) at elevation e, 0.5 m away; back 10 m behind.
    const vec3 front(0.5f * std::cos(e), 0.0f, 0.5f * std::sin(e));
    const unsigned mask = shader::tsao_bitmaskSample(s, front, viewVec, 10.0f, 1.0f);
    const float v = shader::tsao_bitmaskSliceVisibility(s, mask);
    const float gtao = 0.5f + 0.5f * std::cos(e) * std::cos(e);
    // One sector weighs at most (pi/32) / 2: the slice measure's density, sin(2t) / 2 here, is at
    // most 1/2.
    EXPECT_NEAR(v, gtao, 0.5f * kPi / 32.0f) << "elevation " << e;
    EXPECT_LE(v, gtao + 1e-5f) << "a widened span hides more, never less";
  }
}

// A thin plate: the same sample with a back only 5 cm behind hides only the sectors between
// its front and back angles, a small share; GTAO (and a thick occluder) hide everything below
// its top. The sector weights of that span are the slice measure between the two angles.
TEST(Bitmask, AThinOccluderHidesOnlyItsOwnSpan) {
  const vec3 viewVec(0.0f, 0.0f, 1.0f);
  const shader::TsaoGtaoSlice s = shader::tsao_gtaoSlice(0.0f, viewVec, vec3(0.0f, 0.0f, 1.0f));
  const float e = 0.7f;
  const vec3 front(0.5f * std::cos(e), 0.0f, 0.5f * std::sin(e));
  const unsigned thin = shader::tsao_bitmaskSample(s, front, viewVec, 0.05f, 1.0f);
  const unsigned thick = shader::tsao_bitmaskSample(s, front, viewVec, 10.0f, 1.0f);
  EXPECT_NE(thin, 0u);
  EXPECT_EQ(thin & ~thick, 0u) << "the thin span lies within the thick one";
  const float thinV = shader::tsao_bitmaskSliceVisibility(s, thin);
  const float thickV = shader::tsao_bitmaskSliceVisibility(s, thick);
  // The span: from the front's angle to the back's, (x, z) = front - (0, 0, 0.05).
  const float a = std::atan2(front.x, front.z);
  const float b = std::atan2(front.x, front.z - 0.05f);
  auto measure = [](float t) { return 0.25f * (1.0f - std::cos(2.0f * t)); };  // gamma 0, t >= 0
  const float hidden = measure(b) - measure(a);
  EXPECT_GT(1.0f - thinV, hidden - 1e-5f);
  EXPECT_LT(1.0f - thinV, hidden + 2.0f * 0.5f * kPi / 32.0f) << "within one sector on each end";
  EXPECT_LT(1.0f - thinV, 0.5f * (1.0f - thickV)) << "a thin plate hides far less than a wall";
}

// A sample below the pixel's tangent plane occludes nothing, on either side.
TEST(Bitmask, SamplesBelowTheTangentPlaneOccludeNothing) {
  const vec3 viewVec(0.0f, 0.0f, 1.0f);
  const shader::TsaoGtaoSlice s = shader::tsao_gtaoSlice(0.0f, viewVec, vec3(0.0f, 0.0f, 1.0f));
  for (float side : {1.0f, -1.0f}) {
    const vec3 below(side * 0.4f, 0.0f, -0.2f);
    EXPECT_EQ(shader::tsao_bitmaskSample(s, below, viewVec, 0.5f, side), 0u) << "side " << side;
  }
}

// On the corner scene (thick walls and a solid box) the converged bitmask estimate with a
// thickness beyond the scene's depth range is GTAO's own (the same horizons, in sectors), and
// both track the ray-traced visibility.
TEST(Bitmask, WithAWideThicknessItIsGtaoOnTheCorner) {
  harness::GBufferSource source(harness::cornerScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  source.render(0, 320, 180, gb);
  harness::TruthImages truth;
  source.traceGroundTruth(gb, {1.0f, 512}, truth);
  const auto mask = harness::geometryMask(gb.depth, 1.0f);
  Settings gtao;
  gtao.estimator = Estimator::Gtao;
  Settings bitmask = gtao;
  bitmask.estimator = Estimator::Bitmask;
  bitmask.bitmaskThickness = 100.0f;
  Image gtaoRef;
  Image bitmaskRef;
  ASSERT_TRUE(convergedReference(gtao, gb.inputs(false), 256, gtaoRef).ok());
  ASSERT_TRUE(convergedReference(bitmask, gb.inputs(false), 256, bitmaskRef).ok());
  const double between = harness::rmse(bitmaskRef, gtaoRef, mask);
  const double bitmaskError = harness::rmse(bitmaskRef, truth.visibility, mask);
  const double gtaoError = harness::rmse(gtaoRef, truth.visibility, mask);
  RecordProperty("bitmask_rmse", std::to_string(bitmaskError));
  RecordProperty("gtao_rmse", std::to_string(gtaoError));
  // GTAO fades occluders over the outer 5% of the radius where the bitmask cuts them: a few
  // hundredths apart at most (the sectors' rounding adds under one sector's weight).
  EXPECT_LT(between, 0.03);
  EXPECT_LT(bitmaskError, 0.05);
}

}  // namespace
}  // namespace tsao
