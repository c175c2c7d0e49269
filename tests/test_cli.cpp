// The tsao command, run as a user would: what each command writes (its inputs and errors:
// test_cli_inputs.cpp).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include <stb/stb_image.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "test_dirs.h"

namespace {

namespace fs = std::filesystem;

using tsao::test::CliRun;
using tsao::test::freshDir;
using tsao::test::readJson;
using tsao::test::runCommand;
using tsao::test::runTsao;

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
      "run hall --frames 2 --size 64x36 -q --no-images --set estimator=sao --set tapCount=11 --set spiralTurns=7 "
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
  EXPECT_EQ(times["ms_layer"].get<double>(), 0.0) << "no second layer asked for: no second raster pass";
  // With one, its raster pass is timed on its own, apart from the G-buffer's.
  const fs::path layered = freshDir("cli_view_layer");
  r = runTsao("view --headless --validation --frames 4 --size 160x90 --layer-separation 0.05 --no-frames --out " +
              layered.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("second layer"), std::string::npos) << r.output;
  const nlohmann::json layerTimes = readJson(layered / "times.json");
  EXPECT_GT(layerTimes["ms_layer"].get<double>(), 0.0);
  EXPECT_GT(layerTimes["ms_gbuffer"].get<double>(), 0.0);
}

// More taps where the history is short, as a run reports them: each frame's taps per pixel in
// its own record on both backends (Vulkan's times arrive a frame late and are put back in the
// record of the frame they are of), three times the taps on the first frame (every tile young)
// and the mean over the frames in the summary.
TEST(Cli, RunsReportEachFramesTapsWithYoungTapsOnBothBackends) {
  std::vector<nlohmann::json> perFrame;
  for (const char* backend : {"cpu", "vulkan"}) {
    const fs::path out = freshDir(std::string("cli_young_") + backend);
    const CliRun r = runTsao(
        "run rolling-ball --size 96x54 --frames 5 --set youngEvaluations=2 --no-images --no-html -q "
        "--backend " +
        std::string(backend) + " --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const nlohmann::json j = readJson(out / "report.json");
    perFrame.push_back(j["per_frame"]);
    double sum = 0.0;
    int timed = 0;
    for (const auto& f : j["per_frame"]) {
      if (!f["taps_per_pixel"].is_null()) {
        sum += f["taps_per_pixel"].get<double>();
        ++timed;
      }
    }
    ASSERT_GT(timed, 2) << backend;
    EXPECT_NEAR(j["summary"]["taps_per_pixel"].get<double>(), sum / timed, 1e-9) << backend;
  }
  const double first = perFrame[0][0]["taps_per_pixel"].get<double>();
  EXPECT_GT(first, 12.0) << "three evaluations of 6 taps wherever the frame is not background";
  for (int f = 0; f < 4; ++f) {  // Vulkan's last frame has no times yet
    ASSERT_FALSE(perFrame[1][f]["taps_per_pixel"].is_null()) << "frame " << f;
    EXPECT_DOUBLE_EQ(perFrame[1][f]["taps_per_pixel"].get<double>(), perFrame[0][f]["taps_per_pixel"].get<double>())
        << "frame " << f;
  }
  EXPECT_LT(perFrame[0][4]["taps_per_pixel"].get<double>(), first) << "the history has grown";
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
// once came back clamped for it: docs/log/DECISIONS.md, "The 48-tap reference").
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
    // The cut makes every pixel new: the young error has a value at every age. A still view's
    // output changes less from frame to frame with a history than without one.
    for (const char* key : {"young_error_age0", "young_error_age1", "young_error_age2", "stability"}) {
      EXPECT_TRUE(c["summary"][key].is_number()) << c["name"] << " " << key;
    }
    if (history) {
      EXPECT_LT(c["summary"]["stability"].get<double>(), j["configs"][0]["summary"]["stability"].get<double>())
          << c["name"] << " against seed-no-temporal";
    }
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

// The thin lab scene with both sliced estimators: the thin-occluder error and the bent-normal
// baseline are numbers where the truth is traced, and null where it is not.
TEST(Cli, TheThinSceneScoresThinOccludersAndTheSurfaceNormal) {
  fs::path out = freshDir("cli_thin");
  CliRun r = runTsao(
      "compare --scene thin --presets gtao,bitmask --frames 2 --size 160x90 --truth-every 1 --reference-every 100 "
      "--no-images --no-html -q --out " +
      out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = readJson(out / "compare.json");
  ASSERT_EQ(j["configs"].size(), 2u);
  for (const auto& c : j["configs"]) {
    const nlohmann::json& s = c["summary"];
    ASSERT_TRUE(s["rmse_thin_visibility"].is_number()) << c["name"];
    EXPECT_GT(s["rmse_thin_visibility"].get<double>(), 0.0);
    EXPECT_LT(s["rmse_thin_visibility"].get<double>(), 0.5);
    ASSERT_TRUE(s["surface_normal_error_deg"].is_number()) << c["name"];
    EXPECT_GT(s["surface_normal_error_deg"].get<double>(), 1.0);  // the wall's crease and the props bend it
    EXPECT_LT(s["surface_normal_error_deg"].get<double>(), 45.0);
  }
  EXPECT_EQ(j["configs"][1]["settings"]["estimator"], "bitmask");
  r = runTsao(
      "compare --scene thin --presets bitmask --frames 2 --size 96x54 --truth-every 0 --no-images --no-html -q "
      "--out " +
      out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json untraced = readJson(out / "compare.json");
  EXPECT_TRUE(untraced["configs"][0]["summary"]["rmse_thin_visibility"].is_null());
  EXPECT_TRUE(untraced["unavailable_metrics"].contains("surface_normal_error_deg"));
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
    EXPECT_EQ(plots, 10u);
    for (const char* part :
         {"Comparison", "ray-traced obscurance", "|output - reference|", "dangerous-samples term", "moving bit",
          "data:image/gif;base64,", "flicker", "stability (change at still points)", "ghosting", "disocclusion error",
          "history weight far from movers", "Under motion: frame", "worst contact shadow at", "thinnest rail at"}) {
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
  // 14 of the stills, debug views and animation, the 4 of the frame under motion and its 6
  // crops (the hall has contact shadows and rails).
  EXPECT_NE(b.output.find("tsao-report-ok: 24 images"), std::string::npos) << b.output;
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
