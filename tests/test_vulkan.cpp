// The Vulkan backend on lavapipe (or any device), with the Khronos validation layer and
// synchronization validation: any validation message fails the test. Without a Vulkan device
// the tests fail and say how to install lavapipe; they never skip.
//
// Parity: the Vulkan backend gives the CPU backend's images, pass by pass, for every estimator,
// filter, sequence, blur path and resolution (its behaviour as a context: test_vulkan_context.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "shared/dispatch.h"
#include "test_util.h"
#include "vulkan_fixture.h"

namespace {

using namespace tsao;
using harness::VulkanFrameResult;
using namespace tsao::test;

// Tolerances, and why (measured on lavapipe: raw max 4.9e-4, output max 2.2e-3 by frame 9,
// terms max 1.8e-3):
//  - CSZ is computed with the same float operations (GPUs may fuse multiply-adds): its
//    distance matches the ray's within 1e-4 relative, and the moving bit exactly.
//  - Raw AO is stored as RGBA16F, whose step near 1 is 4.9e-4; the per-pixel math is the same
//    code on both sides, so every pixel must agree within 1e-3.
//  - The output accumulates the R16G16F history and the R16F blur intermediate over frames:
//    every pixel within 5e-3 over 10 frames.
//  - The similarity terms are stored as RGBA16F: every pixel within 5e-3.
TEST_F(Vulkan, MatchesTheCpuBackendPassByPassOverFramesWithMovingObjects) {
  harness::Scene scene = harness::builtinScene();
  harness::GBufferSource source(scene, harness::DepthConvention::Standard);
  harness::GBuffer gb;
  CpuEffect cpu;
  Settings settings = tsao::test::saoSettings();
  VulkanFrameResult gpu;
  double cpuTaps = 0;
  for (int f = 0; f < 10; ++f) {
    source.render(f, kW, kH, gb);
    ASSERT_TRUE(cpu.render(settings, gb.inputs(false)).ok());
    Status st = effect->render(settings, gb, false, true, gpu);
    ASSERT_TRUE(st.ok()) << st.message();
    const CpuFrameResult& c = cpu.result();
    SCOPED_TRACE("frame " + std::to_string(f));

    int signMismatch = 0;
    double maxRel = 0;
    for (std::size_t i = 0; i < gpu.csz.pixels.size(); ++i) {
      // Reference CSZ: the CPU's mip level 0 is not exposed, so rebuild it from the mask and depth.
      float g = gpu.csz.pixels[i];
      bool movingCpu = c.moving.pixels[i] != 0.0f;
      signMismatch += (g < 0.0f) != movingCpu ? 1 : 0;
      if (gb.depth[i] != 1.0f) {
        maxRel = std::max(maxRel, static_cast<double>(std::abs(std::abs(g) - gb.viewDepth[i]) / gb.viewDepth[i]));
      }
    }
    EXPECT_EQ(signMismatch, 0);
    EXPECT_LT(maxRel, 1e-4) << "CSZ against the ray distance";

    Diff raw = diff(gpu.rawAo, c.rawAo);
    EXPECT_LT(raw.max, 1e-3);
    EXPECT_EQ(diff(gpu.movingTaps, c.movingTaps).max, 0.0) << "moving taps are counted alike";
    EXPECT_LT(diff(gpu.mipLevel, c.mipLevel).max, 1e-3) << "the taps read the same mip levels";
    Diff out = diff(gpu.ao, c.ao);
    EXPECT_LT(out.max, 5e-3);
    for (auto [g, cc] : {std::pair{&gpu.depthSimilarity, &c.depthSimilarity},
                         {&gpu.velocitySimilarity, &c.velocitySimilarity},
                         {&gpu.samplesSimilarity, &c.samplesSimilarity},
                         {&gpu.similarity, &c.similarity}}) {
      Diff t = diff(*g, *cc);
      EXPECT_LT(t.max, 5e-3);
    }
    if (f > 0 && gpu.haveTimes && gpu.times.frameIndex == static_cast<std::uint64_t>(f - 1)) {
      EXPECT_DOUBLE_EQ(gpu.times.tapsPerPixel, cpuTaps) << "the GPU counts the taps the CPU takes";
    }
    cpuTaps = c.tapsPerPixel;
  }
}

TEST_F(Vulkan, ParityHoldsForOtherSettingsAndInputs) {
  harness::Scene scene = harness::builtinScene();
  harness::GBufferSource source(scene, harness::DepthConvention::ReversedInfinite);
  harness::GBuffer gb;
  Settings s = tsao::test::saoSettings();
  s.tapCount = 11;
  s.spiralTurns = 7;
  s.movingBitMips = MovingBitMips::Or;
  s.combine = SimilarityCombine::Printed;
  s.blur = false;
  CpuEffect cpu;
  VulkanFrameResult gpu;
  for (int f = 0; f < 4; ++f) {
    source.render(f, kW, kH, gb);
    ASSERT_TRUE(cpu.render(s, gb.inputs(true, false)).ok());
    Status st = effect->render(s, gb, true, false, gpu);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_LT(diff(gpu.rawAo, cpu.result().rawAo).max, 1e-3) << "frame " << f;
    EXPECT_LT(diff(gpu.ao, cpu.result().ao).max, 5e-3) << "frame " << f;
  }
}

// The history choices (moving taps in range, the samples term's disocclusion, the history's
// frame count, the Catmull-Rom fetch) agree on both backends over frames where a ball rolls
// past a wall.
TEST_F(Vulkan, ParityHoldsForTheHistoryChoices) {
  harness::GBufferSource source(harness::rollingBallScene(), harness::DepthConvention::Standard);
  Settings s;
  s.movingSamplesInRange = true;
  s.samplesHistoryDisocclusion = true;
  s.historyConfidence = true;
  s.cubicHistory = true;
  renderBoth(source, s, 12, [](int f, const VulkanFrameResult& gpu, const CpuFrameResult& cpu) {
    EXPECT_LT(diff(gpu.ao, cpu.ao).max, 5e-3) << "frame " << f;
    EXPECT_LT(diff(gpu.similarity, cpu.similarity).max, 5e-3) << "frame " << f;
  });
}

// The accumulating filter (its own temporal dispatch on Vulkan) agrees with the CPU over the
// hall's moving view (the view-change cap) and over frames where a ball rolls past a wall: the output, the history
// weight and the footprint and clamp terms, with either clamp window, the Catmull-Rom fetch or not, the fused blur or
// the two-pass one (both read each pixel's history length for the blur's strength). Same tolerances as the article's
// filter: its history is RGBA16F too.
TEST_F(Vulkan, ParityHoldsForTheAccumulatingFilter) {
  harness::GBufferSource ball(harness::rollingBallScene(), harness::DepthConvention::Standard);
  harness::GBufferSource hall(harness::builtinScene(), harness::DepthConvention::Standard);  // a moving view
  for (auto [radius, cubic, fused] : {std::tuple{1, true, true}, std::tuple{2, false, false}}) {
    harness::GBufferSource& source = radius == 1 ? hall : ball;
    Settings s = tsao::test::saoSettings();
    s.temporalFilter = TemporalFilter::Accumulate;
    s.historyClampRadius = radius;
    s.cubicHistory = cubic;
    s.blurHistoryScale = 1.0f;
    s.blurMinStrength = 0.1f;
    s.viewChangeScale = radius == 1 ? 8.0f : 0.0f;
    s.historyFrames = 11;
    const std::string what = fmt::format("window {} cubic {} fused {}", radius, cubic, fused);
    double historyWeight = 0.0;
    renderBoth(
        source, s, 12,
        [&](int f, const VulkanFrameResult& gpu, const CpuFrameResult& cpu) {
          EXPECT_LT(diff(gpu.ao, cpu.ao).max, 5e-3) << what << " frame " << f;
          EXPECT_LT(diff(gpu.depthSimilarity, cpu.depthSimilarity).max, 5e-3) << what << " frame " << f;
          // The clamp's term and the weight after it are step-like where the history meets the
          // box's edge, and the GPU's box comes from the RGBA16F raw AO (the CPU's from floats):
          // a few pixels flip. The output above is every pixel within 5e-3 all the same.
          for (auto [g, c] :
               {std::pair{&gpu.similarity, &cpu.similarity}, {&gpu.velocitySimilarity, &cpu.velocitySimilarity}}) {
            const Diff d = diff(*g, *c, 0.99);  // measured: 99% within 1.2e-3, mean under 4.3e-4
            EXPECT_LT(d.quantile, 5e-3) << what << " frame " << f;
            EXPECT_LT(d.mean, 1e-3) << what << " frame " << f;
          }
          historyWeight = std::max(historyWeight, static_cast<double>(*std::max_element(cpu.similarity.pixels.begin(),
                                                                                        cpu.similarity.pixels.end())));
        },
        fused);
    // The still view's history grows to its 11 frames (weight 10/11) and no further; the hall's
    // dolly keeps it shorter (the view-change cap), but it is used.
    EXPECT_GT(historyWeight, radius == 1 ? 0.5 : 0.9) << what;
    EXPECT_LT(historyWeight, radius == 1 ? 0.9 : 10.0 / 11.0 + 1e-6) << what;
  }
}

// Every sample sequence draws the same numbers on both backends (they are exact integers):
// raw AO and output agree as with the default over 17 frames (past the blue noise's 16).
TEST_F(Vulkan, ParityHoldsForEverySampleSequence) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  for (SampleSequence seq :
       {SampleSequence::Ign, SampleSequence::R2Blue, SampleSequence::Stbn, SampleSequence::HilbertR2}) {
    Settings s = tsao::test::saoSettings();
    s.sampleSequence = seq;
    renderBoth(source, s, 17, [seq](int f, const VulkanFrameResult& gpu, const CpuFrameResult& cpu) {
      if (f % 4 == 0 || f == 16) {
        EXPECT_LT(diff(gpu.rawAo, cpu.rawAo).max, 1e-3) << "sequence " << static_cast<int>(seq) << " frame " << f;
        EXPECT_LT(diff(gpu.ao, cpu.ao).max, 5e-3) << "sequence " << static_cast<int>(seq) << " frame " << f;
      }
    });
  }
}

