// The tsao command: `tsao demo` runs the main job on the built-in scene (or a glTF file);
// `tsao run` runs a chosen scene, glTF file or engine capture and configuration; `tsao compare`
// runs several configurations on the same frames; `tsao capture` writes a capture folder from a
// scene; `tsao tune` searches the temporal constants on training scenes and scores them on
// held-out ones; `tsao settings` lists every setting with its default and range.
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "cli_util.h"
#include "harness/sources/capture_source.h"
#include "tune_command.h"
#if TSAO_HAS_VIEWER
#include "view_command.h"
#endif
#include "harness/run/run.h"
#ifdef TSAO_HAS_VULKAN
#include "harness/vulkan/vulkan_device.h"
#endif

namespace {

using tsao::Status;
using tsao::cli::applySets;
using tsao::cli::fail;
using tsao::cli::parseSize;
using tsao::harness::RunOptions;

struct CommonArgs {
  std::string size;
  int frames = 0;
  std::string backend = "cpu";
  std::vector<std::string> sets;
  std::string out;
  std::string depth = "standard";
  int referenceTaps = 256;
  int referenceEvery = 1;
  bool noImages = false;
  bool quiet = false;
  bool inputNormals = false;
  bool noMask = false;
  int device = -1;
  bool validation = false;
  int truthRays = 256;
  int truthEvery = 8;
  bool noHtml = false;
  bool exr = false;
  std::string scene;    // built-in name or .gltf/.glb file
  std::string shot;     // shot file
  std::string capture;  // capture folder
  // Which options were given (their defaults depend on the source).
  const CLI::Option* sizeOption = nullptr;
  const CLI::Option* framesOption = nullptr;
  const CLI::Option* depthOption = nullptr;
};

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
}

// The run's input, as the options name it: a capture folder, a glTF file, or a built-in scene.
Status toSourceSpec(const CommonArgs& a, tsao::harness::SourceSpec& spec) {
  if (Status st = tsao::cli::parseDepthOption(a.depth, spec.depth); !st) {
    return st;
  }
  if (!a.capture.empty()) {
    if (!a.scene.empty() || !a.shot.empty()) {
      return Status::error("--capture reads an engine capture: it cannot be combined with a scene or --shot");
    }
    if (a.depthOption != nullptr && a.depthOption->count() > 0) {
      return Status::error("--depth applies to scenes; a capture's projection matrices give its depth convention");
    }
    spec.captureDir = a.capture;
    return {};
  }
  tsao::cli::setSceneArgument(a.scene, spec);
  spec.shotFile = a.shot;
  return {};
}

// Options from the arguments and the opened source (its size, frame count and radius when the
// arguments leave them out).
Status toOptions(const CommonArgs& a, const tsao::harness::FrameSource& source, RunOptions& o) {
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
  return tsao::harness::checkRunOptions(o);
}

std::string number(const nlohmann::json& v, const char* format = "{:.4f}") {
  return v.is_number() ? fmt::format(fmt::runtime(format), v.get<double>()) : std::string("-");
}

