// More taps where the history is short (youngEvaluations; docs/ALGORITHM.md, "4d") on the CPU
// backend: which tiles take them, what they cost, and that they bring the estimate nearer the
// converged one. The Vulkan backend's tiles: Vulkan.ParityHoldsWithYoungTaps (test_vulkan.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "harness/scene/gbuffer.h"
#include "harness/scene/scene.h"
#include "shared/dispatch.h"
#include "tsao/cpu.h"

namespace {

using namespace tsao;

constexpr int kW = 160;
constexpr int kH = 90;
constexpr int kTile = shader::TSAO_GROUP_SIZE;

double meanAbsDiff(const Image& a, const Image& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    sum += std::abs(static_cast<double>(a.pixels[i]) - b.pixels[i]);
  }
  return sum / static_cast<double>(a.pixels.size());
}

// The tiles in which some pixel of `a` differs from `b`, as a mask of tiles (row-major).
std::vector<bool> changedTiles(const Image& a, const Image& b) {
  const int tilesX = (a.width + kTile - 1) / kTile;
  std::vector<bool> changed(static_cast<std::size_t>(tilesX * ((a.height + kTile - 1) / kTile)), false);
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      if (a.at(x, y) != b.at(x, y)) {
        changed[static_cast<std::size_t>((y / kTile) * tilesX + x / kTile)] = true;
      }
    }
  }
  return changed;
}

// A still camera over frame 0 of the built-in scene, held: no motion, no movers.
struct StillFrames {
  harness::GBufferSource source{harness::builtinScene(), harness::DepthConvention::Standard};
  harness::GBuffer gb;
  StillFrames() {
    source.render(0, kW, kH, gb);
    std::fill(gb.motion.begin(), gb.motion.end(), glm::vec2(0.0f));
    std::fill(gb.moving.begin(), gb.moving.end(), std::uint8_t{0});
  }
  CpuFrameInputs at(int f) const {
    CpuFrameInputs in = gb.inputs(false);
    in.camera.frameIndex = static_cast<std::uint64_t>(f);
    in.camera.resetHistory = f == 0;
    in.camera.prevView = in.camera.view;
    in.camera.prevProjection = in.camera.projection;
    return in;
  }
};

// Every tile is young until the history holds youngFrames frames: under a still camera the
// first two frames (0 and 1 frames of history) take 1 + youngEvaluations times the taps, and
// from the third on the frame is exactly the one without the setting.
TEST(YoungTaps, AStillViewTakesThemUntilItsHistoryHoldsYoungFrames) {
  StillFrames still;
  Settings young;
  young.youngEvaluations = 2;
  const Settings plain;
  CpuEffect a;
  CpuEffect b;
  for (int f = 0; f < 4; ++f) {
    ASSERT_TRUE(a.render(young, still.at(f)).ok());
    ASSERT_TRUE(b.render(plain, still.at(f)).ok());
    const CpuFrameResult& ra = a.result();
    const CpuFrameResult& rb = b.result();
    ASSERT_GT(rb.tapsPerPixel, 1.0);
    if (f < 2) {
      EXPECT_DOUBLE_EQ(ra.tapsPerPixel, 3.0 * rb.tapsPerPixel) << "frame " << f << ": every tile is young";
      EXPECT_GT(meanAbsDiff(ra.rawAo, rb.rawAo), 1e-3) << "frame " << f;
    } else {
      EXPECT_DOUBLE_EQ(ra.tapsPerPixel, rb.tapsPerPixel) << "frame " << f << ": no tile is young";
      EXPECT_EQ(meanAbsDiff(ra.rawAo, rb.rawAo), 0.0) << "frame " << f;
    }
  }
}

// The first frame's three evaluations lie nearer the converged 64-tap estimate than one.
TEST(YoungTaps, TheEvaluationsBringAYoungPixelNearerTheConvergedEstimate) {
  StillFrames still;
  for (Estimator e : {Estimator::Sao, Estimator::Gtao, Estimator::Bitmask}) {
    Settings plain;
    plain.estimator = e;
    Settings young = plain;
    young.youngEvaluations = 2;
    CpuEffect a;
    CpuEffect b;
    ASSERT_TRUE(a.render(young, still.at(0)).ok());
    ASSERT_TRUE(b.render(plain, still.at(0)).ok());
    Image reference;
    ASSERT_TRUE(convergedReference(plain, still.at(0), 64, reference).ok());
    const double errYoung = meanAbsDiff(a.result().rawAo, reference);
    const double errPlain = meanAbsDiff(b.result().rawAo, reference);
    EXPECT_LT(errYoung, 0.85 * errPlain) << "estimator " << static_cast<int>(e) << ": " << errYoung << " against "
                                         << errPlain;
  }
}

