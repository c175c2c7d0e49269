#include "bench_command.h"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include <fmt/format.h>

#include "cli_util.h"
#include "harness/io/file_bytes.h"
#include "harness/io/progress.h"
#include "harness/run/bench.h"

namespace tsao::cli {
namespace {

// The quality levels' names (tsao::qualityName), lowest first.
std::vector<std::string> levelNames() {
  std::vector<std::string> names;
  for (Quality q : {Quality::Low, Quality::Medium, Quality::High, Quality::Ultra}) {
    names.emplace_back(qualityName(q));
  }
  return names;
}

// The configurations --levels and --presets name (the four levels when neither is given).
Status chosenConfigs(const BenchArgs& a, std::vector<harness::NamedConfig>& out) {
  const std::vector<std::string> levels = levelNames();
  std::vector<std::string> names;
  for (const std::string& l : splitList(a.levels)) {
    if (std::find(levels.begin(), levels.end(), l) == levels.end()) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("--levels: '{}' is not a quality level ({})", l, fmt::join(levels, ", ")));
    }
    names.push_back(l);
  }
  for (const std::string& p : splitList(a.presets)) {
    names.push_back(p);
  }
  if (names.empty()) {
    names = levels;
  }
  for (const std::string& n : names) {
    harness::NamedConfig c;
    if (Status st = harness::findPreset(n, c); !st) {
      return Status::error(ErrorCode::InvalidArgument, (a.levels.empty() ? "--presets: " : "") + st.message());
    }
    for (const harness::NamedConfig& d : out) {
      if (d.name == n) {
        return Status::error(ErrorCode::InvalidArgument, fmt::format("configuration '{}' is given twice", n));
      }
    }
    out.push_back(c);
  }
  return {};
}

}  // namespace

CLI::App* addBenchCommand(CLI::App& app, BenchArgs& a) {
  CLI::App* b = app.add_subcommand(
      "bench",
      "time each quality level (or preset) on your device: per-pass medians and spread, taps, dispatches and "
      "memory per pixel, the device, its driver and the compiler (GPU timestamps on Vulkan)");
  b->add_option("scene", a.source.scene, "built-in scene name or glTF file (the same as --scene)");
  b->add_option("--backend", a.backend, "cpu or vulkan")->capture_default_str();
  b->add_option("--device", a.device,
                "Vulkan device index (`tsao info`; default: the first GPU tsao can use, else a CPU implementation, "
                "which the output names)");
  b->add_option("--size", a.sizes, "frame size WIDTHxHEIGHT, repeatable (default 1920x1080)");
  b->add_option("--levels", a.levels, "comma-separated quality levels: low, medium, high, ultra (default: all four)");
  b->add_option("--presets", a.presets, "comma-separated presets (`tsao compare --list`), measured after the levels");
  b->add_option("--frames", a.frames, "timed frames per configuration and size")->capture_default_str();
  b->add_option("--warmup", a.warmup, "frames rendered before the timed ones")->capture_default_str();
  b->add_option("--json", a.json, "also write the results as JSON to this file (README.md, \"tsao bench\")");
  b->add_flag("-q,--quiet", a.quiet, "no progress bar");
  addSource(b, a.source, true);
  return b;
}

int runBenchCommand(BenchArgs& a) {
  harness::BenchOptions o;
  if (a.backend != "cpu" && a.backend != "vulkan") {
    return fail(fmt::format("--backend '{}': expected cpu or vulkan", a.backend));
  }
  o.backend.backend = a.backend;
  o.backend.device = a.device;
  if (a.device < -1) {
    return fail(fmt::format("--device {}: expected an index from `tsao info`", a.device));
  }
  if (a.sizes.empty()) {
    a.sizes = {"1920x1080"};
  }
  for (const std::string& s : a.sizes) {
    int w = 0;
    int h = 0;
    if (Status st = parseSize(s, w, h); !st) {
      return fail(st.message());
    }
    o.sizes.emplace_back(w, h);
  }
  o.frames = a.frames;
  o.warmup = a.warmup;
  if (Status st = chosenConfigs(a, o.configs); !st) {
    return fail(st.message());
  }
  if (Status st = harness::checkBenchOptions(o); !st) {
    return fail(st.message());
  }
  // The JSON's folder is made, and the file written once, before the measurement: a path that
  // cannot be written fails now, not after the run.
  if (!a.json.empty()) {
    std::error_code ec;
    const std::filesystem::path parent = std::filesystem::path(a.json).parent_path();
    if (!parent.empty()) {
      std::filesystem::create_directories(parent, ec);
    }
    if (Status st = harness::writeFileText(a.json, "{}\n"); !st) {
      return fail("--json: " + st.message());
    }
  }
  std::unique_ptr<harness::FrameSource> source;
  if (Status st = openSource(a.source, source); !st) {
    return fail(st.message());
  }
  if (const auto fixed = source->fixedSize()) {
    for (const glm::ivec2 s : o.sizes) {
      if (s != *fixed) {
        return fail(fmt::format("--size {}x{}: the capture's frames are {}x{}", s.x, s.y, fixed->x, fixed->y));
      }
    }
  }
  const int total = (o.warmup + o.frames) * static_cast<int>(o.sizes.size());
  harness::Progress progress("bench", total, !a.quiet);
  nlohmann::json bench;
  if (Status st = harness::runBench(o, *source, bench, [&progress](int done, int) { progress.update(done); }); !st) {
    return fail(st.message());
  }
  progress.finish();
  const nlohmann::json& env = bench["environment"];
  const nlohmann::json& device = env["device"];
  fmt::print("device: {} ({}; driver {}), backend {}, {}, built with {}\n", device["name"].get<std::string>(),
             device["type"].get<std::string>(), device["driver"].get<std::string>(), env["backend"].get<std::string>(),
             env["timing"].get<std::string>(), env["compiler"].get<std::string>());
  if (a.backend == "vulkan" && env["software_device"].get<bool>()) {
    fmt::print(
        "note: {} is a CPU implementation of Vulkan, not a GPU: these times say what it costs there, not on a GPU "
        "(pick a GPU with --device; `tsao info` lists them)\n",
        device["name"].get<std::string>());
  }
  fmt::print("scene {}, {} warm-up and {} timed frames each; medians in ms, spread = min-max of the total\n\n",
             bench["scene"].get<std::string>(), o.warmup, o.frames);
  fmt::print("{}", harness::benchTable(bench));
  if (!a.json.empty()) {
    if (Status st = harness::writeFileText(a.json, bench.dump(2) + "\n"); !st) {
      return fail(st.message());
    }
    fmt::print("\nJSON: {}\n", a.json);
  }
  return 0;
}

}  // namespace tsao::cli