// GTAO (estimator=gtao) draws the same slices and horizons on both backends, with and without
// linear accumulation (where the power is applied after the blur), over frames whose slice
// angles differ.
TEST_F(Vulkan, ParityHoldsForGtao) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  for (auto [slices, linear, power] :
       {std::tuple{1, true, 1.5f}, std::tuple{3, false, 1.0f}, std::tuple{1, false, 2.0f}}) {
    Settings s;
    s.estimator = Estimator::Gtao;
    s.gtaoSlices = slices;
    s.linearAccumulation = linear;
    s.gtaoPower = power;
    const int n = slices;
    renderBoth(source, s, 9, [n](int f, const VulkanFrameResult& gpu, const CpuFrameResult& cpu) {
      if (f % 4 == 0) {
        EXPECT_LT(diff(gpu.rawAo, cpu.rawAo).max, 2e-3) << "slices " << n << " frame " << f;
        EXPECT_LT(diff(gpu.ao, cpu.ao).max, 5e-3) << "slices " << n << " frame " << f;
      }
    });
  }
}

// The visibility bitmask: the same sectors on both backends, with a thin and a wide thickness,
// one slice and three, and a thickness that grows with distance.
TEST_F(Vulkan, ParityHoldsForTheBitmask) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  for (auto [slices, thickness, growth] :
       {std::tuple{1, 0.1f, 0.0f}, std::tuple{3, 2.0f, 0.0f}, std::tuple{1, 0.05f, 0.05f}}) {
    Settings s;
    s.estimator = Estimator::Bitmask;
    s.gtaoSlices = slices;
    s.bitmaskThickness = thickness;
    s.bitmaskDepthThickness = growth;
    const int n = slices;
    renderBoth(source, s, 9, [n](int f, const VulkanFrameResult& gpu, const CpuFrameResult& cpu) {
      if (f % 4 == 0) {
        // The raw AO is stored as RGBA16F (half a thousandth near 1). A sample whose span ends
        // on a sector boundary can still fall either side of it between backends: that pixel
        // differs by one sector's weight, at most pi/64 (0.05); such pixels are rare.
        const Diff raw = diff(gpu.rawAo, cpu.rawAo);
        EXPECT_LT(raw.mean, 2e-4) << "slices " << n << " frame " << f;
        EXPECT_LT(raw.quantile, 1e-3) << "slices " << n << " frame " << f;
        EXPECT_LT(raw.max, 0.05) << "slices " << n << " frame " << f;
        EXPECT_LT(diff(gpu.ao, cpu.ao).quantile, 5e-3) << "slices " << n << " frame " << f;  // as GTAO's
      }
    });
  }
}

