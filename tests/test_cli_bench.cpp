// `tsao bench` on both backends at small sizes: a row per configuration and size, per-pass
// medians within their spread, the levels' taps, dispatches and guard bands, and the device
// named for what it is (lavapipe is a CPU implementation, and the output says so).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "test_dirs.h"

namespace {

namespace fs = std::filesystem;
using tsao::test::CliRun;
using tsao::test::freshDir;
using tsao::test::readJson;
using tsao::test::runTsao;

TEST(Cli, BenchTimesEachLevelAndPresetOnBothBackends) {
  const fs::path dir = freshDir("cli_bench");
  for (const std::string backend : {"cpu", "vulkan"}) {
    const fs::path json = dir / (backend + ".json");
    const CliRun r = runTsao("bench --backend " + backend +
                             " --size 64x36 --size 96x54 --levels low,high --presets accumulate --frames 3 "
                             "--warmup 1 -q --json " +
                             json.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const nlohmann::json j = readJson(json);
    const auto& env = j["environment"];
    EXPECT_EQ(env["backend"], backend);
    EXPECT_FALSE(env["compiler"].get<std::string>().empty());
    EXPECT_EQ(env["device"]["type"], "CPU") << "this machine has no GPU: the CPU backend, or lavapipe";
    if (backend == "vulkan") {
      EXPECT_TRUE(env["software_device"].get<bool>());
      EXPECT_NE(r.output.find("is a CPU implementation of Vulkan, not a GPU"), std::string::npos) << r.output;
      EXPECT_FALSE(env["device"]["driver"].get<std::string>().empty());
    }
    ASSERT_EQ(j["results"].size(), 6u) << "three configurations at two sizes";
    for (const auto& row : j["results"]) {
      const std::string what = row["config"].get<std::string>() + " " + std::to_string(row["width"].get<int>());
      EXPECT_EQ(row["timed_frames"], 3) << what;
      const double median = row["ms_median"]["total"].get<double>();
      EXPECT_GT(median, 0.0) << what;
      EXPECT_LE(row["ms_min"]["total"].get<double>(), median) << what;
      EXPECT_GE(row["ms_max"]["total"].get<double>(), median) << what;
      EXPECT_GT(row["memory_bytes_per_pixel"].get<double>(), 0.0) << what;
      const std::string name = row["config"];
      const int height = row["height"];
      // `high` carries its guard band (6% of the height, rounded up); the others none.
      EXPECT_EQ(row["guard_band"], name == "high" ? (height == 36 ? 3 : 4) : 0) << what;
      // The engine's side: the G-buffer over the band, and a second depth pass for the layer's
      // readers (the levels; the accumulating preset reads none).
      const int band = row["guard_band"];
      const int width = row["width"];
      EXPECT_DOUBLE_EQ(row["input_pixels_per_pixel"].get<double>(),
                       static_cast<double>(width + 2 * band) * (height + 2 * band) / (width * height))
          << what;
      EXPECT_EQ(row["depth_layers"], name == "accumulate" ? 1 : 2) << what;
      if (backend == "vulkan") {
        // docs/VULKAN.md, "Dispatches and bytes per frame".
        EXPECT_EQ(row["dispatches"], name == "low" ? 6 : name == "high" ? 4 : 5) << what;
      } else {
        EXPECT_TRUE(row["dispatches"].is_null()) << what;
      }
    }
    // The levels' taps: low takes at most 8 a pixel (at half resolution), high 6 (background
    // pixels take none).
    const auto& low = j["results"][0];
    const auto& high = j["results"][1];
    ASSERT_EQ(low["config"], "low");
    ASSERT_EQ(high["config"], "high");
    EXPECT_LE(low["taps_per_pixel"].get<double>(), 8.0);
    EXPECT_LE(high["taps_per_pixel"].get<double>(), 6.0);
    EXPECT_GT(low["taps_per_pixel"].get<double>(), high["taps_per_pixel"].get<double>());
    EXPECT_NE(r.output.find("accumulate"), std::string::npos) << "the table names each row";
  }
}

}  // namespace
