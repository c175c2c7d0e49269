// The metrics of a picture under motion (docs/METRICS.md): stability, the change of the output
// at still surface points, and young_error, the error where the history is 0-2 frames old, on
// synthetic frames that separate each from flicker and from each other.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>

#include "harness/metrics/metrics.h"
#include "metric_frames.h"

namespace tsao::harness {
namespace {

using test::filled;
using test::kH;
using test::kW;
using test::wallFrame;

// A still view whose reference darkens by 0.1 (a view-dependent estimate does this as the
// camera moves): an output that follows the reference has no flicker but changes, so it is
// unstable; one that holds still flickers by the reference's change, but is stable.
TEST(MotionMetrics, StabilityScoresTheOutputsChangeWhereFlickerScoresItsDifferenceFromTheReferences) {
  MetricHistory history(1.0f);
  history.push(wallFrame(true));
  MetricFrame darker = wallFrame(false);
  std::fill(darker.reference.pixels.begin(), darker.reference.pixels.end(), 0.7f);
  const FrameMasks& m = history.push(std::move(darker));
  const std::size_t n = static_cast<std::size_t>(kW) * kH;
  EXPECT_GT(m.stablePixels, n * 8 / 10);
  const Image& prevRef = history.previous()->reference;
  const Image& ref = history.current().reference;

  EXPECT_NEAR(*flickerResampled(ref, prevRef, ref, prevRef, m.previousFootprint), 0.0, 1e-6);
  EXPECT_NEAR(*stability(ref, prevRef, m.previousFootprint, m.stable), 0.1, 1e-6);

  const Image still = filled(0.8f);
  EXPECT_NEAR(*flickerResampled(still, still, ref, prevRef, m.previousFootprint), 0.1, 1e-6);
  EXPECT_NEAR(*stability(still, still, m.previousFootprint, m.stable), 0.0, 1e-9);
}

// Points within twice the effect radius of a mover are not still points: an output that
// changes only there flickers, but is stable.
TEST(MotionMetrics, StabilityLeavesOutWhatAMoverReaches) {
  auto withMover = [](bool reset) {
    MetricFrame f = wallFrame(reset);
    f.moverSpheres = {glm::vec4(0.0f, 0.0f, -4.0f, 1.0f)};  // 1 unit in front of the wall's centre
    return f;
  };
  MetricHistory history(1.0f);
  history.push(withMover(true));
  const FrameMasks& m = history.push(withMover(false));
  const MetricFrame& now = history.current();
  Image before = filled(0.8f);
  Image after = before;
  std::size_t near = 0;
  for (std::size_t i = 0; i < after.pixels.size(); ++i) {
    const bool reached = glm::length(now.position[i] - glm::vec3(0.0f, 0.0f, -4.0f)) < 1.0f + 2.0f;
    if (reached) {
      after.pixels[i] = 0.5f;  // the mover's shadow moved
      ++near;
      EXPECT_EQ(m.stable[i], 0) << i;
    }
  }
  ASSERT_GT(near, 0u);
  ASSERT_GT(m.stablePixels, 0u);
  EXPECT_GT(*flickerResampled(after, before, now.reference, history.previous()->reference, m.previousFootprint), 0.01);
  EXPECT_NEAR(*stability(after, before, m.previousFootprint, m.stable), 0.0, 1e-9);
}

// A pan of half a pixel a frame brings new columns in on the right. An output fixed to the
// world is stable however wrong it is where the columns are new (age 0; a still point's
// footprint in the frame before can reach a column 2 frames younger than its own, so an error
// at ages 1-2 would reach it); young_error sees only that error. An output fixed to the screen
// changes everywhere.
TEST(MotionMetrics, APanSeparatesYoungErrorFromStability) {
  const float step = 0.125f;  // world units a frame: half a pixel
  auto worldValue = [](const glm::vec3& p) { return 0.5f + 0.02f * p.x; };
  MetricHistory history(1.0f);
  YoungError fixedToWorld;
  YoungError wrongWhereNew;
  double stabilityWrongWhereNew = 0.0;
  double stabilityScreen = 0.0;
  Image prevWorld;
  Image prevWrong;
  Image prevScreen;
  for (int t = 0; t < 12; ++t) {
    MetricFrame f = wallFrame(t == 0, step * static_cast<float>(t));
    for (std::size_t i = 0; i < f.position.size(); ++i) {
      f.reference.pixels[i] = worldValue(f.position[i]);
    }
    const FrameMasks& m = history.push(std::move(f));
    const MetricFrame& now = history.current();
    Image world = now.reference;
    Image wrong = world;
    Image screen = filled(0.0f);
    for (std::size_t i = 0; i < world.pixels.size(); ++i) {
      if (m.age[i] == 0) {
        wrong.pixels[i] += 0.2f;
      }
      screen.pixels[i] = 0.5f + 0.005f * static_cast<float>(i % kW);
    }
    if (t >= 4) {  // after the first frame's all-new pixels have aged
      ASSERT_GT(m.stablePixels, 0u) << t;
      fixedToWorld += youngError(world, now.reference, m.age);
      wrongWhereNew += youngError(wrong, now.reference, m.age);
      stabilityWrongWhereNew += *stability(wrong, prevWrong, m.previousFootprint, m.stable);
      stabilityScreen += *stability(screen, prevScreen, m.previousFootprint, m.stable);
      EXPECT_NEAR(*stability(world, prevWorld, m.previousFootprint, m.stable), 0.0, 1e-5) << t;
    }
    prevWorld = world;
    prevWrong = wrong;
    prevScreen = screen;
  }
  ASSERT_TRUE(wrongWhereNew.rmse(0).has_value());
  EXPECT_GT(wrongWhereNew.pixels[0], 0u);
  EXPECT_NEAR(*wrongWhereNew.rmse(0), 0.2, 1e-5);
  EXPECT_NEAR(*wrongWhereNew.rmse(1), 0.0, 1e-9);
  const double young = static_cast<double>(wrongWhereNew.pixels[0] + wrongWhereNew.pixels[1] + wrongWhereNew.pixels[2]);
  EXPECT_NEAR(*wrongWhereNew.rmse(), 0.2 * std::sqrt(static_cast<double>(wrongWhereNew.pixels[0]) / young), 1e-5);
  EXPECT_NEAR(*fixedToWorld.rmse(), 0.0, 1e-9);
  EXPECT_NEAR(stabilityWrongWhereNew, 0.0, 1e-4);
  // Half a pixel of pan moves the screen-fixed ramp by 0.0025 under each still point.
  EXPECT_NEAR(stabilityScreen / 8.0, 0.0025, 2e-4);
}

// Ages beyond 2 do not count, and an empty young set has no value.
TEST(MotionMetrics, YoungErrorCountsOnlyAges0To2) {
  const Image ref = filled(0.6f);
  const Image off = filled(0.7f);
  std::vector<std::uint16_t> age(ref.pixels.size(), 3);
  EXPECT_FALSE(youngError(off, ref, age).rmse().has_value());
  age[0] = 0;
  age[1] = 1;
  age[2] = 2;
  age[3] = kBackgroundAge;
  const YoungError e = youngError(off, ref, age);
  EXPECT_EQ(e.pixels[0] + e.pixels[1] + e.pixels[2], 3u);
  EXPECT_NEAR(*e.rmse(1), 0.1, 1e-6);
  EXPECT_NEAR(*e.rmse(), 0.1, 1e-6);
}

}  // namespace
}  // namespace tsao::harness
