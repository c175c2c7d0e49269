// tsao view (src/viewer/): its raster G-buffer against the harness's ray-traced one, tsao's
// output from each, and the frame loop through resizes and scene switches. Lavapipe, with the
// validation layer and synchronization validation: any message fails the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "harness/scene/gbuffer.h"
#include "harness/vulkan/vulkan_effect.h"
#include "shared/dispatch.h"
#include "spirv_reflect.h"
#include "viewer/raster_pipelines.h"
#include "viewer/viewer.h"

namespace {

using namespace tsao;

constexpr int kW = 320;
constexpr int kH = 180;

viewer::ViewOptions options(const std::string& scene = "hall") {
  viewer::ViewOptions o;
  o.source.builtin = scene;
  o.width = kW;
  o.height = kH;
  o.validation = true;
  o.quiet = true;
  return o;
}

class Viewer : public ::testing::Test {
 protected:
  void open(const viewer::ViewOptions& o) {
    Status st = viewer::FrameLoop::create(o, {}, false, loop);
    ASSERT_TRUE(st.ok()) << st.message();
  }
  void TearDown() override {
    if (loop) {
      for (const std::string& m : loop->validationMessages()) {
        ADD_FAILURE() << "validation: " << m;
      }
    }
  }
  // Renders frames [0, frames) of the scene's path with `state`; the last picture in `picture`.
  void run(int frames, const viewer::ViewState& state, std::vector<std::uint8_t>* picture = nullptr) {
    const auto done = [&](int, const std::vector<std::uint8_t>& rgba, const viewer::FrameTimes&) {
      if (picture != nullptr) {
        *picture = rgba;
      }
    };
    const int w = static_cast<int>(loop->renderer().width());
    const int h = static_cast<int>(loop->renderer().height());
    for (int f = 0; f < frames; ++f) {
      const harness::FrameState fs = harness::frameState(loop->scene(), f, w, h, harness::DepthConvention::Standard);
      Status st = loop->renderFrame(f % loop->framesInFlight(), f, fs, state, done);
      ASSERT_TRUE(st.ok()) << st.message();
    }
    ASSERT_TRUE(loop->finish(done).ok());
  }
  // Renders 3 frames of every view the panel offers with `state`: each is a picture of the
  // renderer's size with some contrast. A view that A's estimator cannot show (the bent
  // normals under SAO) runs with GTAO, as the panel offers it only then.
  void expectEveryViewRenders(viewer::ViewState& state, const char* what) {
    for (std::size_t v = 0; v < viewer::viewModeNames().size(); ++v) {
      state.view = static_cast<viewer::ViewMode>(v);
      viewer::ViewState shown = state;
      if (!viewer::viewUnavailable(shown.view, shown.a).empty()) {
        shown.a.estimator = Estimator::Gtao;
      }
      std::vector<std::uint8_t> picture;
      run(3, shown, &picture);
      ASSERT_EQ(picture.size(), static_cast<std::size_t>(kW) * kH * 4u);
      const auto [lo, hi] = std::minmax_element(picture.begin(), picture.end());
      EXPECT_LT(*lo, *hi) << viewer::viewModeNames()[v] << " is a flat picture" << what;
    }
  }
  std::vector<float> read(const harness::DeviceImage& im, VkImageLayout layout) {
    std::vector<float> out;
    Status st = loop->device().readback(im.image, im.format, im.width, im.height, layout, out);
    EXPECT_TRUE(st.ok()) << st.message();
    return out;
  }
  std::unique_ptr<viewer::FrameLoop> loop;
};

// The q-quantile of `v` (q in [0, 1]).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

// Camera distance of hardware depth d under `proj` (standard depth: ndc z = (P22 * -z + P32) / z).
double viewDistance(double d, const glm::mat4& proj) { return proj[3][2] / (d + proj[2][2]); }

// The raster G-buffer against Embree's for the same scene, camera and frame (the hall, frame
// 30: the dolly, with the rolling ball moving). Both sample each pixel at its centre, so they
// see the same surface there except where a triangle edge passes within rounding of the
// centre: at silhouettes a pixel may belong to either side. Tolerances:
//  - coverage: background or not, or another surface, on at most 0.2% of pixels (edges);
//  - depth: the camera distance within 1e-4 relative on 99% of the shared pixels (D32 holds
//    about 1e-7 of depth; interpolating depth across a triangle rounds at about 1e-6);
//  - normals: RGBA16F, so within 0.005 radians on 99% (a half's step is 1e-3);
//  - motion: RG16F, and the rasterizer's perspective-correct interpolation of the previous clip
//    position against Embree's exact one: within 0.01 pixels on 99%;
//  - the moving mask: the same on every shared pixel.
// Measured on lavapipe (2026-12-17): 1 pixel of 57,600 differs in coverage; 99% quantiles
// 2.1e-5 (depth), 4.9e-4 rad (normals), 0.0016 px (motion).
// The same holds for each depth attachment format an engine may hand tsao (each one the device
// has): D32_SFLOAT, and the depth-stencil formats D32_SFLOAT_S8_UINT and D24_UNORM_S8_UINT
// (24-bit depth: about 1e-5 of the camera distance at 10 m, inside the 1e-4).
class RasterFormats : public Viewer, public ::testing::WithParamInterface<VkFormat> {};

TEST_P(RasterFormats, RasterGBufferMatchesTheRayTracedOne) {
  viewer::ViewOptions o = options();
  o.renderer.depthFormat = GetParam();
  Status created = viewer::FrameLoop::create(o, {}, false, loop);
  if (!created.ok() && created.message().find("cannot use it") != std::string::npos) {
    GTEST_SKIP() << created.message();
  }
  ASSERT_TRUE(created.ok()) << created.message();
  viewer::ViewState state;
  constexpr int kFrame = 30;
  run(kFrame + 1, state);
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  source.render(kFrame, kW, kH, gb);
  const viewer::Renderer& r = loop->renderer();
  const std::vector<float> depth = read(r.depth(), VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL);
  const std::vector<float> motion = read(r.motion(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  const std::vector<float> normals = read(r.normals(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  const std::vector<float> mask = read(r.movingMask(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  ASSERT_EQ(depth.size(), gb.depth.size());
  int coverage = 0;
  int shared = 0;
  int maskDiffers = 0;
  std::vector<double> depthErr, normalErr, motionErr;
  for (std::size_t i = 0; i < depth.size(); ++i) {
    const bool rasterHit = depth[i] < 1.0f;
    const bool rayHit = gb.viewDepth[i] > 0.0f;
    if (rasterHit != rayHit) {
      ++coverage;
      continue;
    }
    if (!rayHit) {
      continue;
    }
    const double zr = viewDistance(depth[i], gb.camera.projection);
    const double zt = gb.viewDepth[i];
    if (std::abs(zr - zt) > 0.01 * zt) {
      ++coverage;  // another surface at this pixel centre: an edge
      continue;
    }
    ++shared;
    depthErr.push_back(std::abs(zr - zt) / zt);
    const glm::vec3 n(normals[4 * i], normals[4 * i + 1], normals[4 * i + 2]);
    normalErr.push_back(
        std::acos(std::clamp(static_cast<double>(glm::dot(glm::normalize(n), gb.normals[i])), -1.0, 1.0)));
    const glm::vec2 mv(motion[2 * i], motion[2 * i + 1]);
    const glm::vec2 d = (mv - gb.motion[i]) * glm::vec2(kW, kH);
    motionErr.push_back(glm::length(d));
    maskDiffers += (mask[i] != 0.0f) != (gb.moving[i] != 0) ? 1 : 0;
  }
  const double total = static_cast<double>(depth.size());
  RecordProperty("coverage_differs", coverage);
  RecordProperty("depth_rel_q99", fmt::format("{:.3g}", quantile(depthErr, 0.99)));
  RecordProperty("normal_rad_q99", fmt::format("{:.3g}", quantile(normalErr, 0.99)));
  RecordProperty("motion_px_q99", fmt::format("{:.3g}", quantile(motionErr, 0.99)));
  EXPECT_GT(shared, 0.9 * total);  // the frame is mostly geometry
  EXPECT_LE(coverage, 0.002 * total);
  EXPECT_LT(quantile(depthErr, 0.99), 1e-4);
  EXPECT_LT(quantile(normalErr, 0.99), 0.005);
  EXPECT_LT(quantile(motionErr, 0.99), 0.01);
  EXPECT_EQ(maskDiffers, 0);
  // The ball is in view and moving: the mask and its motion are not trivially zero.
  EXPECT_GT(std::count_if(mask.begin(), mask.end(), [](float m) { return m != 0.0f; }), 100);
}

INSTANTIATE_TEST_SUITE_P(DepthFormats, RasterFormats,
                         ::testing::Values(VK_FORMAT_D32_SFLOAT, VK_FORMAT_D32_SFLOAT_S8_UINT,
                                           VK_FORMAT_D24_UNORM_S8_UINT),
                         [](const ::testing::TestParamInfo<VkFormat>& p) {
                           return p.param == VK_FORMAT_D32_SFLOAT           ? std::string("D32")
                                  : p.param == VK_FORMAT_D32_SFLOAT_S8_UINT ? std::string("D32S8")
                                                                            : std::string("D24S8");
                         });

// tsao's output from the raster G-buffer against its output from Embree's, frame by frame over
// the dolly (the harness's Vulkan path, VulkanEffect, on the same frames and settings). The
// G-buffers differ as above (edges, half-float motion and normals), and the AO taps read the
// depth at those edges, so pixels next to silhouettes may differ; elsewhere the effect sees the
// same surfaces (and the output is R16F here, R32F there: 5e-4 of rounding). Measured: a mean
// difference of 0.0002-0.0003 a frame; the test allows 0.002, and 0.02 on 99% of pixels.
// With a guard band (RendererOptions::band, `tsao view --band`) the same holds against the
// harness's banded G-buffer: the viewer renders the wider view and hands tsao the band. And with
// a second depth layer (RendererOptions::layerSeparation: a second raster pass) against the
// harness's traced one, for the bitmask with the layer's taps and thickness.
TEST_F(Viewer, EffectFromTheRasterGBufferMatchesTheEffectFromTheRayTracedOne) {
  struct Case {
    int band;
    float layer;
  };
  for (const Case c : {Case{0, 0.0f}, Case{13, 0.0f}, Case{0, 0.02f}}) {
    const int band = c.band;
    viewer::ViewOptions o = options();
    o.renderer.band = band;
    o.renderer.layerSeparation = c.layer;
    open(o);
    viewer::ViewState state;
    if (c.layer > 0.0f) {
      state.a.estimator = Estimator::Bitmask;
      state.a.layerTaps = true;
      state.a.layerThickness = true;
    }
    std::unique_ptr<harness::VulkanEffect> effect;
    ASSERT_TRUE(harness::VulkanEffect::create(loop->device(), effect, false, true, false, c.layer > 0.0f).ok());
    harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
    harness::GBuffer gb;
    harness::VulkanFrameResult ref;
    for (int f = 0; f < 12; ++f) {
      const harness::FrameState fs = harness::frameState(loop->scene(), f, kW, kH, harness::DepthConvention::Standard);
      ASSERT_TRUE(loop->renderFrame(0, f, fs, state, {}).ok());
      ASSERT_TRUE(loop->finish({}).ok());
      source.render(f, kW, kH, gb, band, c.layer);
      ASSERT_TRUE(effect->render(state.a, gb, true, true, ref, false, -1, c.layer > 0.0f).ok());
      const std::vector<float> ao = read(loop->renderer().aoA(), VK_IMAGE_LAYOUT_GENERAL);
      ASSERT_EQ(ao.size(), ref.ao.pixels.size()) << "band " << band;
      std::vector<double> d(ao.size());
      double mean = 0;
      for (std::size_t i = 0; i < ao.size(); ++i) {
        d[i] = std::abs(static_cast<double>(ao[i]) - ref.ao.pixels[i]);
        mean += d[i] / static_cast<double>(ao.size());
      }
      RecordProperty(fmt::format("band{}_layer{}_frame{}_mean", band, c.layer > 0.0f ? 1 : 0, f),
                     fmt::format("{:.4f}", mean));
      EXPECT_LT(mean, 0.002) << "band " << band << " frame " << f;
      EXPECT_LT(quantile(d, 0.99), 0.02) << "band " << band << " frame " << f;
    }
    effect.reset();  // it lives on the loop's device
    for (const std::string& m : loop->validationMessages()) {
      ADD_FAILURE() << "validation: " << m;
    }
    loop.reset();
  }
}

// A resize in the middle of a run, and a scene switch and back: every frame renders, nothing
// is left behind (the renderer's objects and the device's images and buffers are as many as
// before), and the validation layer says nothing (TearDown).
TEST_F(Viewer, ResizeAndSceneSwitchLeaveNothingBehind) {
  open(options());
  viewer::ViewState state;
  std::vector<std::uint8_t> picture;
  run(4, state, &picture);
  const std::size_t objects = loop->renderer().liveObjects();
  const std::int64_t allocations = loop->device().liveAllocations();
  ASSERT_TRUE(loop->renderer().resize(256, 144).ok());
  run(4, state, &picture);
  EXPECT_EQ(picture.size(), 256u * 144u * 4u);
  ASSERT_TRUE(loop->renderer().resize(kW, kH).ok());
  harness::SourceSpec corner;
  corner.builtin = "corner";
  ASSERT_TRUE(loop->openScene(corner).ok());
  run(4, state, &picture);
  harness::SourceSpec hall;
  ASSERT_TRUE(loop->openScene(hall).ok());
  run(4, state, &picture);
  EXPECT_EQ(picture.size(), static_cast<std::size_t>(kW) * kH * 4u);
  EXPECT_EQ(loop->renderer().liveObjects(), objects);
  EXPECT_EQ(loop->device().liveAllocations(), allocations);
  // A capture has no geometry to draw: a clear error, and the scene stays.
  harness::SourceSpec capture;
  capture.captureDir = "/nonexistent";
  const Status st = loop->openScene(capture);
  EXPECT_EQ(st.code(), ErrorCode::InvalidArgument) << st.message();
  EXPECT_NE(st.message().find("capture"), std::string::npos) << st.message();
  run(1, state, &picture);
}

// Choosing a half-resolution quality level in the panel (state.a = medium, B = high beside it)
// resizes tsao's context before the frame is recorded: every view renders, with A's debug
// images read at half size, and going back to full resolution leaves as many objects and
// allocations as before. Validation is on throughout (TearDown).
TEST_F(Viewer, AQualityLevelChangeResizesTsaoAndEveryViewRenders) {
  open(options());
  viewer::ViewState state;
  run(3, state);
  const std::size_t objects = loop->renderer().liveObjects();
  const std::int64_t allocations = loop->device().liveAllocations();
  state.a = qualitySettings(Quality::Medium);
  state.b = qualitySettings(Quality::High);
  expectEveryViewRenders(state, " at half resolution");
  state.a = qualitySettings(Quality::High);
  state.b.reset();
  state.view = viewer::ViewMode::Shaded;
  run(3, state);
  EXPECT_EQ(loop->renderer().liveObjects(), objects);
  EXPECT_EQ(loop->device().liveAllocations(), allocations);
}

// Every view the panel offers renders, and the settings change goes through ViewState::set,
// the panel's path: an out-of-range value is refused and changes nothing.
TEST_F(Viewer, EveryViewRendersAndBadSettingsAreRefused) {
  open(options());
  viewer::ViewState state;
  expectEveryViewRenders(state, "");
  const float before = state.a.intensity;
  EXPECT_FALSE(state.set("intensity", "-1").ok());
  EXPECT_FALSE(state.set("noSuchSetting", "1").ok());
  EXPECT_EQ(state.a.intensity, before);
  EXPECT_TRUE(state.set("intensity", "0.5").ok());
  EXPECT_EQ(state.a.intensity, 0.5f);
  EXPECT_FALSE(state.set("intensity", "0.5", true).ok());  // no configuration B
}

// The bent-normals view shows A's bent normals, coloured as the normals view colours the surface
// normals: the same on open ground, tilted away from walls (the hall's floor against its
// walls and pillars); with SAO, which estimates none, the renderer refuses the view.
TEST_F(Viewer, TheBentNormalsViewShowsTheEstimateAndNeedsAHorizonEstimator) {
  open(options());
  viewer::ViewState state;
  state.a.estimator = Estimator::Gtao;
  std::vector<std::uint8_t> normals, bent;
  state.view = viewer::ViewMode::Normals;
  run(4, state, &normals);
  state.view = viewer::ViewMode::BentNormals;
  run(4, state, &bent);
  ASSERT_EQ(normals.size(), bent.size());
  std::size_t same = 0, differ = 0;
  for (std::size_t i = 0; i < normals.size(); i += 4) {
    int d = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      d = std::max(d, std::abs(static_cast<int>(normals[i + c]) - static_cast<int>(bent[i + c])));
    }
    same += d <= 12 ? 1 : 0;
    differ += d >= 24 ? 1 : 0;
  }
  const std::size_t pixels = normals.size() / 4;
  EXPECT_GT(same, pixels / 3) << "most surfaces are open: bent normal near the normal";
  EXPECT_GT(differ, pixels / 50) << "occluded pixels' bent normals lean away";
  state.a.estimator = Estimator::Sao;
  EXPECT_NE(viewer::viewUnavailable(state.view, state.a).find("gtao or bitmask"), std::string::npos);
  const harness::FrameState fs = harness::frameState(loop->scene(), 4, kW, kH, harness::DepthConvention::Standard);
  Status st = loop->renderFrame(0, 4, fs, state, {});
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("bent-normals view"), std::string::npos) << st.message();
}

// The viewer's side of the GPU boundary, reflected from its embedded SPIR-V: the push-constant
// blocks have DrawPush's and CompositePush's member offsets and sizes, the object buffer's
// struct has ObjectData's, and the composite runs the workgroup the renderer dispatches for.
TEST(ViewerShaders, MatchTheStructsAndTheDispatchOfTheCpp) {
  auto reflectViewer = [](viewer::ViewerShader s) {
    const std::span<const std::uint32_t> words = viewer::viewerSpirv(s);
    return test::reflect(words.data(), words.size_bytes());
  };
  const std::vector<std::uint32_t> draw = {offsetof(viewer::DrawPush, object), offsetof(viewer::DrawPush, width),
                                           offsetof(viewer::DrawPush, height)};
  for (viewer::ViewerShader s : {viewer::ViewerShader::GbufferVert, viewer::ViewerShader::GbufferFrag}) {
    const test::Reflection r = reflectViewer(s);
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_EQ(r.pushOffsets, draw);
    EXPECT_EQ(r.pushBytes, sizeof(viewer::DrawPush));
  }
  // The second layer's pass: its vertex stage reads DrawPush's first member, its fragment stage
  // the whole of LayerPush.
  const test::Reflection layerVert = reflectViewer(viewer::ViewerShader::GbufferLayerVert);
  ASSERT_TRUE(layerVert.error.empty()) << layerVert.error;
  EXPECT_EQ(layerVert.pushOffsets, std::vector<std::uint32_t>{offsetof(viewer::LayerPush, object)});
  const test::Reflection layerFrag = reflectViewer(viewer::ViewerShader::GbufferLayerFrag);
  ASSERT_TRUE(layerFrag.error.empty()) << layerFrag.error;
  const std::vector<std::uint32_t> layer = {
      offsetof(viewer::LayerPush, object),  offsetof(viewer::LayerPush, width), offsetof(viewer::LayerPush, height),
      offsetof(viewer::LayerPush, p22),     offsetof(viewer::LayerPush, p32),   offsetof(viewer::LayerPush, separation),
      offsetof(viewer::LayerPush, farDepth)};
  EXPECT_EQ(layerFrag.pushOffsets, layer);
  EXPECT_EQ(layerFrag.pushBytes, sizeof(viewer::LayerPush));
  const test::Reflection vert = reflectViewer(viewer::ViewerShader::GbufferVert);
  const std::vector<std::uint32_t> object = {
      offsetof(viewer::ObjectData, clip), offsetof(viewer::ObjectData, prevClip), offsetof(viewer::ObjectData, view),
      offsetof(viewer::ObjectData, normalToView), offsetof(viewer::ObjectData, flags)};
  EXPECT_NE(std::find(vert.structOffsets.begin(), vert.structOffsets.end(), object), vert.structOffsets.end())
      << "no struct in gbuffer.vert has ObjectData's member offsets";
  EXPECT_NE(std::find(vert.arrayStrides.begin(), vert.arrayStrides.end(), sizeof(viewer::ObjectData)),
            vert.arrayStrides.end())
      << "the objects buffer's stride is not sizeof(ObjectData)";

  const test::Reflection comp = reflectViewer(viewer::ViewerShader::Composite);
  ASSERT_TRUE(comp.error.empty()) << comp.error;
  const std::vector<std::uint32_t> composite = {
      offsetof(viewer::CompositePush, view),       offsetof(viewer::CompositePush, split),
      offsetof(viewer::CompositePush, farDepth),   offsetof(viewer::CompositePush, mipLevels),
      offsetof(viewer::CompositePush, debugShift), offsetof(viewer::CompositePush, band),
      offsetof(viewer::CompositePush, chainBand)};
  EXPECT_EQ(comp.pushOffsets, composite);
  EXPECT_EQ(comp.pushBytes, sizeof(viewer::CompositePush));
  const auto g = static_cast<std::uint32_t>(shader::TSAO_GROUP_SIZE);
  EXPECT_EQ(comp.localSize, (std::array<std::uint32_t, 3>{g, g, 1u}));
}

}  // namespace
