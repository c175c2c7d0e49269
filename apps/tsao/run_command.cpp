#include "run_command.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "harness/run/configurations.h"
#include "harness/run/run.h"

namespace tsao::cli {
namespace {

using harness::RunOptions;

// The run's input, as the options name it: a capture folder, a glTF file, or a built-in scene.
Status toSourceSpec(const CommonArgs& a, harness::SourceSpec& spec) {
  if (Status st = parseDepthOption(a.depth, spec.depth); !st) {
    return st;
  }
  if (!a.capture.empty()) {
    if (!a.scene.empty() || !a.shot.empty()) {
      return Status::error(ErrorCode::InvalidArgument,
                           "--capture reads an engine capture: it cannot be combined with a scene or --shot");
    }
    if (a.depthOption != nullptr && a.depthOption->count() > 0) {
      return Status::error(ErrorCode::InvalidArgument,
                           "--depth applies to scenes; a capture's projection matrices give its depth convention");
    }
    spec.captureDir = a.capture;
    return {};
  }
  setSceneArgument(a.scene, spec);
  spec.shotFile = a.shot;
  return {};
}

// A band the level asked for (a share of the height: a preset's own, or the default level's for
// `tsao run`), at most what a capture holds: the command line did not ask for it, so a capture
// written without it runs with what it has, and says so.
int levelBand(float share, int height, const harness::FrameSource& source, const std::string& what) {
  int band = harness::bandFor(share, height);
  if (const auto held = source.fixedGuardBand(); held && band > *held) {
    fmt::print(stderr,
               "tsao: note: {} runs with the capture's guard band of {} pixels rather than its own {} (write the "
               "capture with `tsao capture --band {}`)\n",
               what, *held, band, band);
    band = *held;
  }
  return band;
}

// Says when settings would read a second layer the source does not hold: they run on one layer.
void noteMissingLayer(const Settings& s, const harness::FrameSource& source, const std::string& what) {
  if (harness::ConfigEffect::usesLayer(s) && !source.hasSecondLayer()) {
    fmt::print(stderr,
               "tsao: note: {} runs on one depth layer: the capture holds no second layer for layerTaps or "
               "layerThickness to read (write one with `tsao capture --layer-separation M`)\n",
               what);
  }
}

// Options from the arguments and the opened source (its size, frame count and radius when the
// arguments leave them out).
Status toOptions(const CommonArgs& a, const harness::FrameSource& source, RunOptions& o) {
  if (Status st = parseSize(a.size, o.width, o.height); !st) {
    return st;
  }
  if (const auto size = source.fixedSize(); size && a.sizeOption->count() == 0) {
    o.width = size->x;
    o.height = size->y;
  }
  o.frames = a.frames;
  if (a.framesOption->count() == 0 && source.defaultFrameCount() > 0) {
    o.frames = source.defaultFrameCount();
  }
  o.backend.backend = a.backend;
  o.out = a.out;
  o.referenceTaps = a.referenceTaps;
  o.referenceEvery = a.referenceEvery;
  o.writeImages = !a.noImages;
  o.writeExr = a.exr;
  o.writeHtml = !a.noHtml;
  o.truthRays = a.truthRays;
  o.truthEvery = a.truthEvery;
  o.progress = !a.quiet;
  o.backend.inputNormals = a.inputNormals;
  o.backend.movingMask = !a.noMask;
  o.backend.device = a.device;
  o.backend.validation = a.validation;
  if (const auto radius = source.effectRadius()) {
    o.settings.radius = *radius;  // the shot's; --set still wins
  }
  if (Status st = applySets(a.sets, o.settings); !st) {
    return st;
  }
  if (!(a.layerSeparation > 0.0f && a.layerSeparation <= 10.0f)) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("--layer-separation {}: must be in (0, 10] scene units", a.layerSeparation));
  }
  o.layerSeparation = a.layerSeparation;
  if (a.band >= 0) {
    if (Status st = harness::checkGuardBand(a.band, o.width, o.height, "--band"); !st) {
      return st;
    }
    o.band = a.band;
  } else if (a.band != -1) {
    return harness::checkGuardBand(a.band, o.width, o.height, "--band");
  } else {
    o.band = levelBand(qualityBandShare(Quality::High), o.height, source, "the run");
  }
  return harness::checkRunOptions(o);
}

