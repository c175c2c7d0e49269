// The Vulkan backend as a context the caller holds, with the validation layers (any message
// fails the test): prepare and folded pipelines, GPU times, resize, object names, device memory,
// misuse answered with a Status, and a 500-frame soak.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/frame_constants.h"
#include "shared/depth.h"
#include "test_util.h"
#include "vulkan_fixture.h"

namespace {

using namespace tsao;
using harness::VulkanFrameResult;
using namespace tsao::test;

// The depth chain's one dispatch (chain.comp) writes each level's texel from the level-0 texel
// it copies: every texel of every level must still be what the rotated-grid rule takes from the
// level above, over the whole atlas (odd sizes at every level, so the rule's clamp at the last
// row and column is exercised; 8 levels asked, 7 possible), with the moving bit sampled (one
// dispatch) or ORed (mip.comp's dispatches).
// Level 0 itself is checked against the CPU's CSZ by the parity tests.
TEST_F(Vulkan, EveryLevelOfTheDepthChainFollowsTheRotatedGridRule) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  for (MovingBitMips mode : {MovingBitMips::Sampled, MovingBitMips::Or}) {
    Settings s = tsao::test::saoSettings();
    s.mipLevels = 8;
    s.movingBitMips = mode;
    harness::GBuffer gb;
    const int w = 203, h = 117, band = 5;
    source.render(30, w, h, gb, band);
    std::unique_ptr<harness::VulkanEffect> fresh;
    ASSERT_TRUE(harness::VulkanEffect::create(*device, fresh).ok());
    VulkanFrameResult gpu;
    Status st = fresh->render(s, gb, false, true, gpu);
    ASSERT_TRUE(st.ok()) << st.message();
    const int cw = w + 2 * band, ch = h + 2 * band;
    glm::ivec2 origins[shader::TSAO_MAX_MIP_LEVELS];
    const glm::ivec2 atlas = atlasLayout(cw, ch, origins);
    std::vector<float> data;
    ASSERT_TRUE(device
                    ->readback(fresh->context().cszImage(), VK_FORMAT_R32_SFLOAT, static_cast<std::uint32_t>(atlas.x),
                               static_cast<std::uint32_t>(atlas.y), VK_IMAGE_LAYOUT_GENERAL, data)
                    .ok());
    auto at = [&](int level, glm::ivec2 t) {
      const glm::ivec2 a = origins[level] + t;
      return data[static_cast<std::size_t>(a.y) * static_cast<std::size_t>(atlas.x) + static_cast<std::size_t>(a.x)];
    };
    int levels = 0, checked = 0, wrong = 0, movingDeep = 0;
    for (int l = 1; l < s.mipLevels && (std::min(cw, ch) >> l) >= 1; ++l) {
      levels = l + 1;
      const glm::ivec2 size(std::max(1, cw >> l), std::max(1, ch >> l));
      const glm::ivec2 last = glm::ivec2(std::max(1, cw >> (l - 1)), std::max(1, ch >> (l - 1))) - 1;
      for (int y = 0; y < size.y; ++y) {
        for (int x = 0; x < size.x; ++x) {
          const glm::ivec2 q(x, y);
          const glm::ivec2 c0 = glm::min(2 * q, last);
          const glm::ivec2 c1 = glm::min(2 * q + 1, last);
          const float expected = shader::tsao_mipValue(at(l - 1, glm::min(shader::tsao_mipSourceTexel(q), last)),
                                                       at(l - 1, c0), at(l - 1, {c1.x, c0.y}), at(l - 1, {c0.x, c1.y}),
                                                       at(l - 1, c1), mode == MovingBitMips::Or);
          wrong += at(l, q) != expected ? 1 : 0;
          movingDeep += l >= 3 && at(l, q) < 0.0f ? 1 : 0;
          ++checked;
        }
      }
    }
    EXPECT_EQ(levels, 7) << "a chain of 213x127 has 7 levels";
    EXPECT_GT(checked, 5000);
    EXPECT_EQ(wrong, 0) << "texels of levels 1-6 that differ from the rule";
    EXPECT_GT(movingDeep, 0) << "the movers' bit reaches the deep levels, so the bit's rule is exercised";
  }
}