// The fused blur (fusedBlur, radius * stride <= 8) and the two-pass blur match the CPU alike.
// Both blur paths (the fused one and two passes) at several radii and strides: the defaults'
// radius runs the pipelines with it compiled in (TSAO_BLUR_FOLDED_RADIUS), the others read it.
TEST_F(Vulkan, ParityHoldsForBothBlurPaths) {
  EXPECT_EQ(Settings{}.blurRadius, shader::TSAO_BLUR_FOLDED_RADIUS) << "the radius compiled in is the defaults'";
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  for (auto [radius, stride, fused] : {std::tuple{2, 1, true}, std::tuple{4, 2, true}, std::tuple{8, 2, true},
                                       std::tuple{4, 2, false}, std::tuple{2, 1, false}, std::tuple{3, 1, false}}) {
    Settings s;
    s.blurRadius = radius;
    s.blurStride = stride;
    const std::string what = fmt::format("radius {} stride {} fused {}", radius, stride, fused);
    renderBoth(
        source, s, 3,
        [&what](int, const VulkanFrameResult& gpu, const CpuFrameResult& cpu) {
          EXPECT_LT(diff(gpu.ao, cpu.ao).max, 5e-3) << what;
        },
        fused);
  }
}

// The history fix (historyFixStride) widens a young pixel's blur taps and weighs them by their
// history's length: both filters, both blur paths, from the first frame (every pixel young) on.
TEST_F(Vulkan, ParityHoldsWithTheHistoryFix) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  for (auto [accumulate, fused] : {std::pair{false, false}, std::pair{false, true}, std::pair{true, false}}) {
    Settings s;
    s.historyFixStride = 4.0f;
    if (accumulate) {
      s.temporalFilter = TemporalFilter::Accumulate;
    }
    const std::string what = fmt::format("accumulate {} fused {}", accumulate, fused);
    const double tolerance = accumulate ? 1e-2 : 5e-3;
    renderBoth(
        source, s, 4,
        [&what, tolerance](int f, const VulkanFrameResult& gpu, const CpuFrameResult& cpu) {
          // The accumulating filter's frame counts are fractions (discounted by the footprint's
          // valid share), which the GPU's history holds as half floats; the fix's tap positions
          // follow them, and a few pixels at edges move by up to 8e-3 (every pixel but 0.5%
          // within 2.3e-3, measured on these frames).
          const Diff d = diff(gpu.ao, cpu.ao);
          EXPECT_LT(d.max, tolerance) << what << " frame " << f;
          EXPECT_LT(d.quantile, 3e-3) << what << " frame " << f;
          // The history lengths the fix reads (the debug view), from the GPU's RGBA16F history:
          // all but a few pixels within a half float's step of the CPU's.
          ASSERT_EQ(gpu.historyFrames.pixels.size(), cpu.historyFrames.pixels.size()) << what;
          EXPECT_LT(diff(gpu.historyFrames, cpu.historyFrames).quantile, 0.02) << what << " frame " << f;
          double most = 0.0;
          for (float v : cpu.historyFrames.pixels) {
            most = std::max(most, static_cast<double>(v));
          }
          if (f == 0) {
            EXPECT_NEAR(most, 1.0, 1e-6) << what << ": the first frame's history holds that frame alone";
          } else {
            EXPECT_GT(most, 1.5) << what << " frame " << f << ": the history holds more than one frame";
          }
        },
        fused);
  }
}

