// The tsao command, run as a user would.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include <stb/stb_image.h>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string output;
};

CliRun runCommand(const std::string& cmd) {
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

CliRun runTsao(const std::string& args) { return runCommand(std::string(TSAO_CLI_PATH) + " " + args + " 2>&1"); }

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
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
  const nlohmann::json j = readJson(out / "report.json");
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
  const nlohmann::json j = readJson(out / "report.json");
  EXPECT_EQ(j["settings"]["tapCount"], 11);
  EXPECT_EQ(j["settings"]["temporal"], false);
  EXPECT_GT(j["summary"]["taps_per_pixel"].get<double>(), 6.0);
  EXPECT_FALSE(fs::exists(out / "ao"));
}

TEST(Cli, ReferenceEveryNthFrameScoresOnlyThoseFrames) {
  fs::path out = freshDir("cli_every");
  CliRun r = runTsao("run hall --frames 5 --size 64x36 -q --reference-every 2 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = readJson(out / "report.json");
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
      {"run hall --truth-rays 12 --out /tmp/x", "truth rays 12: must be a multiple of 8 in [256, 65536]"},
      {"run hall --truth-rays 260 --out /tmp/x", "truth rays 260: must be a multiple of 8"},
      {"run hall --truth-every -1 --out /tmp/x", "truth every -1 frames"},
      {"compare --presets seed,nosuch --out /tmp/x", "preset 'nosuch' is not known"},
      {"compare --presets seed,seed --frames 1 --out /tmp/x", "configuration 'seed' is given twice"},
      {"compare --presets sao --set tapCount=99 --out /tmp/x", "'tapCount' = 99 is out of range"},
      {"compare --backend vulkan --presets seed-blur-history --out /tmp/x",
       "configuration 'seed-blur-history': blurHistory=true is not supported by the Vulkan backend"},
      {"run hall --backend vulkan --device 99 --frames 1 --size 32x32 --out /tmp/x", "device 99 does not exist"},
  };
  for (const Case& c : cases) {
    CliRun r = runTsao(c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output.find("terminate"), std::string::npos) << c.args;
  }
}

