// The visibility bitmask (estimator=bitmask): its sector math against closed forms (an open
// hemisphere, one raised horizon as GTAO has it, a thin plate that hides only its own span) and
// the estimator on scenes against the ray-traced visibility it estimates.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "harness/metrics/metrics.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/lab_scenes.h"
#include "harness/scene/thin.h"
#include "shared/gtao.h"
#include "test_util.h"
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
// The CPU rows' form (a sum over all 33 sector boundaries) against the walk over the runs
// (what the GPU and a pixel at a time run): the same visibility and moment, for masks with no
// run, one, many, every sector, and runs at both ends, across the projected normal's angles.
TEST(Bitmask, TheBoundarySumIsTheWalk) {
  const vec3 viewVec(0.0f, 0.0f, 1.0f);
  const shader::uint masks[] = {0u,          0xFFFFFFFFu, 0x0000FF00u, 0x80000001u, 0xAAAAAAAAu,
                                0x0F0F0F0Fu, 0x00000001u, 0x80000000u, 0x7FFFFFFEu, 0x12345678u};
  for (float angle = -1.5f; angle <= 1.5f; angle += 0.25f) {
    const vec3 n(std::sin(angle), 0.0f, std::cos(angle));
    const shader::TsaoGtaoSlice s = shader::tsao_gtaoSlice(0.0f, viewVec, n);
    for (shader::uint mask : masks) {
      for (bool moment : {false, true}) {
        const vec3 walk = shader::tsao_bitmaskSliceWalk(s, mask, moment);
        const vec3 sum = shader::tsao_bitmaskSliceSum(s, mask, moment);
        for (int c = 0; c < 3; ++c) {
          EXPECT_NEAR(sum[c], walk[c], 2e-6f) << "angle " << angle << " mask " << mask << " component " << c;
        }
      }
    }
  }
  // Not trivially zero: an open slice facing the camera sees its whole measure.
  const shader::TsaoGtaoSlice facing = shader::tsao_gtaoSlice(0.0f, viewVec, viewVec);
  EXPECT_GT(shader::tsao_bitmaskSliceSum(facing, 0u, true).x, 0.4f);
}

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
// both track the ray-traced visibility; the open floor is open whatever the thickness.
TEST(Bitmask, WithAWideThicknessItIsGtaoOnTheCorner) {
  harness::GBufferSource source(harness::cornerScene(), harness::DepthConvention::Standard);
  const test::TracedFrame traced = test::tracedFrame(source, 0, 320, 180, 512);
  const harness::GBuffer& gb = traced.gb;
  const harness::TruthImages& truth = traced.truth;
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

  // The open floor (no ray hit anything: an infinite plane as far as the radius sees) stays
  // open at any thickness.
  Settings thin = bitmask;
  thin.bitmaskThickness = 0.05f;
  Image thinRef;
  ASSERT_TRUE(convergedReference(thin, gb.inputs(false), 256, thinRef).ok());
  const test::OpenMean open = test::meanWhereOpen(thinRef, truth, mask);
  ASSERT_GT(open.pixels, 1000);
  EXPECT_GT(open.mean, 0.98);
}

// The pixel that shows world point `p` in the G-buffer's frame.
std::size_t pixelOf(const harness::GBuffer& gb, glm::vec3 p) {
  const glm::vec4 clip = gb.camera.projection * gb.camera.view * glm::vec4(p, 1.0f);
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;
  const int x = static_cast<int>((ndc.x * 0.5f + 0.5f) * static_cast<float>(gb.width));
  const int y = static_cast<int>((ndc.y * 0.5f + 0.5f) * static_cast<float>(gb.height));
  return static_cast<std::size_t>(y) * static_cast<std::size_t>(gb.width) + static_cast<std::size_t>(x);
}