// More taps where the history is short (youngEvaluations): the GPU's workgroups and the CPU's
// tiles are the same 8x8 blocks, so both take the same evaluations at the same pixels and count
// the same taps; for each estimator under the article's fused step and SAO under the
// accumulating filter (whose AO pass is its own dispatch), over frames where every tile is young
// (the first two) and then only some are.
TEST_F(Vulkan, ParityHoldsWithYoungTaps) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  // The CPU runs the evaluations as its row loops over spans of young tiles, and per pixel in
  // scalar code without linear accumulation or at more than one GTAO slice (the last two cases).
  struct Case {
    Estimator estimator;
    bool accumulate;
    bool linear;
    int slices;
  };
  for (const Case c : {Case{Estimator::Sao, false, true, 1}, Case{Estimator::Sao, true, true, 1},
                       Case{Estimator::Gtao, false, true, 1}, Case{Estimator::Bitmask, false, true, 1},
                       Case{Estimator::Sao, false, false, 1}, Case{Estimator::Gtao, false, true, 3}}) {
    Settings s;
    s.estimator = c.estimator;
    s.youngEvaluations = 2;
    s.linearAccumulation = c.linear;
    s.gtaoSlices = c.slices;
    if (c.accumulate) {
      s.temporalFilter = TemporalFilter::Accumulate;
    }
    const std::string what = fmt::format("estimator {} accumulate {} linear {} slices {}",
                                         static_cast<int>(c.estimator), c.accumulate, c.linear, c.slices);
    double cpuTaps = 0.0;
    renderBoth(source, s, 5, [&](int f, const VulkanFrameResult& gpu, const CpuFrameResult& cpu) {
      // The estimators' own tolerances (ParityHoldsForGtao, ParityHoldsForTheBitmask): a
      // tile that took the evaluations on one backend only would differ by far more.
      const Diff raw = diff(gpu.rawAo, cpu.rawAo);
      if (c.estimator == Estimator::Bitmask) {
        EXPECT_LT(raw.mean, 2e-4) << what << " frame " << f;
        EXPECT_LT(raw.quantile, 1e-3) << what << " frame " << f;
        EXPECT_LT(raw.max, 0.05) << what << " frame " << f;
      } else {
        EXPECT_LT(raw.max, 2e-3) << what << " frame " << f;
      }
      EXPECT_LT(diff(gpu.ao, cpu.ao).quantile, 5e-3) << what << " frame " << f;
      if (f > 0 && gpu.haveTimes && gpu.times.frameIndex == static_cast<std::uint64_t>(f - 1)) {
        EXPECT_DOUBLE_EQ(gpu.times.tapsPerPixel, cpuTaps) << what << " frame " << f - 1;
      }
      cpuTaps = cpu.tapsPerPixel;
    });
  }
}

