// Properties of the whole CPU pipeline on small frames (160x90).
#include <gtest/gtest.h>

#include <functional>

#include "test_util.h"

namespace {

using namespace tsao;

constexpr int kW = 160;
constexpr int kH = 90;

struct FrameView {
  int frame;
  const harness::GBuffer& gb;
  const CpuFrameResult& result;
  const Image& reference;
};

// Renders `frames` frames of `scene` through a CpuEffect; calls `visit` after each.
void runScene(const harness::Scene& scene, const Settings& settings, int frames,
              const std::function<void(const FrameView&)>& visit, bool withReference = true) {
  harness::GBufferSource source(scene, harness::DepthConvention::Standard);
  CpuEffect effect;
  harness::GBuffer gb;
  Image reference;
  for (int f = 0; f < frames; ++f) {
    source.render(f, kW, kH, gb);
    CpuFrameInputs in = gb.inputs(false);
    Status st = effect.render(settings, in);
    ASSERT_TRUE(st.ok()) << st.message();
    if (withReference) {
      ASSERT_TRUE(convergedReference(settings, in, 256, reference).ok());
    }
    visit(FrameView{f, gb, effect.result(), reference});
  }
}

TEST(Pipeline, StaticErrorFallsAndHalvesTheRawErrorBy16Frames) {
  std::vector<double> out;
  std::vector<double> raw;
  runScene(test::cornerScene(), tsao::test::saoSettings(), 17, [&](const FrameView& v) {
    auto e = test::frameErrors(v.result, v.reference, v.gb);
    out.push_back(e.output);
    raw.push_back(e.raw);
  });
  double meanRaw = 0;
  for (double r : raw) {
    meanRaw += r / static_cast<double>(raw.size());
  }
  // Effect sizes, measured on the corner at commit time: 0.0281 at frame 0, 0.0236 at frame 4
  // (16% lower), 0.0236 at frame 16. The claim is a fall of at least 10% by frame 4 that holds
  // (within 2%) through frame 16, and half the raw error.
  EXPECT_LT(out[4], 0.9 * out[0]) << "frame 0 " << out[0] << " frame 4 " << out[4];
  EXPECT_LT(out[16], 1.02 * out[4]) << "frame 4 " << out[4] << " frame 16 " << out[16];
  EXPECT_LE(out[16], 0.5 * meanRaw) << "output " << out[16] << " raw " << meanRaw;
}

TEST(Pipeline, ResetDiscardsHistory) {
  harness::Scene scene = test::cornerScene();
  harness::GBufferSource source(scene, harness::DepthConvention::Standard);
  harness::GBuffer gb;
  CpuEffect effect;
  for (int f = 0; f < 10; ++f) {
    source.render(f, kW, kH, gb);
    ASSERT_TRUE(effect.render(Settings{}, gb.inputs(false)).ok());
    EXPECT_EQ(effect.result().historyUsed, f > 0);
  }
  source.render(10, kW, kH, gb);
  CpuFrameInputs in = gb.inputs(false);
  in.camera.resetHistory = true;
  ASSERT_TRUE(effect.render(Settings{}, in).ok());
  EXPECT_FALSE(effect.result().historyUsed);
  for (float s : effect.result().similarity.pixels) {
    ASSERT_EQ(s, 0.0f);
  }
  CpuEffect fresh;
  ASSERT_TRUE(fresh.render(Settings{}, in).ok());
  EXPECT_EQ(effect.result().ao.pixels, fresh.result().ao.pixels);
}

TEST(Pipeline, ResizeResetsHistory) {
  harness::Scene scene = test::cornerScene();
  harness::GBufferSource source(scene, harness::DepthConvention::Standard);
  harness::GBuffer gb;
  CpuEffect effect;
  source.render(0, kW, kH, gb);
  ASSERT_TRUE(effect.render(Settings{}, gb.inputs(false)).ok());
  source.render(1, kW / 2, kH / 2, gb);
  ASSERT_TRUE(effect.render(Settings{}, gb.inputs(false)).ok());
  EXPECT_FALSE(effect.result().historyUsed);
  EXPECT_EQ(effect.result().ao.width, kW / 2);
}

TEST(Pipeline, DisocclusionIsNotFilledWithStaleHistory) {
  Settings settings;
  std::vector<std::uint8_t> covered;
  Image before;
  Image after;
  Image afterSimilarity;
  runScene(
      harness::disocclusionScene(), settings, 11,
      [&](const FrameView& v) {
        if (v.frame == 9) {
          covered = v.gb.moving;
          before = v.result.ao;
        }
        if (v.frame == 10) {
          after = v.result.ao;
          afterSimilarity = v.result.similarity;
        }
      },
      false);
  // What the frame looks like with no history at all.
  harness::GBufferSource source(harness::disocclusionScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  source.render(10, kW, kH, gb);
  CpuFrameInputs in = gb.inputs(false);
  in.camera.resetHistory = true;
  CpuEffect fresh;
  ASSERT_TRUE(fresh.render(settings, in).ok());
  const Image& clean = fresh.result().ao;

  double staleDistance = 0;
  double outDistance = 0;
  double similarity = 0;
  int count = 0;
  for (int y = 2; y < kH - 2; ++y) {
    for (int x = 2; x < kW - 2; ++x) {
      // Interior of the crate's old footprint (the blur reaches 8 pixels).
      bool inside = true;
      for (int dy = -8; dy <= 8 && inside; dy += 8) {
        for (int dx = -8; dx <= 8 && inside; dx += 8) {
          int sx = std::clamp(x + dx, 0, kW - 1);
          int sy = std::clamp(y + dy, 0, kH - 1);
          inside = covered[static_cast<std::size_t>(sy * kW + sx)] != 0;
        }
      }
      if (!inside) {
        continue;
      }
      staleDistance += std::abs(before.at(x, y) - clean.at(x, y));
      outDistance += std::abs(after.at(x, y) - clean.at(x, y));
      similarity += afterSimilarity.at(x, y);
      ++count;
    }
  }
  ASSERT_GT(count, 50) << "the crate must cover a region of the frame";
  // Tolerance: the disoccluded output may move at most 10% of the way toward the stale value,
  // and the history weight there stays under 0.05 (0.9 for a still pixel).
  EXPECT_LT(similarity / count, 0.05);
  EXPECT_LT(outDistance, 0.1 * staleDistance) << "stale " << staleDistance / count << " out " << outDistance / count;
}

// RMSE against the converged reference over pixels where the reference changed by more than
// 0.05 within the last 8 frames and that are not on the moving object: where it just passed.
double trailError(const Settings& settings) {
  std::vector<Image> refs;
  double sum = 0;
  int frames = 0;
  runScene(harness::rollingBallScene(), settings, 40, [&](const FrameView& v) {
    refs.push_back(v.reference);
    if (v.frame < 16) {
      return;
    }
    const auto mask = harness::trailMask(refs, v.gb.moving, harness::geometryMask(v.gb.depth, 1.0f));
    sum += harness::rmse(v.result.ao, v.reference, mask);
    ++frames;
  });
  return sum / frames;
}

TEST(Pipeline, DangerousSamplesTermLowersErrorWhereTheObjectPassed) {
  Settings on;
  Settings off;
  off.samplesTerm = false;
  const double withTerm = trailError(on);
  const double without = trailError(off);
  // Measured at commit time: 0.057 with the term against 0.092 without (38% lower); the claim
  // is at least 25% lower, which noise between the two runs of the same frames cannot give.
  EXPECT_LT(withTerm, 0.75 * without) << "with " << withTerm << " without " << without;
}

TEST(Pipeline, TapsPerPixelIsCountedNotCopied) {
  Settings s = tsao::test::saoSettings();
  s.tapCount = 9;
  s.spiralTurns = 7;
  runScene(
      test::cornerScene(), s, 1,
      [&](const FrameView& v) {
        std::size_t geometry = 0;
        for (float d : v.gb.depth) {
          geometry += d != 1.0f ? 1 : 0;
        }
        // Background pixels take no taps.
        EXPECT_NEAR(v.result.tapsPerPixel, 9.0 * static_cast<double>(geometry) / (kW * kH), 1e-9);
      },
      false);
}

}  // namespace

namespace {

// What the CPU effect holds grows with the frame: at least its 17 full-size float images (the
// result's nine, four intermediates, four of history) and the CSZ chain (1.33x), about 73
// bytes a pixel; and about 4x for 4x the pixels.
TEST(Pipeline, ReportsTheMemoryItHolds) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  CpuEffect effect;
  EXPECT_EQ(effect.memoryBytes(), 0u);
  std::uint64_t bytes[2] = {};
  const int sizes[2][2] = {{kW, kH}, {2 * kW, 2 * kH}};
  for (int i = 0; i < 2; ++i) {
    harness::GBuffer gb;
    source.render(0, sizes[i][0], sizes[i][1], gb);
    ASSERT_TRUE(effect.render(Settings{}, gb.inputs(false)).ok());
    bytes[i] = effect.memoryBytes();
  }
  EXPECT_GE(bytes[0], static_cast<std::uint64_t>(kW * kH) * 17u * 4u);
  EXPECT_NEAR(static_cast<double>(bytes[1]) / static_cast<double>(bytes[0]), 4.0, 0.2);
}

}  // namespace
