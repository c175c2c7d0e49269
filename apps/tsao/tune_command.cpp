#include "tune_command.h"

#include <fmt/format.h>

#include "cli_util.h"
#include "harness/run/tune.h"

namespace tsao::cli {
namespace {

// One scene of a list: a built-in name, a glTF file, or FILE@SHOT (a glTF file or built-in
// scene with a shot file).
Status sceneSpecOf(const std::string& item, harness::SourceSpec& spec) {
  if (item.empty()) {
    return Status::error(ErrorCode::InvalidArgument, "an empty scene name in the list");
  }
  const auto at = item.find('@');
  const std::string scene = item.substr(0, at);
  if (at != std::string::npos) {
    spec.shotFile = item.substr(at + 1);
  }
  if (scene.ends_with(".gltf") || scene.ends_with(".glb")) {
    spec.sceneFile = scene;
  } else {
    spec.builtin = scene;
  }
  return {};
}

Status sceneListOf(const char* option, const std::string& text, std::vector<harness::SourceSpec>& out) {
  for (const std::string& item : splitList(text)) {
    harness::SourceSpec spec;
    if (Status st = sceneSpecOf(item, spec); !st) {
      return st.within(fmt::format("{} '{}'", option, text));
    }
    out.push_back(spec);
  }
  return {};
}

Status weightsOf(const std::string& text, harness::TuneWeights& w) {
  for (const std::string& item : splitList(text)) {
    const auto eq = item.find('=');
    const std::string name = item.substr(0, eq);
    double* slot = name == "error"      ? &w.error
                   : name == "flicker"  ? &w.flicker
                   : name == "ghosting" ? &w.ghosting
                                        : nullptr;
    if (eq == std::string::npos || slot == nullptr) {
      return Status::error(
          ErrorCode::InvalidArgument,
          fmt::format("--weights '{}': expected NAME=NUMBER with NAME error, flicker or ghosting", item));
    }
    try {
      std::size_t used = 0;
      *slot = std::stod(item.substr(eq + 1), &used);
      if (used != item.size() - eq - 1) {
        throw std::invalid_argument("junk");
      }
    } catch (const std::exception&) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("--weights '{}': '{}' is not a number", item, item.substr(eq + 1)));
    }
  }
  return {};
}

}  // namespace

CLI::App* addTuneCommand(CLI::App& app, TuneArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "tune",
      "search the temporal filter's constants (and the intensity or GTAO power) for the lowest weighted "
      "error, flicker and ghosting on training scenes, and score the result on held-out scenes "
      "(tune.json, tune.md; docs/TUNING.md)");
  cmd->add_option("--train", a.train, "comma-separated training scenes: built-in names, glTF files, or FILE@SHOT.json")
      ->capture_default_str();
  cmd->add_option("--held-out", a.heldOut, "comma-separated scenes left out of the training (may be empty)")
      ->capture_default_str();
  cmd->add_option("--preset", a.preset, "the configuration the search starts from (`tsao compare --list`)")
      ->capture_default_str();
  cmd->add_option("--set", a.sets, "override a setting of the starting configuration, NAME=VALUE (repeatable)");
  cmd->add_option("--params", a.params,
                  "comma-separated constants to search (default: the similarity constants, then intensity for SAO "
                  "or gtaoPower for GTAO)");
  cmd->add_option("--size", a.size, "frame size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--frames", a.frames, "frames per scene")->capture_default_str();
  cmd->add_option("--truth-every", a.truthEvery, "ray-trace the truth on every Nth frame and the last")
      ->capture_default_str();
  cmd->add_option("--rounds", a.rounds, "passes over the constants; each later one takes half the steps")
      ->capture_default_str();
  cmd->add_option("--weights", a.weights, "the objective's weights, NAME=NUMBER for error, flicker, ghosting")
      ->capture_default_str();
  cmd->add_option("--out", a.out, "output folder")->capture_default_str();
  cmd->add_flag("-q,--quiet", a.quiet, "no line per step");
  return cmd;
}

int runTuneCommand(const TuneArgs& a) {
  harness::TuneOptions o;
  if (Status st = sceneListOf("--train", a.train, o.train); !st) {
    return fail(st.message());
  }
  if (Status st = sceneListOf("--held-out", a.heldOut, o.heldOut); !st) {
    return fail(st.message());
  }
  if (Status st = harness::findPreset(a.preset, o.base); !st) {
    return fail("--preset: " + st.message());
  }
  if (Status st = applySets(a.sets, o.base.settings); !st) {
    return fail(st.message());
  }
  if (!a.sets.empty()) {
    o.base.name += " with --set " + fmt::format("{}", fmt::join(a.sets, " "));
  }
  o.params = splitList(a.params);
  if (Status st = parseSize(a.size, o.width, o.height); !st) {
    return fail(st.message());
  }
  o.frames = a.frames;
  o.truthEvery = a.truthEvery;
  o.rounds = a.rounds;
  if (Status st = weightsOf(a.weights, o.weights); !st) {
    return fail(st.message());
  }
  o.out = a.out;
  if (!a.quiet) {
    o.log = [](const std::string& line) { fmt::print(stderr, "{}\n", line); };
  }
  nlohmann::json result;
  if (Status st = harness::runTune(o, result); !st) {
    return fail(st.message());
  }
  fmt::print("training objective {:.4f} (base 1)", result["objective"]["train"].get<double>());
  if (result["objective"]["held_out"].is_number()) {
    fmt::print(", held-out {:.4f}{}", result["objective"]["held_out"].get<double>(),
               result["held_out_improved"].get<bool>() ? "" : " (not improved: keep the base)");
  }
  fmt::print("\n");
  for (const auto& item : result["changed"].items()) {
    fmt::print("  {} {} -> {}\n", item.key(), item.value()["from"].dump(), item.value()["to"].dump());
  }
  fmt::print("  tune.json  {}\n  tune.md    {}\n", (std::filesystem::path(a.out) / "tune.json").string(),
             (std::filesystem::path(a.out) / "tune.md").string());
  return 0;
}

}  // namespace tsao::cli
