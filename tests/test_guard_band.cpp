// The guard band (tsao.h, OutputRect) on the CPU backend: the projections that relate the inputs
// to the output, an output rect as large as the inputs giving the band-less output bit for bit,
// the band's taps reading what a larger frame holds, the history starting over when the rect
// moves, and bad rects refused by name. (Vulkan parity with a band: test_vulkan.cpp.)
#include <gtest/gtest.h>

#include <cmath>

#include <fmt/format.h>

#include "core/frame_constants.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/lab_scenes.h"
#include "harness/scene/scene.h"
#include "tsao/cpu.h"

namespace {

using namespace tsao;

constexpr int kW = 160;
constexpr int kH = 90;

// The big frame of a banded G-buffer as band-less inputs: what a renderer of the wider view hands
// an effect that knows nothing of the band.
CpuFrameInputs wholeInputs(const harness::GBuffer& gb) {
  CpuFrameInputs in = gb.inputs(true);
  in.output = {};
  return in;
}

double maxDiffInRect(const Image& small, const Image& big, const OutputRect& r) {
  double m = 0;
  for (int y = 0; y < small.height; ++y) {
    for (int x = 0; x < small.width; ++x) {
      m = std::max(m, static_cast<double>(std::abs(small.at(x, y) - big.at(x + r.x, y + r.y))));
    }
  }
  return m;
}

// A view-space point lands on the same output pixel through the output's projection as through
// the inputs' projection less the rect's origin; and the two conversions undo each other.
TEST(GuardBand, TheInputsProjectionShowsTheOutputInTheRect) {
  const glm::mat4 out = harness::makeProjection(60.0f, 16.0f / 9.0f, 0.1f, 100.0f, harness::DepthConvention::Standard);
  const OutputRect rect{13, 5, 160, 90};  // an odd, lopsided band
  const int iw = 160 + 13 + 22;
  const int ih = 90 + 5 + 8;
  const glm::mat4 in = inputProjection(out, rect, iw, ih);
  auto pixel = [](const glm::mat4& p, glm::vec3 v, int w, int h) {
    const glm::vec4 c = p * glm::vec4(v, 1.0f);
    return glm::vec2((c.x / c.w * 0.5f + 0.5f) * static_cast<float>(w),
                     (c.y / c.w * 0.5f + 0.5f) * static_cast<float>(h));
  };
  for (glm::vec3 v : {glm::vec3(0.3f, -0.2f, -2.0f), glm::vec3(-4.0f, 1.5f, -7.0f), glm::vec3(2.0f, 2.0f, -3.0f)}) {
    const glm::vec2 a = pixel(out, v, 160, 90);
    const glm::vec2 b = pixel(in, v, iw, ih) - glm::vec2(13.0f, 5.0f);
    EXPECT_NEAR(a.x, b.x, 1e-3f);
    EXPECT_NEAR(a.y, b.y, 1e-3f);
  }
  const glm::mat4 back = outputProjection(in, rect, iw, ih);
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      EXPECT_NEAR(back[c][r], out[c][r], 1e-5f);
    }
  }
  // Depth is untouched: the band widens x and y only.
  EXPECT_EQ(in[2][2], out[2][2]);
  EXPECT_EQ(in[3][2], out[3][2]);
}

// A rect that is the whole input is no band: every image of every frame equals the default's.
TEST(GuardBand, ARectAsLargeAsTheInputsGivesTheBandlessOutputBitForBit) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  for (Resolution res : {Resolution::Full, Resolution::Half}) {
    Settings s;
    s.resolution = res;
    CpuEffect plain;
    CpuEffect whole;
    for (int f = 0; f < 4; ++f) {
      source.render(f, kW, kH, gb);
      CpuFrameInputs in = gb.inputs(false);
      ASSERT_TRUE(plain.render(s, in).ok());
      in.output = OutputRect{0, 0, kW, kH};
      ASSERT_TRUE(whole.render(s, in).ok());
      EXPECT_EQ(plain.result().ao.pixels, whole.result().ao.pixels) << "frame " << f;
      EXPECT_EQ(plain.result().rawAo.pixels, whole.result().rawAo.pixels) << "frame " << f;
    }
  }
}