std::string number(const nlohmann::json& v, const char* format = "{:.4f}") {
  return v.is_number() ? fmt::format(fmt::runtime(format), v.get<double>()) : std::string("-");
}

void printComparison(const nlohmann::json& comparison) {
  fmt::print("{:<26} {:>7} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6} {:>6}\n", "configuration",
             "taps/px", "ms/frame", "rmse_conv", "rmse_rt", "rmse_vis", "flicker", "stability", "young_err", "ghosting",
             "disocc", "far_err", "conv", "lag");
  for (const auto& c : comparison["configs"]) {
    const auto& s = c["summary"];
    fmt::print("{:<26} {:>7} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6} {:>6}\n",
               c["name"].get<std::string>(), number(s["taps_per_pixel"], "{:.2f}"), number(s["ms_per_frame"], "{:.2f}"),
               number(s["rmse_converged"]), number(s["rmse_raytraced"]), number(s["rmse_raytraced_visibility"]),
               number(s["flicker"]), number(s["stability"]), number(s["young_error"]), number(s["ghosting"]),
               number(s["disocclusion_error"]), number(s["far_error"]), number(s["convergence_frames"], "{:.1f}"),
               number(s["lag"], "{:.3f}"));
  }
}

// Where the run's time went, and the references' throughput (report.json, harness_seconds).
void printHarnessTimes(const nlohmann::json& report) {
  const auto& h = report["harness_seconds"];
  auto mega = [](const nlohmann::json& v, const char* what) {
    return v.is_number() ? fmt::format("{:.0f} M {}/s", v.get<double>() / 1e6, what) : std::string("none");
  };
  fmt::print(
      "  harness seconds         {:.1f} in all: g-buffer {:.1f}, reference {:.1f} ({}), truth {:.1f} ({}), "
      "masks {:.1f}, effect {:.1f}, other metrics {:.1f}, images {:.1f}\n",
      h["frames"].get<double>(), h["gbuffer"].get<double>(), h["reference"].get<double>(),
      mega(report["reference_taps_per_second"], "taps"), h["truth"].get<double>(),
      mega(report["truth_rays_per_second"], "rays"), h["masks"].get<double>(), h["effect"].get<double>(),
      h["metrics_other"].get<double>(), h["images"].get<double>());
}

