// Bad input gets one clear error naming the input and the problem, and changes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "harness/io/file_bytes.h"
#include "test_util.h"

namespace {

using namespace tsao;

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    source = std::make_unique<harness::GBufferSource>(scene, harness::DepthConvention::Standard);
    source->render(0, 64, 36, gb);
  }
  // Renders `in` and expects failure whose message contains every fragment.
  void expectError(const CpuFrameInputs& in, std::initializer_list<const char*> fragments,
                   const Settings& s = Settings{}) {
    CpuEffect effect;
    Status st = effect.render(s, in);
    ASSERT_FALSE(st.ok());
    for (const char* f : fragments) {
      EXPECT_NE(st.message().find(f), std::string::npos) << "message: " << st.message() << "\nmissing: " << f;
    }
  }
  harness::Scene scene = test::cornerScene();
  std::unique_ptr<harness::GBufferSource> source;
  harness::GBuffer gb;
};

TEST_F(BadInput, MismatchedSizes) {
  CpuFrameInputs in = gb.inputs(true);
  in.motion.width = 32;
  expectError(in, {"motion", "32x36", "64x36", "match"});
  in = gb.inputs(true);
  in.normals.height = 10;
  expectError(in, {"normals", "match"});
  in = gb.inputs(true);
  in.movingMask.width = 65;
  expectError(in, {"moving mask", "match"});
}

TEST_F(BadInput, NanInfiniteNegativeAndOutOfRangeDepth) {
  const float bad[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -0.5f, 1.5f};
  for (float v : bad) {
    std::vector<float> depth = gb.depth;
    depth[static_cast<std::size_t>(7 * 64 + 5)] = v;
    CpuFrameInputs in = gb.inputs(false);
    in.depth.data = depth.data();
    expectError(in, {"depth", "(5, 7)", "[0, 1]"});
  }
}

TEST_F(BadInput, NanMotionAndNormals) {
  std::vector<glm::vec2> motion = gb.motion;
  motion[3].y = std::numeric_limits<float>::quiet_NaN();
  CpuFrameInputs in = gb.inputs(true);
  in.motion.data = motion.data();
  expectError(in, {"motion", "(3, 0)", "finite"});
  std::vector<glm::vec3> normals = gb.normals;
  normals[64] = glm::vec3(0.0f);
  in = gb.inputs(true);
  in.normals.data = normals.data();
  expectError(in, {"normals", "(0, 1)"});
}

TEST_F(BadInput, ZeroSizeAndMissingImages) {
  CpuFrameInputs in = gb.inputs(false);
  in.depth.width = 0;
  in.motion.width = 0;
  expectError(in, {"depth", "0x36", "positive"});
  in = gb.inputs(false);
  in.depth = {};
  expectError(in, {"depth", "missing"});
  in = gb.inputs(false);
  in.motion = {};
  expectError(in, {"motion", "missing"});
}

TEST_F(BadInput, OutOfRangeSettings) {
  struct Case {
    std::function<void(Settings&)> change;
    const char* name;
  };
  const Case cases[] = {
      {[](Settings& s) { s.radius = -1.0f; }, "radius"},
      {[](Settings& s) { s.radius = std::numeric_limits<float>::quiet_NaN(); }, "radius"},
      {[](Settings& s) { s.tapCount = 0; }, "tapCount"},
      {[](Settings& s) { s.tapCount = 1000; }, "tapCount"},
      {[](Settings& s) { s.lowVelocitySimilarity = 1.5f; }, "lowVelocitySimilarity"},
      {[](Settings& s) { s.highVelocitySimilarity = 0.95f; }, "highVelocitySimilarity"},
      {[](Settings& s) { s.blurRadius = 9; }, "blurRadius"},
      {[](Settings& s) { s.movingBitMips = static_cast<MovingBitMips>(7); }, "movingBitMips"},
  };
  for (const Case& c : cases) {
    Settings s;
    c.change(s);
    expectError(gb.inputs(false), {c.name}, s);
  }
}

TEST_F(BadInput, SkippedFrameIndexAndFailureKeepsState) {
  CpuEffect effect;
  CpuFrameInputs in = gb.inputs(false);
  ASSERT_TRUE(effect.render(Settings{}, in).ok());
  const std::vector<float> before = effect.result().ao.pixels;
  in.camera.frameIndex = 5;
  in.camera.resetHistory = false;
  Status st = effect.render(Settings{}, in);
  EXPECT_EQ(st.code(), ErrorCode::InvalidInput) << st.message();
  EXPECT_NE(st.message().find("frame index 5"), std::string::npos) << st.message();
  EXPECT_EQ(effect.result().ao.pixels, before);
  in.camera.frameIndex = 1;
  EXPECT_TRUE(effect.render(Settings{}, in).ok());
}

TEST_F(BadInput, NonPerspectiveOrSingularMatrices) {
  CpuFrameInputs in = gb.inputs(false);
  in.camera.projection = glm::mat4(1.0f);
  expectError(in, {"projection", "perspective"});
  in = gb.inputs(false);
  in.camera.prevView = glm::mat4(0.0f);
  expectError(in, {"previous view matrix", "invertible"});
  in = gb.inputs(false);
  in.camera.view[3][0] = std::numeric_limits<float>::infinity();
  expectError(in, {"view matrix", "NaN or infinite"});
}

