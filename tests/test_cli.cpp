// The tsao command, run as a user would.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string output;
};

CliRun runTsao(const std::string& args) {
  std::string cmd = std::string(TSAO_CLI_PATH) + " " + args + " 2>&1";
  CliRun r{0, {}};
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) {
    r.output += buf;
  }
  int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path freshDir(const std::string& name) {
  fs::path p = fs::path(TSAO_TEST_TMP) / name;
  fs::remove_all(p);
  return p;
}

TEST(Cli, DemoWritesFramesDebugViewsAndTheReportContract) {
  fs::path out = freshDir("cli_demo");
  CliRun r = runTsao("demo --frames 4 --size 160x90 -q --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  auto frameFile = [](int f) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    return std::string(name);
  };
  for (const char* folder : {"ao", "raw", "sim_depth", "sim_velocity", "sim_samples", "sim_combined", "moving", "mip"}) {
    for (int f = 0; f < 4; ++f) {
      EXPECT_TRUE(fs::exists(out / folder / frameFile(f))) << folder << "/" << frameFile(f);
    }
  }
  for (int f = 0; f < 4; ++f) {
    EXPECT_TRUE(fs::exists(out / "reference" / frameFile(f))) << f;
  }
  EXPECT_TRUE(fs::exists(out / "preview.png"));
  std::ifstream in(out / "report.json");
  nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["scene"], "hall");
  EXPECT_EQ(j["width"], 160);
  EXPECT_EQ(j["height"], 90);
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["backend"], "cpu");
  EXPECT_EQ(j["settings"]["tapCount"], 6);
  EXPECT_EQ(j["settings"]["movingBitMips"], "sampled");
  ASSERT_EQ(j["per_frame"].size(), 4u);
  for (int f = 0; f < 4; ++f) {
    EXPECT_EQ(j["per_frame"][f]["frame"], f);
    EXPECT_TRUE(j["per_frame"][f]["rmse_converged"].is_number()) << f;
  }
  EXPECT_EQ(j["reference_every"], 1);
  const auto& s = j["summary"];
  for (const char* key : {"rmse_converged", "rmse_raw_converged", "taps_per_pixel", "ms_per_frame"}) {
    ASSERT_TRUE(s.contains(key)) << key;
    EXPECT_TRUE(s[key].is_number()) << key;
  }
  EXPECT_GT(s["rmse_raw_converged"].get<double>(), 0.0);
  EXPECT_GT(s["taps_per_pixel"].get<double>(), 3.0);
  EXPECT_LE(s["taps_per_pixel"].get<double>(), 6.0);
  for (const char* pass : {"csz", "mips", "ao", "temporal", "blur"}) {
    EXPECT_TRUE(s["ms_per_pass"][pass].is_number()) << pass;
  }
}

TEST(Cli, RunAcceptsSettingsAndRecordsThem) {
  fs::path out = freshDir("cli_run");
  CliRun r = runTsao("run hall --frames 2 --size 64x36 -q --no-images --set tapCount=11 --set spiralTurns=7 "
                  "--set temporal=false --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out / "report.json");
  nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["settings"]["tapCount"], 11);
  EXPECT_EQ(j["settings"]["temporal"], false);
  EXPECT_GT(j["summary"]["taps_per_pixel"].get<double>(), 6.0);
  EXPECT_FALSE(fs::exists(out / "ao"));
}

TEST(Cli, ReferenceEveryNthFrameScoresOnlyThoseFrames) {
  fs::path out = freshDir("cli_every");
  CliRun r = runTsao("run hall --frames 5 --size 64x36 -q --reference-every 2 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out / "report.json");
  nlohmann::json j = nlohmann::json::parse(in);
  for (int f = 0; f < 5; ++f) {
    // Frames 0, 2, 4 are scored (every 2nd, and the last).
    EXPECT_EQ(j["per_frame"][f]["rmse_converged"].is_null(), f % 2 == 1) << f;
    EXPECT_EQ(fs::exists(out / "reference" / ("frame_000" + std::to_string(f) + ".png")), f % 2 == 0) << f;
  }
}

TEST(Cli, BadArgumentsGiveOneClearErrorAndNonZeroExit) {
  struct Case {
    const char* args;
    const char* expect;
  };
  const Case cases[] = {
      {"run hall --size 0x0 --out /tmp/x", "size 0x0"},
      {"run hall --size 12by3 --out /tmp/x", "expected WIDTHxHEIGHT"},
      {"run hall --set radius=-1 --out /tmp/x", "'radius' = -1 is out of range"},
      {"run hall --set nosuch=1 --out /tmp/x", "unknown setting 'nosuch'"},
      {"run hall --set radius --out /tmp/x", "expected NAME=VALUE"},
      {"run nowhere --out /tmp/x", "scene 'nowhere' is not a built-in scene"},
      {"run hall --backend metal --out /tmp/x", "backend 'metal' is not available"},
      {"run hall --frames 0 --out /tmp/x", "frames 0"},
      {"run hall --depth sideways --out /tmp/x", "--depth 'sideways'"},
      {"run hall --reference-every 0 --out /tmp/x", "reference every 0 frames"},
      {"run hall --backend vulkan --device 99 --frames 1 --size 32x32 --out /tmp/x", "device 99 does not exist"},
  };
  for (const Case& c : cases) {
    CliRun r = runTsao(c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output.find("terminate"), std::string::npos) << c.args;
  }
}

TEST(Cli, UnwritableOutputFolderIsAnError) {
  CliRun r = runTsao("run hall --frames 1 --size 32x32 -q --out /proc/tsao-cannot-write");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("cannot create output folder"), std::string::npos) << r.output;
}

TEST(Cli, HelpAndSettingsList) {
  CliRun r = runTsao("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("demo"), std::string::npos);
  r = runTsao("settings");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("tapCount"), std::string::npos);
  EXPECT_NE(r.output.find("samplesSmoothingMode"), std::string::npos);
}

}  // namespace