// An engine does not ask for the debug images; the AO dispatch then skips writing the raw AO
// and the terms. The output must not change: the same frames with and without them, on two
// contexts, agree exactly.
TEST_F(Vulkan, OutputIsTheSameWithoutTheDebugImages) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  std::unique_ptr<harness::VulkanEffect> lean;
  ASSERT_TRUE(harness::VulkanEffect::create(*device, lean).ok());
  VulkanFrameResult withDebug;
  VulkanFrameResult without;
  for (int f = 0; f < 6; ++f) {
    source.render(f, kW, kH, gb);
    ASSERT_TRUE(effect->render(Settings{}, gb, false, true, withDebug).ok());
    ASSERT_TRUE(lean->render(Settings{}, gb, false, true, without, false).ok());
    EXPECT_EQ(diff(withDebug.ao, without.ao).max, 0.0) << "frame " << f;
  }
  double spread = 0.0;  // the output is not trivially constant
  for (float v : without.ao.pixels) {
    spread = std::max(spread, 1.0 - static_cast<double>(v));
  }
  EXPECT_GT(spread, 0.2);
}

// Folded pipelines (vk::Context::prepare) against the generic ones, which read the
// code-choosing values from the buffer: the same output for settings that reach each folded
// value (estimator, sequence, tap count, the filters and their option bits), frame by frame.
// On lavapipe the two are bit for bit the same; the tolerance (the RGBA16F step near 1, as in
// the parity tests) leaves a driver room to round a folded expression differently.
TEST_F(Vulkan, FoldedPipelinesGiveTheGenericOutput) {
  std::vector<std::pair<std::string, Settings>> cases = {{"default", tsao::test::saoSettings()}};
  for (const char* name : {"seed", "gtao", "accumulate", "low", "ultra"}) {
    harness::NamedConfig c;
    ASSERT_TRUE(harness::findPreset(name, c).ok()) << name;
    cases.emplace_back(name, c.settings);
  }
  Settings r2 = tsao::test::saoSettings();
  r2.sampleSequence = SampleSequence::R2Blue;
  r2.tapCount = 9;
  cases.emplace_back("r2-blue, 9 taps", r2);
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  for (const auto& [name, s] : cases) {
    std::unique_ptr<harness::VulkanEffect> folded;
    std::unique_ptr<harness::VulkanEffect> generic;
    ASSERT_TRUE(harness::VulkanEffect::create(*device, folded).ok());
    ASSERT_TRUE(harness::VulkanEffect::create(*device, generic, false, false).ok());
    VulkanFrameResult a;
    VulkanFrameResult b;
    for (int f = 0; f < 5; ++f) {
      source.render(f, kW, kH, gb);
      ASSERT_TRUE(folded->render(s, gb, false, true, a).ok()) << name;
      ASSERT_TRUE(generic->render(s, gb, false, true, b).ok()) << name;
      ASSERT_TRUE(folded->context().lastFrameFolded()) << name;
      ASSERT_FALSE(generic->context().lastFrameFolded()) << name;
      EXPECT_LE(diff(a.ao, b.ao).max, 1e-3) << name << ", frame " << f;
      EXPECT_LE(diff(a.rawAo, b.rawAo).max, 1e-3) << name << ", frame " << f;
    }
    double spread = 0.0;  // each case occludes something
    for (float v : a.ao.pixels) {
      spread = std::max(spread, 1.0 - static_cast<double>(v));
    }
    EXPECT_GT(spread, 0.1) << name;
  }
}