// What prepare() builds and when record() runs it: the quality levels at creation (medium and
// ultra, 6 steps a side, fold alike), one set per code-choosing change, none for a value-only change, the
// generic pipelines for settings never prepared, and a clear error for invalid settings.
TEST_F(Vulkan, PrepareBuildsOneSetPerCodeAndRecordFallsBackWithoutIt) {
  EXPECT_EQ(effect->context().preparedVariants(), 3u);
  std::unique_ptr<harness::VulkanEffect> bare;
  ASSERT_TRUE(harness::VulkanEffect::create(*device, bare, false, false).ok());
  vk::Context& ctx = bare->context();
  EXPECT_EQ(ctx.preparedVariants(), 0u);
  Settings nine = saoSettings();
  nine.tapCount = 9;
  ASSERT_TRUE(ctx.prepare(nine).ok());
  EXPECT_EQ(ctx.preparedVariants(), 1u);
  Settings wider = nine;
  wider.radius = 2.0f;
  wider.intensity = 0.5f;
  wider.blurRadius = 3;
  wider.resolution = Resolution::Half;
  ASSERT_TRUE(ctx.prepare(wider).ok());
  EXPECT_EQ(ctx.preparedVariants(), 1u) << "values alone share the folded code";
  ASSERT_TRUE(ctx.prepare(nine).ok());
  EXPECT_EQ(ctx.preparedVariants(), 1u);

  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  VulkanFrameResult out;
  source.render(0, kW, kH, gb);
  ASSERT_TRUE(bare->render(nine, gb, false, true, out).ok());
  EXPECT_TRUE(ctx.lastFrameFolded());
  source.render(1, kW, kH, gb);
  ASSERT_TRUE(bare->render(saoSettings(), gb, false, true, out).ok());
  EXPECT_FALSE(ctx.lastFrameFolded()) << "6 taps were never prepared on this context";
  EXPECT_EQ(ctx.preparedVariants(), 1u) << "record never builds pipelines";

  Settings bad;
  bad.tapCount = 0;
  Status st = ctx.prepare(bad);
  EXPECT_EQ(st.code(), ErrorCode::InvalidSetting) << st.message();
  EXPECT_NE(st.message().find("tapCount"), std::string::npos) << st.message();
  EXPECT_EQ(ctx.preparedVariants(), 1u);
}

TEST_F(Vulkan, GpuTimesArriveAFrameLaterWithoutWaiting) {
  harness::Scene scene = harness::builtinScene();
  harness::GBufferSource source(scene, harness::DepthConvention::Standard);
  harness::GBuffer gb;
  VulkanFrameResult gpu;
  source.render(0, kW, kH, gb);
  ASSERT_TRUE(effect->render(Settings{}, gb, false, true, gpu).ok());
  EXPECT_FALSE(gpu.haveTimes) << "the newest frame is never read";
  source.render(1, kW, kH, gb);
  ASSERT_TRUE(effect->render(Settings{}, gb, false, true, gpu).ok());
  ASSERT_TRUE(gpu.haveTimes);
  EXPECT_EQ(gpu.times.frameIndex, 0u);
  const PassTimes& t = gpu.times.passes;
  EXPECT_GT(t.ao, 0.0);
  EXPECT_GE(t.total + 1e-9, t.csz + t.mips + t.ao + t.temporal + t.blur);
}

TEST_F(Vulkan, ResizeStartsWithoutHistory) {
  harness::Scene scene = harness::builtinScene();
  harness::GBufferSource source(scene, harness::DepthConvention::Standard);
  harness::GBuffer gb;
  VulkanFrameResult gpu;
  source.render(0, kW, kH, gb);
  ASSERT_TRUE(effect->render(Settings{}, gb, false, true, gpu).ok());
  source.render(1, kW, kH, gb);
  ASSERT_TRUE(effect->render(Settings{}, gb, false, true, gpu).ok());
  // The second frame uses its one frame of history (historyConfidence: weight 1/2).
  EXPECT_GT(*std::max_element(gpu.similarity.pixels.begin(), gpu.similarity.pixels.end()), 0.4f);
  source.render(2, kW / 2, kH / 2, gb);
  ASSERT_TRUE(effect->render(Settings{}, gb, false, true, gpu).ok());
  EXPECT_EQ(*std::max_element(gpu.similarity.pixels.begin(), gpu.similarity.pixels.end()), 0.0f);
}

TEST_F(Vulkan, NamesItsObjectsWhenDebugUtilsIsEnabled) {
  // The validation instance enables VK_EXT_debug_utils; naming must work and stay silent.
  vk::ContextCreateInfo info = contextInfo();
  info.debugUtils = true;
  info.getInstanceProcAddr = vkGetInstanceProcAddr;
  info.getDeviceProcAddr = vkGetDeviceProcAddr;
  vk::Context* ctx = nullptr;
  Status st = vk::createContext(info, &ctx);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(ctx->resize(64, 32).ok());
  vk::destroyContext(ctx);
}