int runAndSummarize(const RunOptions& o, harness::FrameSource& source) {
  nlohmann::json report;
  nlohmann::json comparison;
  if (Status st = harness::runSequence(o, source, report, comparison); !st) {
    return fail(st.message());
  }
  const std::string scene = report["scene"].get<std::string>();
  for (const auto& [metric, why] : report["unavailable_metrics"].items()) {
    fmt::print("note: no {}: {}\n", metric, why.get<std::string>());
  }
  if (comparison["configs"].size() > 1) {
    fmt::print("scene {} {}x{}, {} frames, backend {} ({})\n", scene, o.width, o.height, o.frames, o.backend.backend,
               report["device"].get<std::string>());
    printComparison(comparison);
    printHarnessTimes(report);
    fmt::print("  comparison              {}\n", (o.out / "compare.json").string());
    fmt::print("  report of '{}'        {}\n", comparison["configs"][0]["name"].get<std::string>(),
               (o.out / "report.json").string());
    if (o.writeImages) {
      fmt::print("  frames and preview      {}\n", (o.out / "preview.png").string());
    }
    if (o.writeHtml) {
      fmt::print("  report page             {}   (open it in a browser)\n", (o.out / "report.html").string());
    }
    return 0;
  }
  const auto& s = report["summary"];
  fmt::print("scene {} {}x{}, {} frames, backend {} ({})\n", scene, o.width, o.height, o.frames, o.backend.backend,
             report["device"].get<std::string>());
  fmt::print("  taps per pixel          {:.2f}\n", s["taps_per_pixel"].get<double>());
  fmt::print("  effect ms per frame     {:.2f} ({})\n", s["ms_per_frame"].get<double>(),
             report["timing"].get<std::string>());
  fmt::print("  RMSE vs converged       {} (raw single frame {}), frames {}+, every {}\n", number(s["rmse_converged"]),
             number(s["rmse_raw_converged"]), s["rmse_first_frame"].get<int>(), o.referenceEvery);
  fmt::print("  RMSE vs ray-traced      {} (obscurance), {} (visibility)\n", number(s["rmse_raytraced"]),
             number(s["rmse_raytraced_visibility"]));
  fmt::print("  flicker {}, ghosting {}, disocclusion error {}, convergence frames {}\n", number(s["flicker"]),
             number(s["ghosting"]), number(s["disocclusion_error"]), number(s["convergence_frames"], "{:.1f}"));
  fmt::print("  under motion            stability {}, young error {} (ages 0 / 1: {} / {}), lag {}\n",
             number(s["stability"]), number(s["young_error"]), number(s["young_error_age0"]),
             number(s["young_error_age1"]), number(s["lag"], "{:.3f}"));
  if (!s["far_error"].is_null()) {
    fmt::print("  far from movers         error {}, history weight {}\n", number(s["far_error"]),
               number(s["far_history_weight"], "{:.3f}"));
  }
  printHarnessTimes(report);
  fmt::print("  report                  {}\n", (o.out / "report.json").string());
  if (o.writeHtml) {
    fmt::print("  report page             {}\n", (o.out / "report.html").string());
  }
  if (o.writeImages) {
    fmt::print("  preview                 {}\n", (o.out / "preview.png").string());
  }
  if (o.writeExr) {
    fmt::print("  AO as EXR               {}\n", (o.out / "ao_exr").string());
  }
  return 0;
}

}  // namespace

void addCommon(CLI::App* app, CommonArgs& a, const std::string& defaultSize, int defaultFrames,
               const std::string& defaultOut, int defaultTruthEvery) {
  a.size = defaultSize;
  a.frames = defaultFrames;
  a.out = defaultOut;
  a.truthEvery = defaultTruthEvery;
  a.sizeOption =
      app->add_option("--size", a.size, "frame size WIDTHxHEIGHT (a capture: its own size)")->capture_default_str();
  a.framesOption =
      app->add_option("--frames", a.frames, "number of frames (default: the shot's or the capture's, else this)")
          ->capture_default_str();
  app->add_option("--backend", a.backend, "effect backend: cpu or vulkan")->capture_default_str();
  app->add_option("--device", a.device, "Vulkan device index from `tsao info` (default: the first suitable)");
  app->add_flag("--validation", a.validation, "run Vulkan with the validation layers; any message fails the run");
  app->add_option("--set", a.sets, "override a setting, NAME=VALUE (repeatable; see `tsao settings`)");
  app->add_option("--out", a.out, "output folder")->capture_default_str();
  a.depthOption = app->add_option("--depth", a.depth,
                                  "scenes: the G-buffer's depth convention: standard, reversed, reversed-infinite")
                      ->capture_default_str();
  app->add_option("--reference-taps", a.referenceTaps, "taps of the converged reference")->capture_default_str();
  app->add_option("--reference-every", a.referenceEvery,
                  "compute the reference (and score RMSE) on every Nth frame and the last; flicker, "
                  "ghosting and disocclusion error need 1")
      ->capture_default_str();
  app->add_option("--truth-rays", a.truthRays,
                  "rays per pixel of the ray-traced ground truth (a multiple of 8, >= 256)")
      ->capture_default_str();
  app->add_option("--truth-every", a.truthEvery, "ray-trace the ground truth on every Nth frame and the last; 0: never")
      ->capture_default_str();
  app->add_flag("--no-html", a.noHtml, "do not write report.html");
  app->add_flag("--no-images", a.noImages, "no PNG frames or debug views (the reports are still written)");
  app->add_flag("--exr", a.exr, "also write the output AO of every frame as 32-bit float EXR (ao_exr/)");
  app->add_flag("--normals", a.inputNormals, "give the effect the G-buffer's normals (default: from depth)");
  app->add_flag("--no-mask", a.noMask, "withhold the moving mask: the moving bit comes from motion vectors");
  app->add_flag("-q,--quiet", a.quiet, "no progress bar");
  app->add_option("--layer-separation", a.layerSeparation,
                  "the second depth layer (rendered for settings layerTaps, layerThickness): the nearest surface "
                  "at least this far behind the visible one, scene units, (0, 10]")
      ->capture_default_str();
  app->add_option("--band", a.band,
                  "guard band: render N pixels of depth beyond the output on every side, which the taps read "
                  "(every configuration; default: each preset's own, and for `tsao run` the default level's, 6% "
                  "of the height; a capture gives at most the band it holds)");
}