TEST(SettingsTable, SetByNameChecksNamesValuesAndRanges) {
  Settings s;
  EXPECT_TRUE(setSetting(s, "tapCount", "9").ok());
  EXPECT_EQ(s.tapCount, 9);
  EXPECT_TRUE(setSetting(s, "movingBitMips", "sampled").ok());
  EXPECT_EQ(s.movingBitMips, MovingBitMips::Sampled);
  EXPECT_TRUE(setSetting(s, "temporal", "false").ok());
  EXPECT_FALSE(s.temporal);
  EXPECT_EQ(getSetting(s, "movingBitMips"), "sampled");
  // Each mistake: its code, and a message that names the setting (and, for a choice, the choices).
  const std::pair<const char*, const char*> bad[][2] = {
      {{"radus", "1"}, {"'radus'", ""}},
      {{"radius", "-2"}, {"'radius'", ""}},
      {{"tapCount", "2.5"}, {"'tapCount'", ""}},
      {{"radius", "abc"}, {"'radius'", ""}},
      {{"combine", "fancy"}, {"'combine'", "printed, normalized"}},
  };
  for (const auto& [nameValue, expect] : bad) {
    const Settings before = s;
    const Status st = setSetting(s, nameValue.first, nameValue.second);
    EXPECT_EQ(st.code(), ErrorCode::InvalidSetting) << nameValue.first << "=" << nameValue.second;
    EXPECT_NE(st.message().find(expect.first), std::string::npos) << st.message();
    EXPECT_NE(st.message().find(expect.second), std::string::npos) << st.message();
    EXPECT_EQ(getSetting(s, "radius"), getSetting(before, "radius")) << "a refused value changes nothing";
  }
  // Every table row round-trips its default.
  Settings d;
  for (const SettingInfo& info : settingsTable()) {
    Settings copy;
    EXPECT_TRUE(setSetting(copy, info.name, getSetting(d, info.name)).ok()) << info.name;
  }
}

}  // namespace

// Every output file goes through writeFileText, which must not report success when the bytes
// did not reach the file: a folder that does not exist fails at the open, and /dev/full (Linux:
// every write fails with ENOSPC) fails at the write or at the final flush in close.
TEST(OutputFiles, AFailedOpenWriteOrFinalFlushIsAnError) {
  const std::filesystem::path missing = std::filesystem::path(TSAO_TEST_TMP) / "no_such_folder" / "out.json";
  tsao::Status st = tsao::harness::writeFileText(missing, "{}");
  EXPECT_EQ(st.code(), tsao::ErrorCode::Io) << st.message();
  EXPECT_NE(st.message().find(missing.string()), std::string::npos) << st.message();
  if (std::filesystem::exists("/dev/full")) {
    st = tsao::harness::writeFileText("/dev/full", "a few bytes, held in the buffer until close");
    EXPECT_EQ(st.code(), tsao::ErrorCode::Io) << st.message();
    EXPECT_NE(st.message().find("/dev/full"), std::string::npos) << st.message();
  }
  const std::filesystem::path ok = std::filesystem::path(TSAO_TEST_TMP) / "write_file_text.txt";
  ASSERT_TRUE(tsao::harness::writeFileText(ok, "abc")) << ok;
  EXPECT_EQ(std::filesystem::file_size(ok), 3u);
}

// When Embree cannot start (here: a device configuration it rejects), the G-buffer source does
// not throw: it says why, and every query answers nothing, which the effect then refuses by
// name, rather than a picture of nothing. With Embree's defaults it renders the scene.
TEST(RayTracing, AnEmbreeThatCannotStartIsAnErrorNotAThrowNorAnEmptyPicture) {
  harness::GBufferSource bad(test::cornerScene(), harness::DepthConvention::Standard, "threads=abc");
  EXPECT_EQ(bad.status().code(), ErrorCode::Device) << bad.status().message();
  EXPECT_NE(bad.status().message().find("Embree"), std::string::npos) << bad.status().message();
  harness::GBuffer gb;
  bad.render(0, 64, 36, gb);
  EXPECT_EQ(gb.width * gb.height, 0);
  EXPECT_FALSE(bad.castRay(glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, -1.0f), 100.0f).has_value());
  CpuEffect effect;
  const Status st = effect.render(Settings{}, gb.inputs(false));
  EXPECT_EQ(st.code(), ErrorCode::InvalidInput) << st.message();
  EXPECT_NE(st.message().find("depth image"), std::string::npos) << st.message();

  harness::GBufferSource good(test::cornerScene(), harness::DepthConvention::Standard);
  ASSERT_TRUE(good.status()) << good.status().message();
  good.render(0, 64, 36, gb);
  EXPECT_EQ(gb.width * gb.height, 64 * 36);
  EXPECT_TRUE(effect.render(Settings{}, gb.inputs(false))) << "the same effect renders a real frame";
}
