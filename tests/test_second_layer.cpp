// The second depth layer (CpuFrameInputs::secondDepth; docs/ALGORITHM.md, "8. Second depth
// layer") on the CPU backend: without a use of it, or with a layer on the first, the one-layer
// output bit for bit; its taps only ever add occlusion, and do add it where surfaces hide
// behind others; the bitmask's thickness from it grows with the layer's depth; the harness's
// layer lies behind the first; bad layers are refused by name. (Vulkan parity: test_vulkan.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "harness/scene/gbuffer.h"
#include "harness/scene/lab_scenes.h"
#include "harness/scene/scene.h"
#include "test_util.h"
#include "tsao/cpu.h"

namespace {

using namespace tsao;

constexpr int kW = 160;
constexpr int kH = 90;
constexpr float kSeparation = 0.02f;

Settings withEstimator(Estimator e) {
  Settings s = tsao::test::saoSettings();
  s.estimator = e;
  return s;
}

// The converged reference (no per-pixel pattern, no history) of `s` on `in`.
Image reference(const Settings& s, const CpuFrameInputs& in) {
  Image out;
  const Status st = convergedReference(s, in, 64, out);
  EXPECT_TRUE(st.ok()) << st.message();
  return out;
}

// The layer's settings do nothing without a layer, and a layer lying on the first surface adds
// no tap that occludes more: the output is the one-layer output exactly, over frames.
TEST(SecondLayer, WithoutALayerOrWithOneOnTheFirstTheOutputIsTheOneLayerOutput) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  for (Estimator e : {Estimator::Sao, Estimator::Gtao, Estimator::Bitmask}) {
    Settings plain = withEstimator(e);
    Settings layered = plain;
    layered.layerTaps = true;
    CpuEffect a;
    CpuEffect b;
    CpuEffect c;
    for (int f = 0; f < 3; ++f) {
      source.render(f + 20, kW, kH, gb);
      CpuFrameInputs in = gb.inputs(false);
      ASSERT_TRUE(a.render(plain, in).ok());
      ASSERT_TRUE(b.render(layered, in).ok());  // no layer given
      in.secondDepth = {gb.depth.data(), kW, kH, 0};
      ASSERT_TRUE(c.render(layered, in).ok());  // the layer on the first
      EXPECT_EQ(a.result().ao.pixels, b.result().ao.pixels) << "estimator " << static_cast<int>(e);
      EXPECT_EQ(a.result().ao.pixels, c.result().ao.pixels) << "estimator " << static_cast<int>(e);
    }
  }
}