void printComparison(const nlohmann::json& comparison) {
  fmt::print("{:<26} {:>7} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6}\n", "configuration", "taps/px",
             "ms/frame", "rmse_conv", "rmse_rt", "rmse_vis", "flicker", "ghosting", "disocc", "far_err", "conv");
  for (const auto& c : comparison["configs"]) {
    const auto& s = c["summary"];
    fmt::print("{:<26} {:>7} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6}\n", c["name"].get<std::string>(),
               number(s["taps_per_pixel"], "{:.2f}"), number(s["ms_per_frame"], "{:.2f}"), number(s["rmse_converged"]),
               number(s["rmse_raytraced"]), number(s["rmse_raytraced_visibility"]), number(s["flicker"]),
               number(s["ghosting"]), number(s["disocclusion_error"]), number(s["far_error"]),
               number(s["convergence_frames"], "{:.1f}"));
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

int runAndSummarize(const RunOptions& o, tsao::harness::FrameSource& source) {
  nlohmann::json report;
  nlohmann::json comparison;
  if (Status st = tsao::harness::runSequence(o, source, report, comparison); !st) {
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

int printInfo(int chosen) {
#ifdef TSAO_HAS_VULKAN
  std::vector<tsao::harness::VulkanDeviceInfo> devices;
  if (Status st = tsao::harness::listVulkanDevices(devices); !st) {
    return fail(st.message());
  }
  if (chosen >= static_cast<int>(devices.size())) {
    return fail(fmt::format("--device {}: only {} Vulkan device(s) found", chosen, devices.size()));
  }
  int used = chosen;
  for (int i = 0; used < 0 && i < static_cast<int>(devices.size()); ++i) {
    used = devices[static_cast<std::size_t>(i)].suitable ? i : -1;
  }
  fmt::print("Vulkan devices:\n");
  for (std::size_t i = 0; i < devices.size(); ++i) {
    const auto& d = devices[i];
    fmt::print("  {} {} {:<40} {:<15} Vulkan {}.{}  {}\n", static_cast<int>(i) == used ? "*" : " ", i, d.name, d.type,
               VK_API_VERSION_MAJOR(d.apiVersion), VK_API_VERSION_MINOR(d.apiVersion),
               d.suitable ? "usable" : "not usable: " + d.whyNot);
  }
  if (used < 0 || !devices[static_cast<std::size_t>(used)].suitable) {
    return fail("no usable Vulkan device (tsao needs Vulkan 1.2 and VK_KHR_push_descriptor)");
  }
  fmt::print("tsao --backend vulkan uses device {} ({}); choose another with --device N\n", used,
             devices[static_cast<std::size_t>(used)].name);
  return 0;
#else
  (void)chosen;
  return fail("this build of tsao has no Vulkan backend (configure with -DTSAO_VULKAN=ON)");
#endif
}

// --scene, --shot and --capture: where a run's frames come from.
void addSource(CLI::App* app, CommonArgs& a, bool withCapture) {
  app->add_option("--scene", a.scene,
                  "built-in scene (hall, corner, rolling-ball, disocclusion, close-pass, still-cut) or a glTF 2.0 file "
                  "(.gltf, .glb); default: hall");
  app->add_option("--shot", a.shot, "shot file (JSON, docs/INPUTS.md): camera, cuts, frames, props, movers, scale");
  if (withCapture) {
    app->add_option("--capture", a.capture, "an engine capture folder (docs/INPUTS.md) instead of a scene");
  }
}

// Opens the source the arguments name; the error names it.
Status openSource(const CommonArgs& a, std::unique_ptr<tsao::harness::FrameSource>& source) {
  tsao::harness::SourceSpec spec;
  if (Status st = toSourceSpec(a, spec); !st) {
    return st;
  }
  return tsao::harness::openFrameSource(spec, source);
}

int writeCaptureCommand(const CommonArgs& a) {
  std::unique_ptr<tsao::harness::FrameSource> source;
  if (Status st = openSource(a, source); !st) {
    return fail(st.message());
  }
  tsao::harness::CaptureWriteOptions o;
  if (Status st = parseSize(a.size, o.width, o.height); !st) {
    return fail(st.message());
  }
  o.frames = a.framesOption->count() == 0 && source->defaultFrameCount() > 0 ? source->defaultFrameCount() : a.frames;
  o.out = a.out;
  o.progress = !a.quiet;
  if (Status st = tsao::harness::writeCapture(*source, o); !st) {
    return fail(st.message());
  }
  fmt::print("capture of {} {}x{}, {} frames: {}\n", source->name(), o.width, o.height, o.frames,
             (o.out / "capture.json").string());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tsao: Scalable Ambient Obscurance with temporal reprojection, and its evaluation harness."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "tsao 0.1.0");

  CommonArgs demoArgs;
  CLI::App* demo =
      app.add_subcommand("demo",
                         "run tsao's defaults, the article's configuration and plain SAO on the built-in scene 'hall' "
                         "(or --scene FILE.glb) and write report.html, report.json, compare.json, frames and debug "
                         "views");
  // The hall's whole 96-frame path (dolly, fast pan, cut, orbit) with the reference on every
  // frame and the truth on every 24th, at 480x270: a seventh of the time of 1280x720 with
  // every report section (docs/PERFORMANCE.md, "tsao demo"); --full for 1280x720.
  addCommon(demo, demoArgs, "480x270", 96, "tsao-demo", 24);
  addSource(demo, demoArgs, false);
  bool demoFull = false;
  demo->add_flag("--full", demoFull, "1280x720 (as the demo was before 2026-12-16); --size still wins");

  CommonArgs runArgs;
  CLI::App* run =
      app.add_subcommand("run", "run the effect with chosen settings on a scene, a glTF file or an engine capture");
  run->add_option("scene", runArgs.scene, "built-in scene name or glTF file (the same as --scene)");
  addCommon(run, runArgs, "640x360", 32, "tsao-run", 8);
  addSource(run, runArgs, true);

  CommonArgs compareArgs;
  std::string presets;
  CLI::App* compare =
      app.add_subcommand("compare",
                         "run several configurations on the same frames of a scene, glTF file or capture and compare "
                         "their cost, error, flicker and ghosting (compare.json, report.html)");
  addCommon(compare, compareArgs, "640x360", 64, "tsao-compare", 16);
  addSource(compare, compareArgs, true);
  compare->add_option("--presets", presets,
                      "comma-separated presets, or 'all' (default: default,seed,sao,seed-no-temporal; `tsao compare "
                      "--list` names them all)");
  bool listPresets = false;
  compare->add_flag("--list", listPresets, "list the presets and what each changes, then exit");

  CommonArgs captureArgs;
  CLI::App* captureCmd = app.add_subcommand(
      "capture",
      "render a scene or glTF file into an engine-capture folder (EXR depth, motion, normals, mask, and "
      "camera JSON per frame; docs/INPUTS.md)");
  captureCmd->add_option("scene", captureArgs.scene, "built-in scene name or glTF file (the same as --scene)");
  captureArgs.size = "640x360";
  captureArgs.frames = 32;
  captureArgs.out = "tsao-capture";
  captureArgs.sizeOption =
      captureCmd->add_option("--size", captureArgs.size, "frame size WIDTHxHEIGHT")->capture_default_str();
  captureArgs.framesOption =
      captureCmd->add_option("--frames", captureArgs.frames, "number of frames (default: the shot's, else this)")
          ->capture_default_str();
  captureArgs.depthOption =
      captureCmd->add_option("--depth", captureArgs.depth, "depth convention: standard, reversed, reversed-infinite")
          ->capture_default_str();
  captureCmd->add_option("--out", captureArgs.out, "capture folder (created; an earlier capture there is replaced)")
      ->capture_default_str();
  captureCmd->add_flag("-q,--quiet", captureArgs.quiet, "no progress bar");
  addSource(captureCmd, captureArgs, false);

  tsao::cli::TuneArgs tuneArgs;
  CLI::App* tuneCmd = tsao::cli::addTuneCommand(app, tuneArgs);

#if TSAO_HAS_VIEWER
  tsao::cli::ViewArgs viewArgs;
  CLI::App* viewCmd = tsao::cli::addViewCommand(app, viewArgs);
#endif

  CLI::App* settings = app.add_subcommand("settings", "list every setting with its default and range");
  int infoDevice = -1;
  CLI::App* infoCmd = app.add_subcommand("info", "list the Vulkan devices and which one tsao would use");
  infoCmd->add_option("--device", infoDevice, "the device index to check");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  if (settings->parsed()) {
    tsao::Settings defaults;
    for (const tsao::SettingInfo& info : tsao::settingsTable()) {
      std::string kind = info.isBool ? "bool" : info.isInt ? "int" : info.choices.empty() ? "float" : "choice";
      fmt::print("{:<28} {:<7} {:<11} {}\n", info.name, kind, tsao::getSetting(defaults, info.name), info.help);
    }
    return 0;
  }

  if (infoCmd->parsed()) {
    return printInfo(infoDevice);
  }

  if (compare->parsed() && listPresets) {
    const nlohmann::json defaults = tsao::harness::settingsJson(tsao::Settings{});
    for (const auto& p : tsao::harness::comparePresets()) {
      std::vector<std::string> changes;
      const nlohmann::json values = tsao::harness::settingsJson(p.settings);
      for (const auto& item : values.items()) {
        if (defaults[item.key()] != item.value()) {
          const nlohmann::json& v = item.value();
          changes.push_back(item.key() + "=" + (v.is_string() ? v.get<std::string>() : v.dump()));
        }
      }
      fmt::print("{:<26} {}\n", p.name, changes.empty() ? "the defaults" : fmt::format("{}", fmt::join(changes, " ")));
    }
    return 0;
  }

  if (tuneCmd->parsed()) {
    return tsao::cli::runTuneCommand(tuneArgs);
  }

#if TSAO_HAS_VIEWER
  if (viewCmd->parsed()) {
    return tsao::cli::runViewCommand(viewArgs);
  }
#endif

  if (captureCmd->parsed()) {
    return writeCaptureCommand(captureArgs);
  }

  if (demo->parsed() && demoFull && demoArgs.sizeOption->count() == 0) {
    demoArgs.size = "1280x720";
  }
  const bool isDemo = demo->parsed();
  const CommonArgs& args = isDemo ? demoArgs : compare->parsed() ? compareArgs : runArgs;
  std::unique_ptr<tsao::harness::FrameSource> source;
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
  } else if (compare->parsed()) {
    chosen = tsao::cli::splitList(presets);
    if (presets.empty()) {
      chosen = {"default", "seed", "sao", "seed-no-temporal"};  // the library against the article and SAO
    } else if (chosen.size() == 1 && chosen.front() == "all") {
      chosen.clear();
      for (const auto& p : tsao::harness::comparePresets()) {
        if (args.backend == "vulkan" && p.settings.blurHistory) {
          fmt::print(stderr, "tsao: note: preset '{}' left out: the Vulkan backend has no blurred history\n", p.name);
          continue;
        }
        chosen.push_back(p.name);
      }
    }
  }
  for (const std::string& name : chosen) {
    tsao::harness::NamedConfig config;
    if (Status st = tsao::harness::findPreset(name, config); !st) {
      return fail("--presets: " + st.message());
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
    options.configs.push_back(config);
  }
  if (Status st = tsao::harness::checkRunOptions(options); !st) {
    return fail(st.message());
  }
  return runAndSummarize(options, *source);
}
