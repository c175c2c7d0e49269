// The tsao command, run as a user would.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include <stb/stb_image.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sanitizer.h"
#include "test_dirs.h"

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

// In the ASan build, runs on the Vulkan backend do not check for leaks: lavapipe and the
// validation layer leak small blocks and are unloaded before LeakSanitizer reports, so their
// leaks cannot be told from ours by name (the validation layer reports any Vulkan object we
// leak).
CliRun runTsao(const std::string& args) {
  const bool vulkan = args.find("--backend vulkan") != std::string::npos || args.rfind("view", 0) == 0;
  const std::string env = TSAO_TEST_ASAN && vulkan ? "ASAN_OPTIONS=detect_leaks=0 " : "";
  return runCommand(env + std::string(TSAO_CLI_PATH) + " " + args + " 2>&1");
}

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

using tsao::test::freshDir;

// The demo's size is 480x270 unless --full (1280x720) or --size says otherwise; compare runs
// four presets unless told which, or 'all'.
TEST(Cli, DemoAndCompareDefaultsAndTheirFullForms) {
  const std::string quick = " --frames 1 --truth-every 0 --no-images --no-html -q --out ";
  fs::path out = freshDir("cli_demo_sizes");
  ASSERT_EQ(runTsao("demo" + quick + (out / "a").string()).code, 0);
  EXPECT_EQ(readJson(out / "a" / "report.json")["width"], 480);
  EXPECT_EQ(readJson(out / "a" / "report.json")["height"], 270);
  ASSERT_EQ(runTsao("demo --full" + quick + (out / "b").string()).code, 0);
  EXPECT_EQ(readJson(out / "b" / "report.json")["width"], 1280);
  ASSERT_EQ(runTsao("demo --full --size 320x180" + quick + (out / "c").string()).code, 0);
  EXPECT_EQ(readJson(out / "c" / "report.json")["width"], 320);
  ASSERT_EQ(runTsao("compare --size 64x36" + quick + (out / "d").string()).code, 0);
  std::vector<std::string> names;
  const nlohmann::json compared = readJson(out / "d" / "compare.json");
  for (const auto& c : compared["configs"]) {
    names.push_back(c["name"].get<std::string>());
  }
  EXPECT_EQ(names, (std::vector<std::string>{"default", "seed", "sao", "seed-no-temporal"}));
  // Where the time went: every step's seconds, none more than the whole, the references'
  // throughput where they ran (no truth with --truth-every 0).
  const nlohmann::json report = readJson(out / "d" / "report.json");
  const auto& h = report["harness_seconds"];
  double parts = 0.0;
  for (const char* step : {"gbuffer", "reference", "truth", "masks", "metrics_other", "effect", "images"}) {
    ASSERT_TRUE(h[step].is_number()) << step;
    EXPECT_GE(h[step].get<double>(), 0.0) << step;
    parts += h[step].get<double>();
  }
  EXPECT_LE(parts, h["frames"].get<double>() * 1.001 + 1e-3);
  EXPECT_GT(h["reference"].get<double>(), 0.0);
  EXPECT_GT(report["reference_taps_per_second"].get<double>(), 0.0);
  EXPECT_TRUE(report["truth_rays_per_second"].is_null());
  CliRun all = runTsao("compare --presets all --size 64x36" + quick + (out / "e").string());
  ASSERT_EQ(all.code, 0) << all.output;
  EXPECT_GT(readJson(out / "e" / "compare.json")["configs"].size(), 20u);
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
  for (const char* folder :
       {"ao", "raw", "sim_depth", "sim_velocity", "sim_samples", "sim_combined", "moving", "mip"}) {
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
  CliRun r = runTsao(
      "run hall --frames 2 --size 64x36 -q --no-images --set tapCount=11 --set spiralTurns=7 "
      "--set temporal=false --out " +
      out.string());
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

// A command line that must fail: a non-zero exit, an error naming `expect`, and no crash.
struct ErrorCase {
  const char* args;
  const char* expect;
};

// `args` with its output folder, written OUT in the case lists, made this case's own empty
// folder: a case that wrongly succeeds cannot leave files another case then reads.
std::string withOwnOut(const std::string& args, const std::string& name) {
  std::string a = args;
  const std::size_t at = a.find("OUT");
  if (at != std::string::npos) {
    a.replace(at, 3, freshDir(name).string());
  }
  return a;
}

template <std::size_t N>
void expectOneClearError(const ErrorCase (&cases)[N], const std::string& name) {
  for (std::size_t i = 0; i < N; ++i) {
    const ErrorCase& c = cases[i];
    CliRun r = runTsao(withOwnOut(c.args, name + "_" + std::to_string(i)));
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output.find("terminate"), std::string::npos) << c.args;
  }
}

TEST(Cli, BadArgumentsGiveOneClearErrorAndNonZeroExit) {
  const ErrorCase cases[] = {
      {"run hall --size 0x0 --out OUT", "size 0x0"},
      {"run hall --size 12by3 --out OUT", "expected WIDTHxHEIGHT"},
      {"run hall --set radius=-1 --out OUT", "'radius' = -1 is out of range"},
      {"run hall --set nosuch=1 --out OUT", "unknown setting 'nosuch'"},
      {"run hall --set radius --out OUT", "expected NAME=VALUE"},
      {"run nowhere --out OUT", "scene 'nowhere' is not a built-in scene"},
      {"run hall --backend metal --out OUT", "backend 'metal' is not available"},
      {"run hall --frames 0 --out OUT", "frames 0"},
      {"run hall --depth sideways --out OUT", "--depth 'sideways'"},
      {"run hall --reference-every 0 --out OUT", "reference every 0 frames"},
      {"run hall --truth-rays 12 --out OUT", "truth rays 12: must be a multiple of 8 in [256, 65536]"},
      {"run hall --truth-rays 260 --out OUT", "truth rays 260: must be a multiple of 8"},
      {"run hall --truth-every -1 --out OUT", "truth every -1 frames"},
      {"compare --presets seed,nosuch --out OUT", "preset 'nosuch' is not known"},
      {"compare --presets seed,seed --frames 1 --out OUT", "configuration 'seed' is given twice"},
      {"compare --presets sao --set tapCount=99 --out OUT", "'tapCount' = 99 is out of range"},
      {"compare --backend vulkan --presets seed-blur-history --out OUT",
       "configuration 'seed-blur-history': blurHistory=true is not supported by the Vulkan backend"},
      {"run hall --backend vulkan --device 99 --frames 1 --size 32x32 --out OUT", "device 99 does not exist"},
  };
  expectOneClearError(cases, "cli_bad_args");
}

// tsao view --headless: the shot's frames through the raster G-buffer and tsao, with an A/B
// split and a depth-stencil attachment, validation on; every frame, the last picture, the
// settings and the times are written.
TEST(Cli, ViewHeadlessWritesFramesSettingsAndTimes) {
  const fs::path out = freshDir("cli_view");
  CliRun r = runTsao(
      "view --headless --validation --frames 6 --size 160x90 --compare seed --set-b intensity=0.8 "
      "--depth-format d32s8 -q --out " +
      out.string() + " --backend vulkan");
  ASSERT_NE(r.code, 0);  // --backend is not an option of view: one clear error
  EXPECT_NE(r.output.find("--backend"), std::string::npos) << r.output;
  r = runTsao(
      "view --headless --validation --frames 6 --size 160x90 --compare seed --set-b intensity=0.8 "
      "--depth-format d32s8 -q --out " +
      out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("g-buffer"), std::string::npos) << r.output;
  for (int f = 0; f < 6; ++f) {
    EXPECT_TRUE(fs::exists(out / fmt::format("frame_{:04d}.png", f))) << f;
  }
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load((out / "view.png").string().c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(w, 160);
  EXPECT_EQ(h, 90);
  stbi_image_free(px);
  const nlohmann::json settings = readJson(out / "settings.json");
  EXPECT_NEAR(settings["b"]["intensity"].get<double>(), 0.8, 1e-6);
  EXPECT_EQ(settings["view"], "shaded");
  const nlohmann::json times = readJson(out / "times.json");
  EXPECT_GT(times["ms_tsao_a"].get<double>(), 0.0);
  EXPECT_GT(times["ms_tsao_b"].get<double>(), 0.0);
  EXPECT_GT(times["ms_gbuffer"].get<double>(), 0.0);
}

TEST(Cli, ViewRejectsBadOptionsWithOneClearError) {
  const ErrorCase cases[] = {
      {"view --headless --size 0x0 --out OUT", "size 0x0"},
      {"view --headless --view sideways --out OUT", "--view 'sideways'"},
      {"view --headless --depth-format d99 --out OUT", "--depth-format 'd99'"},
      {"view --headless --split 1.5 --out OUT", "--split 1.5"},
      {"view --headless --set-b radius=2 --out OUT", "--set-b needs --compare"},
      {"view --headless --compare nosuch --out OUT", "preset 'nosuch' is not known"},
      {"view --headless --set radius=-1 --out OUT", "'radius' = -1 is out of range"},
      {"view --headless nowhere --out OUT", "scene 'nowhere' is not a built-in scene"},
      {"view --headless --frames -2 --out OUT", "--frames -2"},
  };
  expectOneClearError(cases, "cli_view_bad");
}

TEST(Cli, CompareRunsPresetsOnTheSameFramesAndWritesTheTable) {
  fs::path out = freshDir("cli_compare");
  CliRun r = runTsao(
      "compare --size 160x90 --frames 10 --truth-every 5 --presets sao,seed,seed-no-temporal "
      "--no-images -q --out " +
      out.string());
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

// After a cut to a still view every configuration with history converges, so its half-life
// for that shot is a number; without history it has none. The lag metric comes with it. And a
// configuration without accumulation listed first scores like one listed after (the reference
// once came back clamped for it: docs/DECISIONS.md, "The 48-tap reference").
TEST(Cli, StillCutGivesEveryConfigurationWithHistoryAHalfLife) {
  fs::path out = freshDir("cli_still_cut");
  fs::path reordered = freshDir("cli_still_cut_reordered");
  const std::string common =
      "compare --scene still-cut --size 96x54 --frames 48 --truth-every 0 --no-images --no-html -q ";
  CliRun r = runTsao(common + "--presets seed-no-temporal,default,seed,accumulate,gtao --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = readJson(out / "compare.json");
  ASSERT_EQ(j["configs"].size(), 5u);
  for (const auto& c : j["configs"]) {
    const auto& shots = c["summary"]["convergence_frames_per_shot"];
    ASSERT_EQ(shots.size(), 2u) << c["name"];
    const bool history = c["settings"]["temporal"].get<bool>();
    EXPECT_EQ(shots[1].is_number(), history) << c["name"] << ": the shot after the cut";
    if (history) {
      EXPECT_GT(shots[1].get<double>(), 0.0) << c["name"];
      EXPECT_LT(shots[1].get<double>(), 16.0) << c["name"];
    }
    EXPECT_TRUE(c["summary"]["lag"].is_number()) << c["name"];
  }
  r = runTsao(common + "--presets default,seed-no-temporal --out " + reordered.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json k = readJson(reordered / "compare.json");
  EXPECT_DOUBLE_EQ(k["configs"][1]["summary"]["rmse_converged"].get<double>(),
                   j["configs"][0]["summary"]["rmse_converged"].get<double>());
}

// Each estimator is scored against its own converged reference: GTAO's numbers are the same
// compared alone and after SAO, and the truth (one for all) is the same in both.
TEST(Cli, CompareScoresEachEstimatorAgainstItsOwnReference) {
  fs::path mixed = freshDir("cli_compare_mixed");
  fs::path alone = freshDir("cli_compare_gtao");
  const std::string common = "compare --size 160x90 --frames 6 --truth-every 5 --no-images --no-html -q ";
  CliRun r = runTsao(common + "--presets seed,gtao --out " + mixed.string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = runTsao(common + "--presets gtao,gtao-no-temporal --out " + alone.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json m = readJson(mixed / "compare.json");
  const nlohmann::json a = readJson(alone / "compare.json");
  ASSERT_EQ(m["configs"][1]["name"], "gtao");
  ASSERT_EQ(a["configs"][0]["name"], "gtao");
  for (const char* key : {"rmse_converged", "rmse_raw_converged", "rmse_raytraced_visibility", "flicker", "ghosting"}) {
    EXPECT_EQ(m["configs"][1]["summary"][key], a["configs"][0]["summary"][key]) << key;
  }
  // SAO against GTAO's reference would be far off; against its own it is not.
  EXPECT_LT(m["configs"][0]["summary"]["rmse_converged"].get<double>(), 0.08);
}

// tsao tune: every searched constant gets a step whose tried values surround the start; the
// search only moves to a better training objective, so the tuned one is at most the base's 1;
// the held-out scenes are scored with the tuned settings; the Markdown names both tables.
TEST(Cli, TuneSearchesTheConstantsAndScoresHeldOutScenes) {
  fs::path out = freshDir("cli_tune");
  CliRun r = runTsao(
      "tune --train rolling-ball --held-out corner --size 96x54 --frames 8 --truth-every 4 --rounds 1 "
      "--params lowVelocitySimilarity,intensity -q --out " +
      out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = readJson(out / "tune.json");
  ASSERT_EQ(j["steps"].size(), 2u);
  EXPECT_EQ(j["steps"][0]["param"], "lowVelocitySimilarity");
  EXPECT_EQ(j["steps"][1]["param"], "intensity");
  for (const auto& step : j["steps"]) {
    double below = 0, above = 0;
    for (const auto& t : step["tried"]) {
      (t["value"].get<double>() < step["from"].get<double>() ? below : above) += 1;
    }
    EXPECT_GE(below, 1) << step["param"];
    EXPECT_GE(above, 1) << step["param"];
  }
  EXPECT_LE(j["objective"]["train"].get<double>(), 1.0);
  EXPECT_EQ(j["tables"]["train"][0]["scene"], "rolling-ball");
  EXPECT_EQ(j["tables"]["held_out"][0]["scene"], "corner");
  EXPECT_TRUE(j["tables"]["held_out"][0]["tuned"]["error"].is_number());
  EXPECT_TRUE(j["tables"]["held_out"][0]["base"]["ghosting"].is_null());  // no movers in the corner
  EXPECT_TRUE(j["held_out_improved"].is_boolean());
  // Each score carries its reference's darkening, which follows the intensity.
  const double darkBase = j["tables"]["train"][0]["base"]["darkening"].get<double>();
  const double darkTuned = j["tables"]["train"][0]["tuned"]["darkening"].get<double>();
  EXPECT_GT(darkBase, 0.0);
  const double iBase = j["base_settings"]["intensity"].get<double>();
  const double iTuned = j["tuned_settings"]["intensity"].get<double>();
  if (iTuned != iBase) {
    EXPECT_EQ(iTuned < iBase, darkTuned < darkBase) << iBase << " -> " << iTuned;
  }
  std::ifstream md(out / "tune.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("## Training scenes"), std::string::npos);
  EXPECT_NE(text.find("## Held-out scenes"), std::string::npos);
}

TEST(Cli, TuneRejectsBadOptionsWithOneClearError) {
  const std::string base = "tune --size 96x54 --frames 4 -q --out " + freshDir("cli_tune_bad").string() + " ";
  const std::pair<std::string, std::string> cases[] = {
      {"--train ''", "--train: at least one training scene"},
      {"--params radius", "'radius' cannot be tuned"},
      {"--weights error=abc", "'abc' is not a number"},
      {"--weights speed=1", "expected NAME=NUMBER"},
      {"--weights error=0,flicker=0,ghosting=0", "at least one weight must be positive"},
      {"--train nowhere.glb", "nowhere.glb"},
      {"--rounds 0", "--rounds 0"},
      {"--preset nope", "preset 'nope' is not known"},
  };
  for (const auto& [args, expected] : cases) {
    CliRun r = runTsao(base + args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << ": " << r.output;
  }
}

TEST(Cli, LabScenesRunByName) {
  fs::path out = freshDir("cli_lab");
  CliRun r = runTsao(
      "compare --scene rolling-ball --presets seed --frames 3 --size 96x54 --truth-every 0 --no-images "
      "--no-html -q --out " +
      out.string());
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
    EXPECT_EQ(plots, 8u);
    for (const char* part : {"Comparison", "ray-traced obscurance", "|output - reference|", "dangerous-samples term",
                             "moving bit", "data:image/gif;base64,", "flicker", "ghosting", "disocclusion error",
                             "history weight far from movers", "Under motion: frame"}) {
      EXPECT_NE(html.find(part), std::string::npos) << part;
    }
  }
  const fs::path shot = out / "shot.png";
  const CliRun b = runCommand(std::string(browser) +
                              " --headless=new --no-sandbox --disable-gpu --hide-scrollbars --enable-logging=stderr"
                              " --v=0 --user-data-dir=" +
                              (out / "profile").string() +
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
  // 13 of the stills, debug views and animation, and the 4 of the frame under motion.
  EXPECT_NE(b.output.find("tsao-report-ok: 17 images"), std::string::npos) << b.output;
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

// A glTF file as a user's scene: a floor and a box, written by the test.
fs::path writeSmallScene(const fs::path& dir) {
  fs::create_directories(dir);
  const std::string gltf = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"mesh": 0, "scale": [8, 0.2, 8], "translation": [-4, -0.2, -4]}, {"mesh": 0, "translation": [0, 0, -1]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3"},
                  {"bufferView": 1, "componentType": 5121, "count": 36, "type": "SCALAR"}],
    "bufferViews": [{"buffer": 0, "byteLength": 96}, {"buffer": 0, "byteOffset": 96, "byteLength": 36}],
    "buffers": [{"byteLength": 132, "uri": "box.bin"}]})";
  std::ofstream(dir / "box.gltf") << gltf;
  std::vector<unsigned char> bin;
  for (int i = 0; i < 8; ++i) {
    const float p[3] = {static_cast<float>(i & 1), static_cast<float>((i >> 1) & 1), static_cast<float>((i >> 2) & 1)};
    const auto* b = reinterpret_cast<const unsigned char*>(p);
    bin.insert(bin.end(), b, b + 12);
  }
  const unsigned char idx[36] = {0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5, 0, 1, 5, 0, 5, 4,
                                 2, 6, 7, 2, 7, 3, 0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6};
  bin.insert(bin.end(), idx, idx + 36);
  std::ofstream(dir / "box.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  return dir / "box.gltf";
}

TEST(Cli, GltfScenesRunWithTheDefaultShotAndWithAShotFile) {
  const fs::path dir = freshDir("cli_gltf");
  const fs::path scene = writeSmallScene(dir);
  CliRun r = runTsao("run --scene " + scene.string() +
                     " --frames 3 --size 96x54 --truth-every 2 --no-images -q --out " + (dir / "default").string());
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json j = readJson(dir / "default" / "report.json");
  EXPECT_EQ(j["status"], "complete");
  EXPECT_EQ(j["source"]["kind"], "gltf");
  EXPECT_EQ(j["source"]["scene"]["triangles"], 24);
  EXPECT_EQ(j["source"]["shot"]["shot"], "default (no shot file)");
  EXPECT_EQ(j["source"]["shot"]["props"][0]["name"], "default ball");
  EXPECT_TRUE(j["summary"]["rmse_raytraced"].is_number());
  std::ofstream(dir / "shot.json") << R"({"frames": 4, "radius": 0.5,
    "camera": {"orbit": {"center": [0.5, 0.5, -0.5], "radius": 3, "height": 1.5, "degrees_per_second": 30}},
    "props": [{"shape": "sphere", "size": 0.25, "path": {"type": "line", "from": [-1, 0.25, 0.5], "to": [2, 0.25, 0.5]}}]})";
  r = runTsao("run " + scene.string() + " --shot " + (dir / "shot.json").string() +
              " --size 96x54 --truth-every 0 --no-images -q --out " + (dir / "shot").string());
  ASSERT_EQ(r.code, 0) << r.output;
  j = readJson(dir / "shot" / "report.json");
  EXPECT_EQ(j["frames"], 4);                // the shot's frame count
  EXPECT_EQ(j["settings"]["radius"], 0.5);  // the shot's radius
  EXPECT_EQ(j["source"]["shot"]["camera"]["kind"], "orbit");
  EXPECT_TRUE(j["unavailable_metrics"].contains("rmse_raytraced"));
  // The demo takes a scene file too.
  r = runTsao("demo --scene " + scene.string() +
              " --frames 2 --size 64x36 --truth-every 0 --no-images --no-html -q "
              "--out " +
              (dir / "demo").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(readJson(dir / "demo" / "compare.json")["configs"].size(), 3u);
}

TEST(Cli, CaptureThenRunTheCaptureOnBothBackendsWithExrOutput) {
  const fs::path dir = freshDir("cli_capture");
  CliRun r = runTsao("capture hall --frames 4 --size 64x36 -q --out " + (dir / "cap").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "cap" / "capture.json"));
  EXPECT_TRUE(fs::exists(dir / "cap" / "frame_0003.exr"));
  for (const char* backend : {"cpu", "vulkan --validation"}) {
    const fs::path out = dir / (std::string("run_") + (backend[0] == 'c' ? "cpu" : "vulkan"));
    r = runTsao("run --capture " + (dir / "cap").string() + " --backend " + backend + " --exr --no-images -q --out " +
                out.string());
    ASSERT_EQ(r.code, 0) << backend << "\n" << r.output;
    const nlohmann::json j = readJson(out / "report.json");
    EXPECT_EQ(j["source"]["kind"], "capture");
    EXPECT_EQ(j["width"], 64);  // the capture's size and frame count, without --size or --frames
    EXPECT_EQ(j["frames"], 4);
    EXPECT_TRUE(j["summary"]["rmse_converged"].is_number());
    EXPECT_TRUE(j["summary"]["flicker"].is_number());
    EXPECT_TRUE(j["summary"]["rmse_raytraced"].is_null());
    EXPECT_TRUE(j["unavailable_metrics"].contains("ghosting"));
    EXPECT_NE(r.output.find("note: no ghosting"), std::string::npos) << r.output;
    for (int f = 0; f < 4; ++f) {
      EXPECT_TRUE(fs::exists(out / "ao_exr" / ("frame_000" + std::to_string(f) + ".exr"))) << backend << f;
    }
    EXPECT_TRUE(j["images"].contains("ao_exr"));
  }
}

TEST(Cli, ARunThatFailsPartWaySaysSoAndLeavesNoCompleteLookingReport) {
  const fs::path dir = freshDir("cli_partial");
  ASSERT_EQ(runTsao("capture hall --frames 5 --size 64x36 -q --out " + (dir / "cap").string()).code, 0);
  // A good run first, so that the folder holds a complete report that must not survive.
  ASSERT_EQ(runTsao("run --capture " + (dir / "cap").string() + " -q --out " + (dir / "out").string()).code, 0);
  ASSERT_TRUE(fs::exists(dir / "out" / "report.html"));
  std::ofstream(dir / "cap" / "frame_0003.exr") << "broken";
  const CliRun r = runTsao("run --capture " + (dir / "cap").string() + " -q --out " + (dir / "out").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("frame_0003.exr: not an OpenEXR file"), std::string::npos) << r.output;
  const nlohmann::json j = readJson(dir / "out" / "report.json");
  EXPECT_EQ(j["status"], "failed");
  EXPECT_EQ(j["frames_completed"], 3);
  EXPECT_EQ(j["error_code"], "malformed-data");
  EXPECT_NE(j["error"].get<std::string>().find("frame_0003.exr"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "out" / "report.html"));
  EXPECT_FALSE(fs::exists(dir / "out" / "compare.json"));
}

TEST(Cli, BadInputsGiveOneClearErrorAndNonZeroExit) {
  const fs::path dir = freshDir("cli_bad_inputs");
  ASSERT_EQ(runTsao("capture corner --frames 2 --size 32x18 -q --out " + (dir / "cap").string()).code, 0);
  std::ofstream(dir / "bad_shot.json") << R"({"frames": 4, "fov": 60})";
  const std::string cap = (dir / "cap").string();
  const std::pair<std::string, const char*> cases[] = {
      {"run --scene /nonexistent/scene.glb --out OUT", "/nonexistent/scene.glb: no such file"},
      {"run --capture /nonexistent/cap --out OUT", "/nonexistent/cap: no such folder"},
      {"run --capture " + cap + " --shot x.json --out OUT", "cannot be combined with a scene or --shot"},
      {"run --capture " + cap + " --depth reversed --out OUT", "--depth applies to scenes"},
      {"run --capture " + cap + " --size 64x36 --out OUT", "is 32x18; the run asks for 64x36"},
      {"run --capture " + cap + " --frames 9 --out OUT", "has 2 frames; the run asks for 9"},
      {"run --capture " + cap + " --normals --frames 1 --out " + (dir / "n").string(), "(opened)"},
      {"run hall --shot " + (dir / "bad_shot.json").string() + " --out OUT", "bad_shot.json: fov: unknown key"},
      {"run hall --shot /nonexistent/shot.json --out OUT", "/nonexistent/shot.json: no such file"},
      {"capture --capture " + cap + " --out OUT", "The following argument was not expected: --capture"},
      {"capture hall --size 8x8 --out OUT", "size 8x8"},
  };
  int index = 0;
  for (const auto& [args, expect] : cases) {
    const CliRun r = runTsao(withOwnOut(args, "cli_bad_inputs_" + std::to_string(index++)));
    if (std::string(expect) == "(opened)") {
      EXPECT_EQ(r.code, 0) << args << "\n" << r.output;  // a capture with normals takes --normals
      continue;
    }
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.output.find(expect), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(r.output.find("terminate"), std::string::npos) << args;
  }
}

// The report's stills come from a frame with history: of the traced frames 0, 64 (the hall's
// cut) and 65, frame 0 is before the scored frames and 64 has no history.
TEST(Cli, ReportStillsComeFromAFrameWithHistory) {
  const fs::path out = freshDir("cli_stills");
  const CliRun r = runTsao("run hall --frames 66 --size 64x36 --truth-every 64 --no-images -q --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream page(out / "report.html");
  const std::string html((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("Stills: frame 65,"), std::string::npos);
  const nlohmann::json j = readJson(out / "report.json");
  EXPECT_TRUE(j["per_frame"][64]["cut"].get<bool>());
  EXPECT_TRUE(j["per_frame"][64]["rmse_raytraced"].is_number());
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