// Each tap that also reads the surface behind keeps whichever occludes more: per pixel the
// layer's reference is never brighter than the one-layer reference, for every estimator, and it
// is darker on a share of the pixels of a scene with occluders in front of others (the thin
// scene's rails and posts before a wall).
TEST(SecondLayer, ItsTapsOnlyAddOcclusionAndAddSomeBehindOccluders) {
  harness::GBufferSource source(harness::thinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  source.render(0, kW, kH, gb, 0, kSeparation);
  ASSERT_EQ(gb.secondDepth.size(), gb.depth.size());
  for (Estimator e : {Estimator::Sao, Estimator::Gtao, Estimator::Bitmask}) {
    Settings plain = withEstimator(e);
    Settings layered = plain;
    layered.layerTaps = true;
    const Image one = reference(plain, gb.inputs(true, true, 0, false));
    const Image two = reference(layered, gb.inputs(true, true, 0, true));
    int darker = 0;
    int brighter = 0;
    for (std::size_t i = 0; i < one.pixels.size(); ++i) {
      darker += two.pixels[i] < one.pixels[i] - 1e-3f ? 1 : 0;
      brighter += two.pixels[i] > one.pixels[i] + 1e-5f ? 1 : 0;
    }
    EXPECT_EQ(brighter, 0) << "estimator " << static_cast<int>(e);
    EXPECT_GT(darker, static_cast<int>(one.pixels.size() / 200)) << "estimator " << static_cast<int>(e);
  }
}

// The bitmask's per-sample thickness from the layer: a layer farther behind the first gives
// thicker occluders and so never a brighter pixel; a layer of background leaves the constant
// thickness (the one-layer output).
TEST(SecondLayer, TheBitmasksThicknessGrowsWithTheLayersDepth) {
  harness::GBufferSource source(harness::thinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  source.render(0, kW, kH, gb);
  Settings s = withEstimator(Estimator::Bitmask);
  s.layerThickness = true;
  const CpuFrameInputs in = gb.inputs(true);
  const FrameCamera& cam = gb.camera;
  // Hardware depth of camera distance z under this projection (standard Z).
  auto depthAt = [&](float z) {
    const double d = (-static_cast<double>(cam.projection[2][2]) * z + cam.projection[3][2]) / z;
    return static_cast<float>(std::clamp(d, 0.0, 1.0));
  };
  auto layerBehind = [&](float metres) {
    std::vector<float> layer(gb.depth.size());
    for (std::size_t i = 0; i < layer.size(); ++i) {
      layer[i] = gb.viewDepth[i] > 0.0f ? depthAt(gb.viewDepth[i] + metres) : 1.0f;
    }
    return layer;
  };
  const std::vector<float> nearLayer = layerBehind(0.05f);
  const std::vector<float> farLayer = layerBehind(2.0f);
  const std::vector<float> none(gb.depth.size(), 1.0f);
  CpuFrameInputs a = in;
  a.secondDepth = {nearLayer.data(), kW, kH, 0};
  CpuFrameInputs b = in;
  b.secondDepth = {farLayer.data(), kW, kH, 0};
  CpuFrameInputs c = in;
  c.secondDepth = {none.data(), kW, kH, 0};
  const Image thin = reference(s, a);
  const Image thick = reference(s, b);
  const Image constant = reference(s, c);
  const Image plain = reference(withEstimator(Estimator::Bitmask), in);
  int brighter = 0;
  int darker = 0;
  for (std::size_t i = 0; i < thin.pixels.size(); ++i) {
    brighter += thick.pixels[i] > thin.pixels[i] + 1e-4f ? 1 : 0;
    darker += thick.pixels[i] < thin.pixels[i] - 1e-3f ? 1 : 0;
  }
  EXPECT_EQ(brighter, 0);
  EXPECT_GT(darker, static_cast<int>(thin.pixels.size() / 100));
  EXPECT_EQ(constant.pixels, plain.pixels) << "background behind: the constant thickness";
}

// The harness's layer: behind the first surface by at least the separation, or the far value.
TEST(SecondLayer, TheHarnessLayerLiesBehindTheFirst) {
  harness::GBufferSource source(harness::thinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  source.render(0, kW, kH, gb, 4, kSeparation);
  ASSERT_EQ(gb.band.secondDepth.size(), gb.band.depth.size());
  int behind = 0;
  for (std::size_t i = 0; i < gb.depth.size(); ++i) {
    ASSERT_GE(gb.secondDepth[i], gb.depth[i]) << "pixel " << i;
    behind += gb.secondDepth[i] < 1.0f && gb.secondDepth[i] > gb.depth[i] ? 1 : 0;
  }
  EXPECT_GT(behind, static_cast<int>(gb.depth.size() / 10)) << "most surfaces have something behind them";
}

// A layer of another size, a NaN, or a texel in front of the first: one error naming the layer,
// and nothing rendered.
TEST(SecondLayer, BadLayersAreRefusedByName) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  source.render(10, kW, kH, gb);
  Settings s;
  s.layerTaps = true;
  std::vector<float> layer = gb.depth;
  CpuFrameInputs in = gb.inputs(false);
  in.secondDepth = {layer.data(), kW - 1, kH, kW};
  CpuEffect e;
  Status st = e.render(s, in);
  EXPECT_EQ(st.code(), ErrorCode::InvalidInput);
  EXPECT_NE(st.message().find("second depth layer image is 159x90"), std::string::npos) << st.message();
  in.secondDepth = {layer.data(), kW, kH, 0};
  layer[5 * kW + 7] = std::nanf("");
  st = e.render(s, in);
  EXPECT_NE(st.message().find("second depth layer image: pixel (7, 5)"), std::string::npos) << st.message();
  layer[5 * kW + 7] = gb.depth[5 * kW + 7];
  std::size_t i = 0;
  while (gb.depth[i] >= 1.0f) {
    ++i;
  }
  layer[i] = gb.depth[i] * 0.5f;  // nearer than the first
  st = e.render(s, in);
  EXPECT_EQ(st.code(), ErrorCode::InvalidInput);
  EXPECT_NE(st.message().find("in front of the depth image's"), std::string::npos) << st.message();
  EXPECT_EQ(e.result().ao.width, 0) << "nothing rendered";
  Image ref;
  EXPECT_FALSE(convergedReference(s, in, 32, ref).ok());
}

}  // namespace