// What a context holds grows with the frame's pixels: at least the bytes its per-pixel images
// need (two CSZ atlases of 1.5x R32F, two RGBA16F histories, the RGBA16F raw AO, the R16F blur
// intermediate: 12 + 16 + 8 + 2 = 38 bytes a pixel), and about 4x for 4x the pixels.
TEST_F(Vulkan, ReportsTheDeviceMemoryItHolds) {
  vk::ContextCreateInfo info = contextInfo();
  vk::Context* ctx = nullptr;
  ASSERT_TRUE(vk::createContext(info, &ctx).ok());
  const std::uint64_t empty = ctx->deviceMemoryBytes();
  ASSERT_TRUE(ctx->resize(320, 180).ok());
  const std::uint64_t small = ctx->deviceMemoryBytes() - empty;
  ASSERT_TRUE(ctx->resize(640, 360).ok());
  const std::uint64_t large = ctx->deviceMemoryBytes() - empty;
  vk::destroyContext(ctx);
  EXPECT_GE(small, 320u * 180u * 38u);
  EXPECT_NEAR(static_cast<double>(large) / static_cast<double>(small), 4.0, 0.2);
}

// Misuse: each call fails with a readable message and records nothing (the validation layer,
// watching the submitted command buffer, stays silent).
TEST_F(Vulkan, MisuseGivesAResultAndRecordsNothing) {
  vk::ContextCreateInfo info = contextInfo();
  vk::Context* ctx = nullptr;
  ASSERT_TRUE(vk::createContext(info, &ctx).ok());
  harness::DeviceImage depth, motion, out, small, rectOut;
  ASSERT_TRUE(device
                  ->createImage(64, 32, VK_FORMAT_R32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT,
                                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, depth)
                  .ok());
  ASSERT_TRUE(device
                  ->createImage(64, 32, VK_FORMAT_R16G16_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT,
                                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, motion)
                  .ok());
  ASSERT_TRUE(
      device->createImage(64, 32, VK_FORMAT_R16_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_LAYOUT_GENERAL, out).ok());
  ASSERT_TRUE(
      device->createImage(32, 32, VK_FORMAT_R16_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_LAYOUT_GENERAL, small)
          .ok());
  ASSERT_TRUE(
      device->createImage(48, 16, VK_FORMAT_R16_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_LAYOUT_GENERAL, rectOut)
          .ok());
  auto refOf = [](const harness::DeviceImage& d) { return vk::ImageRef{d.view, d.format, d.width, d.height}; };
  vk::FrameImages good;
  good.depth = refOf(depth);
  good.motion = refOf(motion);
  good.output = refOf(out);
  FrameCamera cam;
  cam.projection = cam.prevProjection =
      harness::makeProjection(60.0f, 2.0f, 0.1f, 100.0f, harness::DepthConvention::Standard);

  auto expectError = [&](const Settings& s, const FrameCamera& c, const vk::FrameImages& im, const char* fragment) {
    Status st;
    ASSERT_TRUE(device->submit([&](VkCommandBuffer cmd) { st = ctx->record(cmd, s, c, im); }).ok());
    ASSERT_FALSE(st.ok()) << "expected: " << fragment;
    EXPECT_NE(st.message().find(fragment), std::string::npos) << st.message();
  };

  expectError(Settings{}, cam, good, "call resize() before the first frame");
  EXPECT_FALSE(ctx->resize(0, 10).ok());
  ASSERT_TRUE(ctx->resize(64, 32).ok());
  vk::FrameImages im = good;
  im.depth.format = VK_FORMAT_R8G8B8A8_UNORM;
  expectError(Settings{}, cam, im, "depth image has format");
  im = good;
  im.output = refOf(small);
  expectError(Settings{}, cam, im, "output image is 32x32 but the context was resized to 64x32");
  im = good;
  im.motion = {};
  expectError(Settings{}, cam, im, "motion image is missing");
  im = good;  // an R32F depth copy is read in SHADER_READ_ONLY_OPTIMAL only
  im.depth.layout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
  expectError(Settings{}, cam, im, "depth image's layout");
  im = good;
  im.motion.layout = VK_IMAGE_LAYOUT_GENERAL;
  expectError(Settings{}, cam, im, "motion image's layout is fixed");
  Settings half;
  half.resolution = Resolution::Half;
  expectError(half, cam, good, "'resolution' = half but the context was resized for full");
  Settings bad;
  bad.tapCount = 0;
  expectError(bad, cam, good, "tapCount");
  bad = Settings{};
  bad.blurHistory = true;
  expectError(bad, cam, good, "blurHistory");
  bad = Settings{};
  bad.estimator = Estimator::Gtao;
  bad.bentNormals = true;
  expectError(bad, cam, good, "ContextCreateInfo::bentNormals");  // this context was created without them
  im = good;
  im.bentNormals = refOf(out);  // R16_SFLOAT
  expectError(Settings{}, cam, im, "bent normals image has format");
  FrameCamera ortho = cam;
  ortho.projection = glm::mat4(1.0f);
  expectError(Settings{}, ortho, good, "perspective");
  Status st;
  ASSERT_TRUE(device->submit([&](VkCommandBuffer cmd) { st = ctx->record(cmd, Settings{}, cam, good); }).ok());
  ASSERT_TRUE(st.ok()) << st.message();
  FrameCamera skipped = cam;
  skipped.frameIndex = 3;
  expectError(Settings{}, skipped, good, "frame index 3 follows 0");
  // A guard band: a rect outside the inputs is refused by resize; with a 48x16 rect in the 64x32
  // inputs the output must have the rect's size, and a second layer needs its context flag.
  EXPECT_NE(ctx->resize(64, 32, Resolution::Full, OutputRect{20, 0, 48, 16}).message().find("output rect 48x16"),
            std::string::npos);
  ASSERT_TRUE(ctx->resize(64, 32, Resolution::Full, OutputRect{8, 8, 48, 16}).ok());
  expectError(Settings{}, cam, good, "output image is 64x32 but the context was resized to 64x32 with a 48x16");
  im = good;
  im.output = refOf(rectOut);
  im.secondDepth = refOf(depth);
  expectError(Settings{}, cam, im, "ContextCreateInfo::secondLayer");
  ASSERT_TRUE(ctx->resize(32, 32).ok());
  im = good;
  expectError(Settings{}, cam, im, "depth image is 64x32 but the context was resized to 32x32");
  expectError(Settings{}, cam, good, "resized to 32x32");
  // A null command buffer.
  EXPECT_FALSE(ctx->record(VK_NULL_HANDLE, Settings{}, cam, good).ok());
  vk::destroyContext(ctx);
  for (harness::DeviceImage* d : {&depth, &motion, &out, &small, &rectOut}) {
    device->destroyImage(*d);
  }
  vk::Context* none = nullptr;
  vk::ContextCreateInfo empty;
  Status created = vk::createContext(empty, &none);
  EXPECT_FALSE(created.ok());
  EXPECT_EQ(none, nullptr);
}