TEST(Cli, CompareRunsPresetsOnTheSameFramesAndWritesTheTable) {
  fs::path out = freshDir("cli_compare");
  CliRun r = runTsao("compare --size 160x90 --frames 10 --truth-every 5 --presets sao,seed,seed-no-temporal "
                     "--no-images -q --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("seed-no-temporal"), std::string::npos) << r.output;
  const nlohmann::json j = readJson(out / "compare.json");
  ASSERT_EQ(j["configs"].size(), 3u);
  EXPECT_EQ(j["configs"][0]["name"], "sao");
  EXPECT_EQ(j["configs"][0]["settings"]["tapCount"], 11);
  EXPECT_EQ(j["configs"][0]["settings"]["temporal"], false);
  EXPECT_EQ(j["configs"][1]["settings"]["tapCount"], 6);
  EXPECT_EQ(j["configs"][2]["settings"]["temporal"], false);
  for (const auto& c : j["configs"]) {
    const auto& s = c["summary"];
    for (const char* key : {"rmse_converged", "rmse_raw_converged", "taps_per_pixel", "ms_per_frame", "rmse_raytraced",
                            "rmse_raytraced_visibility", "flicker", "ghosting", "disocclusion_error"}) {
      EXPECT_TRUE(s[key].is_number()) << c["name"] << " " << key;
    }
    EXPECT_TRUE(s.contains("convergence_frames")) << c["name"];
    // Truth on frames 0, 5 and the last (9).
    for (int f = 0; f < 10; ++f) {
      EXPECT_EQ(c["per_frame"][f]["rmse_raytraced"].is_number(), f == 0 || f == 5 || f == 9) << f;
    }
  }
  EXPECT_GT(j["configs"][0]["summary"]["taps_per_pixel"].get<double>(),
            j["configs"][1]["summary"]["taps_per_pixel"].get<double>());
  // The same frames and references for every configuration: their ghost masks agree.
  EXPECT_EQ(j["configs"][0]["per_frame"][6]["ghost_pixels"], j["configs"][1]["per_frame"][6]["ghost_pixels"]);
  EXPECT_TRUE(fs::exists(out / "report.html"));
  EXPECT_TRUE(fs::exists(out / "report.json"));
}

TEST(Cli, LabScenesRunByName) {
  fs::path out = freshDir("cli_lab");
  CliRun r = runTsao("compare --scene rolling-ball --presets seed --frames 3 --size 96x54 --truth-every 0 --no-images "
                     "--no-html -q --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = readJson(out / "compare.json");
  EXPECT_EQ(j["scene"], "rolling-ball");
  EXPECT_TRUE(j["truth_standard_error"].is_null());
  EXPECT_TRUE(j["configs"][0]["summary"]["rmse_raytraced"].is_null());
  EXPECT_FALSE(fs::exists(out / "report.html"));
}

TEST(Cli, CompareListsItsPresets) {
  CliRun r = runTsao("compare --list");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* name : {"sao ", "seed ", "seed-no-temporal", "seed-no-depth", "seed-no-velocity", "seed-no-samples",
                           "seed-or-mips", "seed-min-smoothing", "seed-printed-combine", "seed-printed-ratio",
                           "seed-clamped-accumulation", "seed-sao-blur", "seed-blur-history"}) {
    EXPECT_NE(r.output.find(name), std::string::npos) << name;
  }
  EXPECT_NE(r.output.find("tapCount=11"), std::string::npos) << r.output;
}

// The report opens from disk in a real browser (Debian's chromium, headless): every image
// decodes, no script error, and the page is not blank.
TEST(Cli, ReportRendersInHeadlessChromium) {
  const char* browser = "/usr/bin/chromium";
  ASSERT_TRUE(fs::exists(browser)) << "chromium is needed for this test: apt-get install chromium (scripts/setup.sh "
                                      "installs it)";
  fs::path out = freshDir("cli_report");
  CliRun r = runTsao("run hall --frames 6 --size 160x90 --truth-every 3 --no-images -q --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  {
    // Self-contained: no address the page would fetch; one plot per metric; every section.
    std::ifstream page(out / "report.html");
    const std::string html((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
    EXPECT_EQ(html.find("http://"), std::string::npos);
    EXPECT_EQ(html.find("https://"), std::string::npos);
    std::size_t plots = 0;
    for (std::size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1)) {
      ++plots;
    }
    EXPECT_EQ(plots, 7u);
    for (const char* part : {"Comparison", "ray-traced obscurance", "|output - reference|", "dangerous-samples term",
                             "moving bit", "data:image/gif;base64,", "flicker", "ghosting", "disocclusion error"}) {
      EXPECT_NE(html.find(part), std::string::npos) << part;
    }
  }
  const fs::path shot = out / "shot.png";
  const CliRun b = runCommand(std::string(browser) +
                              " --headless=new --no-sandbox --disable-gpu --hide-scrollbars --enable-logging=stderr"
                              " --v=0 --user-data-dir=" + (out / "profile").string() +
                              " --window-size=1280,1600 --virtual-time-budget=5000 --screenshot=" + shot.string() +
                              " file://" + fs::absolute(out / "report.html").string() + " 2>&1");
  EXPECT_EQ(b.code, 0) << b.output;
  // Chromium logs every console message as a ":CONSOLE" line: the page's own success message
  // must be the only one (no script error, no failed image, no warning).
  std::size_t consoleLines = 0;
  for (std::size_t at = b.output.find(":CONSOLE"); at != std::string::npos; at = b.output.find(":CONSOLE", at + 1)) {
    ++consoleLines;
  }
  EXPECT_EQ(consoleLines, 1u) << b.output;
  EXPECT_NE(b.output.find("tsao-report-ok: 13 images"), std::string::npos) << b.output;
  EXPECT_EQ(b.output.find("tsao-report-error"), std::string::npos) << b.output;
  int w = 0;
  int h = 0;
  int n = 0;
  unsigned char* px = stbi_load(shot.c_str(), &w, &h, &n, 1);
  ASSERT_NE(px, nullptr) << "no screenshot: " << b.output;
  std::set<int> levels;
  std::size_t dark = 0;
  for (int i = 0; i < w * h; ++i) {
    levels.insert(px[i]);
    dark += px[i] < 128 ? 1 : 0;
  }
  stbi_image_free(px);
  EXPECT_GT(levels.size(), 64u);                           // images and text, not a flat page
  EXPECT_GT(dark, static_cast<std::size_t>(w * h / 200));  // something drawn in dark ink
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