// The thin-occluder mask on the lab scene made for it: the poles are thin and the wall just
// behind them is marked; the wall far from everything, the floor in front of the poles, and the
// deep shelf's back (behind 3 cm boards, but thick sides) are handled as the mask's rule says.
TEST(ThinMetric, MarksTheWallBehindThinOccludersOnly) {
  harness::GBufferSource source(harness::thinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  source.render(0, 320, 180, gb);
  const auto thin = harness::thinPixels(source, gb);
  const auto behind = harness::behindThinOccluders(gb, thin, 1.0f);
  ASSERT_EQ(thin.size(), gb.viewDepth.size());
  // The middle pole (0.7, z -3.4; 5 cm) at 1.5 m, and the wall right behind it.
  EXPECT_EQ(thin[pixelOf(gb, {0.7f, 1.5f, -3.375f})], 1);
  EXPECT_EQ(behind[pixelOf(gb, {0.75f, 1.5f, -3.999f})], 1);
  // The wall at 2.8 m, far above and beside everything: neither.
  EXPECT_EQ(thin[pixelOf(gb, {-1.2f, 2.8f, -3.999f})], 0);
  EXPECT_EQ(behind[pixelOf(gb, {-1.2f, 2.8f, -3.999f})], 0);
  // The floor 1.5 m in front of the poles is nearer the camera than any of them.
  EXPECT_EQ(behind[pixelOf(gb, {0.7f, 0.001f, -1.6f})], 0);
  std::size_t thinCount = 0, behindCount = 0;
  for (std::size_t i = 0; i < thin.size(); ++i) {
    thinCount += thin[i];
    behindCount += behind[i];
    EXPECT_FALSE(thin[i] != 0 && behind[i] != 0) << "a thin pixel is not behind another";
  }
  EXPECT_GT(thinCount, 300u);
  EXPECT_GT(behindCount, 3 * thinCount) << "the radius reaches far beyond each thin pixel";
}

// Behind the poles (the wall between x -0.3 and 1.5 m, within their radius) the converged
// bitmask with a thickness near theirs is far closer to the ray-traced visibility than GTAO,
// whose horizons darken everything below them (a halo). Over the whole mask it is not: the
// deep shelf's 3 cm boards, thin along the camera's rays, hide its inside from the truth's rays
// far more than a 10 cm thickness says (docs/log/DECISIONS.md, "The visibility bitmask").
TEST(ThinMetric, TheBitmaskRemovesTheHaloGtaoCastsBehindThePoles) {
  harness::GBufferSource source(harness::thinScene(), harness::DepthConvention::Standard);
  const test::TracedFrame traced = test::tracedFrame(source, 0, 320, 180, 256);
  const harness::GBuffer& gb = traced.gb;
  const harness::TruthImages& truth = traced.truth;
  std::vector<std::uint8_t> poles = harness::behindThinOccluders(gb, harness::thinPixels(source, gb), 1.0f);
  std::size_t count = 0;
  for (std::size_t i = 0; i < poles.size(); ++i) {
    const glm::vec3 p = gb.position[i];
    poles[i] = poles[i] != 0 && p.z < -3.99f && p.x > -0.3f && p.x < 1.5f ? 1 : 0;
    count += poles[i];
  }
  ASSERT_GT(count, 500u);
  Settings gtao;
  gtao.estimator = Estimator::Gtao;
  Settings bitmask = gtao;
  bitmask.estimator = Estimator::Bitmask;
  bitmask.bitmaskThickness = 0.1f;
  Image gtaoRef, bitmaskRef;
  ASSERT_TRUE(convergedReference(gtao, gb.inputs(false), 256, gtaoRef).ok());
  ASSERT_TRUE(convergedReference(bitmask, gb.inputs(false), 256, bitmaskRef).ok());
  const double g = *harness::maskedRmse(gtaoRef, truth.visibility, poles);
  const double b = *harness::maskedRmse(bitmaskRef, truth.visibility, poles);
  RecordProperty("gtao_rmse_behind_poles", std::to_string(g));
  RecordProperty("bitmask_rmse_behind_poles", std::to_string(b));
  EXPECT_LT(b, 0.6 * g);  // measured 0.51x (0.073 against 0.143) at 320x180
}
// The ray-traced bent normal (TruthImages::bentNormal): on the open floor it is the surface
// normal (up to the mean of 512 rays' noise); on the floor near the corner's back wall it leans
// away from the wall; and surface_normal_error_deg's mean angle reads both.
TEST(BentNormalTruth, IsTheNormalInTheOpenAndLeansAwayFromWalls) {
  harness::GBufferSource source(harness::cornerScene(), harness::DepthConvention::Standard);
  const test::TracedFrame traced = test::tracedFrame(source, 0, 160, 90, 512);
  const harness::GBuffer& gb = traced.gb;
  const harness::TruthImages& truth = traced.truth;
  ASSERT_EQ(truth.bentNormal.size(), gb.normals.size());
  const glm::mat3 viewToWorld = glm::transpose(glm::mat3(gb.camera.view));
  std::vector<std::uint8_t> open(gb.normals.size(), 0), nearWall(gb.normals.size(), 0);
  double lean = 0.0;
  for (std::size_t i = 0; i < gb.normals.size(); ++i) {
    if (gb.viewDepth[i] <= 0.0f) {
      continue;
    }
    const glm::vec3 n = viewToWorld * gb.normals[i];
    const glm::vec3 p = gb.position[i];
    open[i] = truth.visibility.pixels[i] == 1.0f ? 1 : 0;
    // Floor (normal up) within 0.5 m of the back wall (z = -4), away from the box and left wall.
    if (n.y > 0.99f && p.z < -3.5f && p.x > 0.5f && truth.visibility.pixels[i] < 0.9f) {
      nearWall[i] = 1;
      lean += (viewToWorld * truth.bentNormal[i]).z;
    }
  }
  const auto openError = harness::meanAngleDegrees(gb.normals, truth.bentNormal, open);
  const auto wallError = harness::meanAngleDegrees(gb.normals, truth.bentNormal, nearWall);
  ASSERT_TRUE(openError && wallError);
  std::size_t count = 0;
  for (std::uint8_t m : nearWall) {
    count += m;
  }
  ASSERT_GT(count, 20u);
  EXPECT_LT(*openError, 3.0) << "512 cosine rays: the mean direction's noise is about 1.3 degrees";
  EXPECT_GT(*wallError, 3.0 * *openError) << "a wall in the hemisphere bends the normal away";
  EXPECT_GT(lean / static_cast<double>(count), 0.1) << "toward +z: away from the back wall";
}

}  // namespace
}  // namespace tsao