// Under motion only some tiles are young: those pixels whose reprojected history is short (a
// disocclusion behind the rolling ball, the edge a pan reveals). Every other tile keeps the AO
// pass's result exactly, and the taps added are two evaluations of each changed tile at least.
TEST(YoungTaps, UnderMotionOnlyTheTilesWithAShortHistoryTakeThem) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  Settings young;
  young.youngEvaluations = 2;
  young.temporalFilter = TemporalFilter::Accumulate;
  Settings plain = young;
  plain.youngEvaluations = 0;
  CpuEffect a;
  CpuEffect b;
  bool sawSome = false;
  for (int f = 0; f < 8; ++f) {
    source.render(f, kW, kH, gb);
    ASSERT_TRUE(a.render(young, gb.inputs(false)).ok());
    ASSERT_TRUE(b.render(plain, gb.inputs(false)).ok());
    const CpuFrameResult& ra = a.result();
    const CpuFrameResult& rb = b.result();
    const std::vector<bool> changed = changedTiles(ra.rawAo, rb.rawAo);
    const int count = static_cast<int>(std::count(changed.begin(), changed.end(), true));
    const double added = (ra.tapsPerPixel - rb.tapsPerPixel) * kW * kH;
    if (f < 2) {
      EXPECT_DOUBLE_EQ(ra.tapsPerPixel, 3.0 * rb.tapsPerPixel) << "frame " << f;
      continue;
    }
    EXPECT_LT(ra.tapsPerPixel, 3.0 * rb.tapsPerPixel) << "frame " << f;
    EXPECT_GE(added, 0.0) << "frame " << f;
    // A changed tile took 2 x its taps more; a young tile of open floor may not change.
    double changedTaps = 0.0;
    const int tilesX = (kW + kTile - 1) / kTile;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        if (changed[static_cast<std::size_t>((y / kTile) * tilesX + x / kTile)] && gb.depth[y * kW + x] != 1.0f) {
          changedTaps += 2.0 * plain.tapCount;
        }
      }
    }
    EXPECT_GE(added + 1e-6, changedTaps) << "frame " << f;
    sawSome = sawSome || (count > 0 && count < static_cast<int>(changed.size()) / 2);
  }
  EXPECT_TRUE(sawSome) << "the rolling ball leaves some tiles young, and most not";
}

// The CPU's scratch images for the further evaluations are held while the setting is on, and
// given back when it goes off.
TEST(YoungTaps, TheirScratchImagesAreHeldOnlyWhileTheSettingIsOn) {
  StillFrames still;
  Settings young;
  young.youngEvaluations = 1;
  const Settings plain;
  CpuEffect e;
  ASSERT_TRUE(e.render(plain, still.at(0)).ok());
  const std::uint64_t without = e.memoryBytes();
  ASSERT_TRUE(e.render(young, still.at(1)).ok());
  EXPECT_GE(e.memoryBytes(), without + 4u * kW * kH * sizeof(float)) << "four images of the frame";
  ASSERT_TRUE(e.render(plain, still.at(2)).ok());
  EXPECT_EQ(e.memoryBytes(), without);
}

// Off without temporal filtering: nothing says how long a history is.
TEST(YoungTaps, DoNothingWithoutTemporalFiltering) {
  StillFrames still;
  Settings young;
  young.temporal = false;
  young.youngEvaluations = 3;
  Settings plain = young;
  plain.youngEvaluations = 0;
  CpuEffect a;
  CpuEffect b;
  ASSERT_TRUE(a.render(young, still.at(0)).ok());
  ASSERT_TRUE(b.render(plain, still.at(0)).ok());
  EXPECT_DOUBLE_EQ(a.result().tapsPerPixel, b.result().tapsPerPixel);
  EXPECT_EQ(meanAbsDiff(a.result().ao, b.result().ao), 0.0);
}

}  // namespace