// --scene, --shot and --capture: where a run's frames come from.
void addSource(CLI::App* app, CommonArgs& a, bool withCapture) {
  app->add_option(
      "--scene", a.scene,
      "built-in scene (hall, corner, rolling-ball, disocclusion, close-pass, still-cut, thin) or a glTF 2.0 file "
      "(.gltf, .glb); default: hall");
  app->add_option("--shot", a.shot, "shot file (JSON, docs/INPUTS.md): camera, cuts, frames, props, movers, scale");
  if (withCapture) {
    app->add_option("--capture", a.capture, "an engine capture folder (docs/INPUTS.md) instead of a scene");
  }
}

// Opens the source the arguments name; the error names it.
Status openSource(const CommonArgs& a, std::unique_ptr<harness::FrameSource>& source) {
  harness::SourceSpec spec;
  if (Status st = toSourceSpec(a, spec); !st) {
    return st;
  }
  return harness::openFrameSource(spec, source);
}

void addRunCommands(CLI::App& app, RunCommands& c) {
  c.demo =
      app.add_subcommand("demo",
                         "run tsao's defaults, the article's configuration and plain SAO on the built-in scene 'hall' "
                         "(or --scene FILE.glb) and write report.html, report.json, compare.json, frames and debug "
                         "views");
  // The hall's whole 96-frame path (dolly, fast pan, cut, orbit) with the reference on every
  // frame and the truth on every 24th, at 480x270: a seventh of the time of 1280x720 with
  // every report section (docs/log/PERFORMANCE.md, "tsao demo"); --full for 1280x720.
  addCommon(c.demo, c.demoArgs, "480x270", 96, "tsao-demo", 24);
  addSource(c.demo, c.demoArgs, false);
  c.demo->add_flag("--full", c.demoFull, "1280x720 (as the demo was before 2026-12-16); --size still wins");

  c.run = app.add_subcommand("run", "run the effect with chosen settings on a scene, a glTF file or an engine capture");
  c.run->add_option("scene", c.runArgs.scene, "built-in scene name or glTF file (the same as --scene)");
  addCommon(c.run, c.runArgs, "640x360", 32, "tsao-run", 8);
  c.run->add_option("--preset", c.runArgs.preset,
                    "start from a preset's settings and guard band (`tsao compare --list`), then apply --set; "
                    "default: the defaults");
  addSource(c.run, c.runArgs, true);

  c.compare =
      app.add_subcommand("compare",
                         "run several configurations on the same frames of a scene, glTF file or capture and compare "
                         "their cost, error, flicker and ghosting (compare.json, report.html)");
  addCommon(c.compare, c.compareArgs, "640x360", 64, "tsao-compare", 16);
  addSource(c.compare, c.compareArgs, true);
  c.compare->add_option("--presets", c.presets,
                        "comma-separated presets, or 'all' (default: default,seed,sao,seed-no-temporal; `tsao compare "
                        "--list` names them all)");
  c.compare->add_flag("--list", c.listPresets, "list the presets and what each changes, then exit");
}