// The converged reference (no per-pixel pattern) of a banded frame is the larger frame's, cut to
// the rect: the band's taps read what the wider view holds, where without the band they are
// clamped to the output's edge. Equal within float rounding (measured: 1e-6 SAO, 5e-5 GTAO; the two projections differ
// in their last bits), for SAO and GTAO, at an even and an odd band.
TEST(GuardBand, TheReferenceWithABandIsTheLargerFramesCutToTheRect) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  for (int band : {16, 7}) {
    source.render(40, kW, kH, gb, band);
    ASSERT_EQ(gb.band.width, kW + 2 * band);
    for (Estimator e : {Estimator::Sao, Estimator::Gtao}) {
      Settings s;
      s.estimator = e;
      Image banded;
      Image big;
      Image plain;
      ASSERT_TRUE(convergedReference(s, gb.inputs(true), 64, banded).ok());
      ASSERT_TRUE(convergedReference(s, wholeInputs(gb), 64, big).ok());
      CpuFrameInputs noBand = gb.inputs(true);
      noBand.camera = gb.camera;
      noBand.output = {};
      noBand.depth = {gb.depth.data(), kW, kH, 0};
      noBand.motion = {gb.motion.data(), kW, kH, 0};
      noBand.movingMask = {gb.moving.data(), kW, kH, 0};
      noBand.normals = {gb.normals.data(), kW, kH, 0};
      ASSERT_TRUE(convergedReference(s, noBand, 64, plain).ok());
      ASSERT_EQ(banded.width, kW);
      ASSERT_EQ(big.width, kW + 2 * band);
      const std::string what = fmt::format("band {} estimator {}", band, static_cast<int>(e));
      EXPECT_LT(maxDiffInRect(banded, big, gb.band.rect), 5e-4) << what;
      // And the band matters: without it the edges differ from the wider view's.
      EXPECT_GT(maxDiffInRect(plain, big, gb.band.rect), 0.02) << what;
    }
  }
}

// The moving bit of the band's pixels comes from their motion, scaled from the inputs' UV to the
// output's: the rect's moving pixels are the larger frame's (the mask not given).
TEST(GuardBand, TheMovingBitFromMotionIsTheLargerFramesInTheRect) {
  harness::GBufferSource source(harness::rollingBallScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  source.render(10, kW, kH, gb, 9);
  Settings s;
  CpuEffect banded;
  CpuEffect big;
  ASSERT_TRUE(banded.render(s, gb.inputs(false, false)).ok());
  CpuFrameInputs whole = wholeInputs(gb);
  whole.movingMask = {};
  whole.normals = {};
  ASSERT_TRUE(big.render(s, whole).ok());
  int moving = 0;
  int mismatched = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const float a = banded.result().moving.at(x, y);
      moving += a != 0.0f ? 1 : 0;
      mismatched += a != big.result().moving.at(x + 9, y + 9) ? 1 : 0;
    }
  }
  EXPECT_GT(moving, 50) << "the ball is in view and moving";
  EXPECT_LE(mismatched, 2) << "at most a pixel on the threshold flips with rounding";
}

// The output, the history and the debug images have the rect's size; moving the rect starts
// the history over, as a new size does.
TEST(GuardBand, TheOutputHasTheRectsSizeAndMovingTheRectStartsOver) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  CpuEffect effect;
  Settings s;
  for (int f = 0; f < 3; ++f) {
    source.render(f + 10, kW, kH, gb, 8);
    CpuFrameInputs in = gb.inputs(false);
    in.camera.frameIndex = static_cast<std::uint64_t>(f);
    in.camera.resetHistory = f == 0;
    if (f == 2) {
      in.output.x += 1;  // same size, another place
    }
    ASSERT_TRUE(effect.render(s, in).ok());
    EXPECT_EQ(effect.result().ao.width, kW);
    EXPECT_EQ(effect.result().ao.height, kH);
    EXPECT_EQ(effect.result().rawAo.width, kW);
    EXPECT_EQ(effect.result().historyUsed, f == 1) << "frame " << f;
  }
}

// A rect outside the inputs, of no size, or at a negative origin: one error naming the rect and
// the inputs' size, and nothing changes.
TEST(GuardBand, BadRectsAreRefusedByName) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  source.render(0, kW, kH, gb);
  const OutputRect bad[] = {{0, 0, kW + 1, kH}, {1, 0, kW, kH}, {-1, 0, 10, 10}, {0, 0, 0, 10}, {0, 5, 10, kH}};
  for (const OutputRect& r : bad) {
    CpuEffect effect;
    CpuFrameInputs in = gb.inputs(false);
    in.output = r;
    const Status st = effect.render(Settings{}, in);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.code(), ErrorCode::InvalidInput);
    EXPECT_NE(st.message().find("output rect"), std::string::npos) << st.message();
    EXPECT_NE(st.message().find(fmt::format("{}x{} inputs", kW, kH)), std::string::npos) << st.message();
    EXPECT_EQ(effect.result().ao.width, 0) << "a refused frame leaves no output";
    Image ref;
    EXPECT_FALSE(convergedReference(Settings{}, in, 32, ref).ok());
  }
}

}  // namespace