// Changing the resolution through the harness's effect resizes the context (record itself
// refuses it, MisuseGivesAResultAndRecordsNothing): the first half-resolution frame starts
// without history, and its output is the frame's size.
TEST_F(Vulkan, HalfResolutionHoldsLessMemoryAndStartsWithoutHistory) {
  harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  VulkanFrameResult gpu;
  source.render(0, kW, kH, gb);
  ASSERT_TRUE(effect->render(Settings{}, gb, false, true, gpu).ok());
  const std::uint64_t fullBytes = effect->context().deviceMemoryBytes();
  Settings half;
  half.resolution = Resolution::Half;
  source.render(1, kW, kH, gb);
  ASSERT_TRUE(effect->render(half, gb, false, true, gpu).ok());
  EXPECT_EQ(*std::max_element(gpu.similarity.pixels.begin(), gpu.similarity.pixels.end()), 0.0f);
  EXPECT_EQ(gpu.ao.width, kW);
  const std::uint64_t halfBytes = effect->context().deviceMemoryBytes();
  // A quarter of the pixels, plus the five half-size images of the downsample and upsample
  // (23 B a half pixel, against the full pipeline's 38 B a pixel; docs/VULKAN.md): under half.
  EXPECT_LT(halfBytes, fullBytes / 2) << halfBytes << " against " << fullBytes;
  source.render(2, kW, kH, gb);
  ASSERT_TRUE(effect->render(half, gb, false, true, gpu).ok());
  EXPECT_GT(*std::max_element(gpu.similarity.pixels.begin(), gpu.similarity.pixels.end()), 0.4f);
}

// Soak on Vulkan: 500 frames of the still corner, then 500 of the hall, with validation on
// (tests/soak.h says what is checked and why); only the output is read back, as an engine runs.
TEST_F(Vulkan, SoakFiveHundredFramesNoNanNoDriftBoundedMemory) {
  const Settings settings;
  VulkanFrameResult r;
  test::soak(
      [&](const harness::GBuffer& gb, Image& ao) {
        if (Status st = effect->render(settings, gb, false, true, r, false); !st) {
          return st;
        }
        ao = r.ao;
        return Status();
      },
      500, 500);
}

}  // namespace