int runRunCommands(RunCommands& c) {
  if (c.compare->parsed() && c.listPresets) {
    const nlohmann::json defaults = harness::settingsJson(tsao::Settings{});
    for (const auto& p : harness::comparePresets()) {
      std::vector<std::string> changes;
      const nlohmann::json values = harness::settingsJson(p.settings);
      for (const auto& item : values.items()) {
        if (defaults[item.key()] != item.value()) {
          const nlohmann::json& v = item.value();
          changes.push_back(item.key() + "=" + (v.is_string() ? v.get<std::string>() : v.dump()));
        }
      }
      if (p.bandShare > 0.0f) {
        changes.push_back(fmt::format("guard band {:.0f}% of the height", 100.0f * p.bandShare));
      }
      fmt::print("{:<26} {}\n", p.name, changes.empty() ? "the defaults" : fmt::format("{}", fmt::join(changes, " ")));
    }
    return 0;
  }

  if (c.demo->parsed() && c.demoFull && c.demoArgs.sizeOption->count() == 0) {
    c.demoArgs.size = "1280x720";
  }
  const bool isDemo = c.demo->parsed();
  const CommonArgs& args = isDemo ? c.demoArgs : c.compare->parsed() ? c.compareArgs : c.runArgs;
  std::unique_ptr<harness::FrameSource> source;
  if (Status st = openSource(args, source); !st) {
    return fail(st.message());
  }
  RunOptions options;
  if (Status st = toOptions(args, *source, options); !st) {
    return fail(st.message());
  }
  std::vector<std::string> chosen;
  if (isDemo) {
    // The demo's report: tsao's defaults against the article's configuration and plain SAO.
    chosen = {"default", "seed", "sao"};
  } else if (!c.compare->parsed() && !args.preset.empty()) {
    chosen = {args.preset};  // `tsao run --preset`: one configuration
  } else if (c.compare->parsed()) {
    chosen = splitList(c.presets);
    if (c.presets.empty()) {
      chosen = {"default", "seed", "sao", "seed-no-temporal"};  // the library against the article and SAO
    } else if (chosen.size() == 1 && chosen.front() == "all") {
      chosen.clear();
      for (const auto& p : harness::comparePresets()) {
        if (args.backend == "vulkan" && p.settings.blurHistory) {
          fmt::print(stderr, "tsao: note: preset '{}' left out: the Vulkan backend has no blurred history\n", p.name);
          continue;
        }
        chosen.push_back(p.name);
      }
    }
  }
  for (const std::string& name : chosen) {
    harness::NamedConfig config;
    if (Status st = harness::findPreset(name, config); !st) {
      return fail((c.compare->parsed() ? "--presets: " : "--preset: ") + st.message());
    }
    if (const auto radius = source->effectRadius()) {
      config.settings.radius = *radius;  // the shot's radius, under --set
    }
    // --set applies on top of every preset.
    if (Status st = applySets(args.sets, config.settings); !st) {
      return fail(st.message());
    }
    if (Status st = config.settings.validate(); !st) {
      return fail(fmt::format("preset '{}' with --set: {}", name, st.message()));
    }
    config.band = args.band >= 0
                      ? args.band  // --band: every preset
                      : levelBand(config.bandShare, options.height, *source, fmt::format("preset '{}'", name));
    noteMissingLayer(config.settings, *source, fmt::format("preset '{}'", name));
    if (Status st =
            harness::checkGuardBand(config.band, options.width, options.height, fmt::format("preset '{}'", name));
        !st) {
      return fail(st.message());
    }
    options.configs.push_back(config);
  }
  if (options.configs.empty()) {
    noteMissingLayer(options.settings, *source, "the run");
  }
  if (Status st = harness::checkRunOptions(options); !st) {
    return fail(st.message());
  }
  return runAndSummarize(options, *source);
}

}  // namespace tsao::cli
