// The tsao command's inputs, run as a user would: scene files, shots and captures it reads,
// and one clear error and a non-zero exit for every bad argument, file or folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "test_dirs.h"

namespace {

namespace fs = std::filesystem;
using tsao::test::CliRun;
using tsao::test::freshDir;
using tsao::test::readJson;
using tsao::test::runTsao;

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
      {"run hall --size 64x36 --band 40 --out OUT", "--band: a guard band of 40 pixels is out of range"},
      {"run hall --band -3 --out OUT", "a guard band of -3 pixels"},
      {"compare --size 64x36 --presets default --band 2000 --out OUT", "[0, 1024]"},
      {"run hall --layer-separation 0 --out OUT", "--layer-separation 0: must be in (0, 10]"},
      {"capture hall --size 64x36 --band 99 --out OUT", "--band: a guard band of 99 pixels"},
      {"run hall --preset accumulat --out OUT", "--preset: preset 'accumulat' is not known; did you mean accumulate"},
      {"compare --presets hihg --out OUT", "did you mean high?"},
      {"capture hall --preset nosuch --out OUT", "--preset: preset 'nosuch' is not known"},
      {"bench --size 0x36 --json OUT/b.json", "size 0x36"},
      {"bench --size 20000x36 --json OUT/b.json", "--size 20000x36: each side must be in [1, 16384]"},
      {"bench --levels hihg --json OUT/b.json", "--levels: 'hihg' is not a quality level"},
      {"bench --presets accumulat --json OUT/b.json", "did you mean accumulate"},
      {"bench --device 99 --size 32x32 --frames 1 --json OUT/b.json", "device 99 does not exist"},
      {"bench --backend metal --json OUT/b.json", "--backend 'metal': expected cpu or vulkan"},
      {"bench --frames 0 --json OUT/b.json", "--frames 0: must be in [1, 100000]"},
      {"bench --size 32x32 --frames 1 --json /proc/tsao-forbidden/b.json", "--json: "},
  };
  expectOneClearError(cases, "cli_bad_args");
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
      {"view --headless --size 64x36 --band 37 --out OUT", "--band: a guard band of 37 pixels"},
      {"view --headless --layer-separation -1 --out OUT", "--layer-separation -1: must be in [0, 10]"},
  };
  expectOneClearError(cases, "cli_view_bad");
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