// Half resolution (resolution = half): the downsample, the pipeline at ceil(w/2) x ceil(h/2)
// and the upsample agree with the CPU at even and odd sizes (160x90, 161x91, 3x2), for each
// downsample choice, with standard and reversed-infinite depth, with the input normals and
// without the mask; and at 1x1 and 2x1, whose half frame is one texel. Tolerances as at full
// resolution: the upsample is the same code on both sides and reads the same R16F-stored AO the
// blur wrote. The debug images are the half frame's.
TEST_F(Vulkan, ParityHoldsAtHalfResolutionAtEvenAndOddSizes) {
  struct Case {
    int w, h;
    DownsampleDepth mode;
    harness::DepthConvention convention;
    bool normals, mask;
  };
  const Case cases[] = {
      {160, 90, DownsampleDepth::Nearest, harness::DepthConvention::Standard, false, true},
      {161, 91, DownsampleDepth::Farthest, harness::DepthConvention::ReversedInfinite, true, false},
      {161, 91, DownsampleDepth::Checkerboard, harness::DepthConvention::Standard, false, true},
      {3, 2, DownsampleDepth::Nearest, harness::DepthConvention::Standard, false, true},
      {1, 1, DownsampleDepth::Nearest, harness::DepthConvention::Standard, false, true},
      {2, 1, DownsampleDepth::Farthest, harness::DepthConvention::Standard, true, true},
  };
  harness::Scene scene = harness::builtinScene();  // the hall: moving view and movers
  for (const Case& c : cases) {
    harness::GBufferSource source(scene, c.convention);
    Settings s = tsao::test::saoSettings();
    s.resolution = Resolution::Half;
    s.downsampleDepth = c.mode;
    CpuEffect cpu;
    std::unique_ptr<harness::VulkanEffect> fresh;
    ASSERT_TRUE(harness::VulkanEffect::create(*device, fresh).ok());
    harness::GBuffer gb;
    VulkanFrameResult gpu;
    const std::string what = fmt::format("{}x{} mode {}", c.w, c.h, static_cast<int>(c.mode));
    for (int f = 0; f < 6; ++f) {
      source.render(f, c.w, c.h, gb);
      ASSERT_TRUE(cpu.render(s, gb.inputs(c.normals, c.mask)).ok());
      Status st = fresh->render(s, gb, c.normals, c.mask, gpu);
      ASSERT_TRUE(st.ok()) << what << ": " << st.message();
      ASSERT_EQ(gpu.ao.width, c.w);
      ASSERT_EQ(gpu.rawAo.width, (c.w + 1) / 2);
      EXPECT_LT(diff(gpu.rawAo, cpu.result().rawAo).max, 1e-3) << what << " frame " << f;
      EXPECT_LT(diff(gpu.ao, cpu.result().ao).max, 5e-3) << what << " frame " << f;
    }
  }
}

// The guard band on both backends: even and odd bands around even and odd outputs, full and half
// resolution, SAO, GTAO and the bitmask, both filters, with and without the normals and the mask,
// over the hall's moving camera and movers (the same tolerances as without a band, above).
TEST_F(Vulkan, ParityHoldsWithAGuardBand) {
  struct Case {
    int w, h, band;
    Resolution resolution;
    Estimator estimator;
    TemporalFilter filter;
    harness::DepthConvention convention;
    bool normals, mask;
  };
  const Case cases[] = {
      {160, 90, 16, Resolution::Full, Estimator::Sao, TemporalFilter::Article, harness::DepthConvention::Standard,
       false, true},
      {161, 91, 7, Resolution::Full, Estimator::Gtao, TemporalFilter::Accumulate,
       harness::DepthConvention::ReversedInfinite, true, false},
      {161, 91, 7, Resolution::Half, Estimator::Sao, TemporalFilter::Article, harness::DepthConvention::Standard, false,
       false},
      {160, 90, 5, Resolution::Half, Estimator::Bitmask, TemporalFilter::Accumulate, harness::DepthConvention::Standard,
       true, true},
  };
  harness::Scene scene = harness::builtinScene();
  for (const Case& c : cases) {
    harness::GBufferSource source(scene, c.convention);
    Settings s = tsao::test::saoSettings();
    s.resolution = c.resolution;
    s.estimator = c.estimator;
    s.temporalFilter = c.filter;
    CpuEffect cpu;
    std::unique_ptr<harness::VulkanEffect> fresh;
    ASSERT_TRUE(harness::VulkanEffect::create(*device, fresh).ok());
    harness::GBuffer gb;
    VulkanFrameResult gpu;
    const std::string what =
        fmt::format("{}x{} band {} {}", c.w, c.h, c.band, c.resolution == Resolution::Half ? "half" : "full");
    for (int f = 40; f < 45; ++f) {
      source.render(f, c.w, c.h, gb, c.band);
      ASSERT_TRUE(cpu.render(s, gb.inputs(c.normals, c.mask)).ok());
      Status st = fresh->render(s, gb, c.normals, c.mask, gpu);
      ASSERT_TRUE(st.ok()) << what << ": " << st.message();
      ASSERT_EQ(gpu.ao.width, c.w);
      ASSERT_EQ(gpu.ao.height, c.h);
      expectParity(s, gpu, cpu.result(), fmt::format("{} frame {}", what, f));
      int signMismatch = 0;
      for (std::size_t i = 0; i < gpu.csz.pixels.size(); ++i) {
        signMismatch += (gpu.csz.pixels[i] < 0.0f) != (cpu.result().moving.pixels[i] != 0.0f) ? 1 : 0;
      }
      EXPECT_EQ(signMismatch, 0) << what << " frame " << f << ": the moving bit in the rect";
    }
  }
}

// The second depth layer on both backends: each estimator with the layer's taps, the bitmask
// with its thickness too, at full and half resolution, with and without a guard band, over the
// hall's moving camera and movers (the band test's tolerances). A context created without
// ContextCreateInfo::secondLayer refuses a layer by name.
TEST_F(Vulkan, ParityHoldsWithASecondDepthLayer) {
  struct Case {
    Estimator estimator;
    bool thickness;
    Resolution resolution;
    int band;
  };
  const Case cases[] = {{Estimator::Sao, false, Resolution::Full, 0},
                        {Estimator::Gtao, false, Resolution::Half, 5},
                        {Estimator::Bitmask, true, Resolution::Full, 7},
                        {Estimator::Bitmask, true, Resolution::Half, 0}};
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  for (const Case& c : cases) {
    Settings s;
    s.estimator = c.estimator;
    s.resolution = c.resolution;
    s.layerTaps = true;
    s.layerThickness = c.thickness;
    CpuEffect cpu;
    std::unique_ptr<harness::VulkanEffect> fresh;
    ASSERT_TRUE(harness::VulkanEffect::create(*device, fresh, false, true, false, true).ok());
    harness::GBuffer gb;
    VulkanFrameResult gpu;
    const std::string what = fmt::format("estimator {} {} band {}", static_cast<int>(c.estimator),
                                         c.resolution == Resolution::Half ? "half" : "full", c.band);
    for (int f = 40; f < 44; ++f) {
      source.render(f, kW, kH, gb, c.band, 0.02f);
      ASSERT_TRUE(cpu.render(s, gb.inputs(false, true, -1, true)).ok());
      Status st = fresh->render(s, gb, false, true, gpu, true, -1, true);
      ASSERT_TRUE(st.ok()) << what << ": " << st.message();
      expectParity(s, gpu, cpu.result(), fmt::format("{} frame {}", what, f));
    }
  }
  // Without the layer's images the context refuses the layer.
  std::unique_ptr<harness::VulkanEffect> plain;
  ASSERT_TRUE(harness::VulkanEffect::create(*device, plain).ok());
  harness::GBuffer gb;
  source.render(3, kW, kH, gb, 0, 0.02f);
  VulkanFrameResult gpu;
  const Status st = plain->render(Settings{}, gb, false, true, gpu, true, -1, true);
  EXPECT_EQ(st.code(), ErrorCode::InvalidInput);
  EXPECT_NE(st.message().find("ContextCreateInfo::secondLayer"), std::string::npos) << st.message();
}