// A capture with a guard band, compared on both backends with and without the band: each
// configuration says its band, and the capture refuses a wider band and a second layer by name.
// `tsao run --preset` runs one preset, its settings and its guard band, with --set applied after
// it; `tsao capture --preset` writes the band and the second layer the preset reads.
TEST(Cli, PresetsReachRunAndCaptureWithSetAfterThem) {
  const fs::path dir = freshDir("cli_presets");
  const std::string common = "--frames 3 --size 64x36 --truth-every 0 --no-images --no-html -q --out ";
  CliRun r = runTsao("run hall --preset accumulate --set historyFrames=8 " + common + (dir / "acc").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json acc = readJson(dir / "acc" / "report.json");
  EXPECT_EQ(acc["configuration"], "accumulate");
  EXPECT_EQ(acc["settings"]["temporalFilter"], "accumulate");
  EXPECT_EQ(acc["settings"]["historyFrames"], 8) << "--set after the preset";
  EXPECT_EQ(acc["settings"]["cubicHistory"], true) << "the preset's own change";
  for (const auto& [preset, band] : {std::pair{"high", 3}, std::pair{"default-2026-12", 0}}) {
    const fs::path out = dir / preset;
    r = runTsao(std::string("run hall --preset ") + preset + " " + common + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(readJson(out / "compare.json")["configs"][0]["guard_band"], band) << preset;
  }
  r = runTsao("capture hall --preset high --frames 2 --size 64x36 -q --out " + (dir / "cap").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json cap = readJson(dir / "cap" / "capture.json");
  EXPECT_EQ(cap["guard_band"], 3);
  EXPECT_EQ(cap["second_layer"], true);
  r = runTsao("capture hall --preset high --band 0 --layer-separation 0 --frames 2 --size 64x36 -q --out " +
              (dir / "cap0").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json cap0 = readJson(dir / "cap0" / "capture.json");
  EXPECT_EQ(cap0["guard_band"], 0) << "--band wins";
  EXPECT_EQ(cap0["second_layer"], false) << "--layer-separation wins";
}

TEST(Cli, ACaptureWithABandRunsBandedAndBandlessAndRefusesWhatItLacks) {
  const fs::path dir = freshDir("cli_capture_band");
  CliRun r = runTsao("capture hall --frames 3 --size 64x36 --band 4 -q --out " + (dir / "cap").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string cap = (dir / "cap").string();
  for (const char* backend : {"cpu", "vulkan --validation"}) {
    const fs::path out = dir / (std::string("cmp_") + (backend[0] == 'c' ? "cpu" : "vulkan"));
    r = runTsao("compare --capture " + cap + " --presets default-2026-12,default-band --backend " + backend +
                " --no-images --no-html -q --out " + out.string());
    ASSERT_EQ(r.code, 0) << backend << "\n" << r.output;
    const nlohmann::json j = readJson(out / "compare.json");
    EXPECT_EQ(j["configs"][0]["guard_band"], 0);
    EXPECT_EQ(j["configs"][1]["guard_band"], 3);  // 6% of 36, rounded up
    EXPECT_EQ(j["width"], 64);
  }
  // --band asks for the band: a capture that lacks it refuses.
  r = runTsao("run --capture " + cap + " --band 5 -q --out " + (dir / "wide").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("holds a guard band of 4 pixels"), std::string::npos) << r.output;
  // A level's own band and layer are what the capture holds, and the run says so: the default
  // level wants 3 pixels of band here and a layer, and this capture has 4 pixels and no layer; a
  // capture with no band runs without one.
  ASSERT_EQ(runTsao("capture hall --frames 3 --size 64x36 -q --out " + (dir / "plain").string()).code, 0);
  for (const auto& [from, band] : {std::pair{cap, 3}, std::pair{(dir / "plain").string(), 0}}) {
    const fs::path out = dir / ("level_" + std::to_string(band));
    r = runTsao("compare --capture " + from + " --presets default -q --no-images --no-html --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("preset 'default' runs on one depth layer"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("guard band of 0 pixels rather") != std::string::npos, band == 0) << r.output;
    const nlohmann::json j = readJson(out / "compare.json");
    EXPECT_EQ(j["configs"][0]["guard_band"], band);
    EXPECT_EQ(j["configs"][0]["second_layer"], false);
  }
}

// A configuration whose settings use the second layer is handed one on both backends: its error
// against the truth moves away from the one-layer twin's by the same amount on each.
TEST(Cli, TheSecondLayerReachesTheEffectOnBothBackends) {
  const fs::path dir = freshDir("cli_layer_backends");
  double layered[2] = {0, 0};
  double plain[2] = {0, 0};
  for (int b = 0; b < 2; ++b) {
    const fs::path out = dir / (b == 0 ? "cpu" : "vulkan");
    CliRun r = runTsao(
        std::string("compare --size 160x90 --frames 6 --truth-every 3 --presets bitmask,bitmask-layer-taps ") +
        "--backend " + (b == 0 ? "cpu" : "vulkan --validation") + " --no-images --no-html -q --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const nlohmann::json j = readJson(out / "compare.json");
    EXPECT_EQ(j["configs"][0]["second_layer"], false);
    EXPECT_EQ(j["configs"][1]["second_layer"], true);
    plain[b] = j["configs"][0]["summary"]["rmse_raytraced_visibility"].get<double>();
    layered[b] = j["configs"][1]["summary"]["rmse_raytraced_visibility"].get<double>();
  }
  for (int b = 0; b < 2; ++b) {
    EXPECT_LT(layered[b], 0.97 * plain[b]) << (b == 0 ? "cpu" : "vulkan") << ": the layer's taps add occlusion";
  }
  // The backends agree within their parity (measured: 0.3% apart).
  EXPECT_NEAR(layered[1], layered[0], 0.02 * layered[0]);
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

TEST(Cli, UnwritableOutputFolderIsAnError) {
  CliRun r = runTsao("run hall --frames 1 --size 32x32 -q --out /proc/tsao-cannot-write");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("cannot create output folder"), std::string::npos) << r.output;
}

}  // namespace