// Bent normals on both backends: GTAO and the bitmask, full and half resolution, the article's
// filter and the accumulating one, over the hall's moving camera and movers. The Vulkan backend
// stores the moments as RGBA16F and the output as octahedral RG16_SNORM; the angle between the
// two backends' normals stays within what that storage and a bitmask sector's rounding allow.
// A context created without them refuses the setting.
TEST_F(Vulkan, ParityHoldsForBentNormals) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  for (auto [estimator, resolution, filter] :
       {std::tuple{Estimator::Gtao, Resolution::Full, TemporalFilter::Article},
        std::tuple{Estimator::Bitmask, Resolution::Full, TemporalFilter::Accumulate},
        std::tuple{Estimator::Gtao, Resolution::Half, TemporalFilter::Accumulate},
        std::tuple{Estimator::Bitmask, Resolution::Half, TemporalFilter::Article}}) {
    Settings s;
    s.estimator = estimator;
    s.resolution = resolution;
    s.temporalFilter = filter;
    s.bentNormals = true;
    const std::string what = fmt::format("estimator {} resolution {} filter {}", static_cast<int>(estimator),
                                         static_cast<int>(resolution), static_cast<int>(filter));
    CpuEffect cpu;
    std::unique_ptr<harness::VulkanEffect> fresh;
    ASSERT_TRUE(harness::VulkanEffect::create(*device, fresh, false, true, true).ok());
    harness::GBuffer gb;
    VulkanFrameResult gpu;
    for (int f = 0; f < 6; ++f) {
      source.render(f, kW, kH, gb);
      ASSERT_TRUE(cpu.render(s, gb.inputs(false)).ok());
      Status st = fresh->render(s, gb, false, true, gpu);
      ASSERT_TRUE(st.ok()) << what << ": " << st.message();
      const NormalImage& c = cpu.result().bentNormals;
      ASSERT_EQ(gpu.bentNormals.width, kW) << what;
      ASSERT_EQ(gpu.bentNormals.pixels.size(), c.pixels.size()) << what;
      std::vector<double> deg(c.pixels.size());
      double mean = 0.0;
      for (std::size_t i = 0; i < deg.size(); ++i) {
        const float d = std::clamp(glm::dot(gpu.bentNormals.pixels[i], c.pixels[i]), -1.0f, 1.0f);
        deg[i] = std::acos(d) * 180.0 / 3.14159265358979;
        mean += deg[i] / static_cast<double>(deg.size());
      }
      std::sort(deg.begin(), deg.end());
      const double q = deg[static_cast<std::size_t>(0.99 * static_cast<double>(deg.size() - 1))];
      RecordProperty(fmt::format("{} frame {} mean_deg", what, f), std::to_string(mean));
      RecordProperty(fmt::format("{} frame {} q99_deg", what, f), std::to_string(q));
      // Measured at most 0.009 degrees mean and 0.035 at the 99th percentile on lavapipe.
      EXPECT_LT(mean, 0.05) << what << " frame " << f;
      EXPECT_LT(q, 0.3) << what << " frame " << f;
    }
    harness::GBuffer next;
    source.render(6, kW, kH, next);
    EXPECT_FALSE(effect->render(s, next, false, true, gpu).ok()) << "a context created without bent normals";
  }
}

}  // namespace
