#include "harness/run/run.h"

#include <algorithm>
#include <chrono>

#include <fmt/format.h>

#include "harness/io/progress.h"
#include "harness/run/run_metrics.h"
#include "harness/run/run_outputs.h"

namespace tsao::harness {
namespace {

// One configuration's effect and everything measured of it.
struct ConfigRun {
  NamedConfig config;
  ConfigEffect effect;
  Image previousAo;
  Convergence convergence;
  nlohmann::json perFrame = nlohmann::json::array();
};

// The configurations, each with its effect on the chosen backend.
Status startConfigurations(const RunOptions& o, std::vector<std::unique_ptr<ConfigRun>>& runs) {
  for (const NamedConfig& c : runConfigs(o)) {
    auto run = std::make_unique<ConfigRun>();
    run->config = c;
    if (Status st = c.settings.validate(); !st) {
      return st.within(fmt::format("configuration '{}'", c.name));
    }
    if (Status st = run->effect.init(o.backend, c.settings, c.band); !st) {
      return st;
    }
    runs.push_back(std::move(run));
  }
  return {};
}

// What report.json and compare.json say about the run as a whole.
nlohmann::json runFields(const RunOptions& o, const FrameSource& source, const std::string& device) {
  nlohmann::json unavailable = nlohmann::json::object();
  for (const auto& [metric, why] : source.unavailableMetrics()) {
    unavailable[metric] = why;
  }
  if (o.truthEvery == 0 && source.hasScene()) {
    for (const char* m : {"rmse_raytraced", "rmse_raytraced_visibility", "rmse_thin_visibility",
                          "surface_normal_error_deg", "bent_normal_error_deg"}) {
      unavailable[m] = "not traced in this run (--truth-every 0)";
    }
  }
  if (source.hasScene() && o.truthEvery > 0 && 4 % o.truthEvery != 0) {
    unavailable["lag_raytraced"] = "needs the truth at ages 4 and 16 of a point (--truth-every 1, 2 or 4)";
  } else if (o.truthEvery == 0 && source.hasScene()) {
    unavailable["lag_raytraced"] = "not traced in this run (--truth-every 0)";
  }
  if (o.referenceEvery != 1) {
    const std::string why = "needs the reference on every frame (--reference-every 1)";
    for (const char* m : {"flicker", "stability", "young_error", "ghosting", "disocclusion_error", "far_error",
                          "far_history_weight", "lag", "lag_raytraced"}) {
      unavailable[m] = unavailable.contains(m) ? unavailable[m].get<std::string>() + "; and it " + why : why;
    }
  }
  const nlohmann::json description = source.description();
  return {{"scene", source.name()},
          {"source", description},
          {"depth_convention", description.value("depth_convention", "as the capture's projection matrices say")},
          {"width", o.width},
          {"height", o.height},
          {"frames", o.frames},
          {"backend", o.backend.backend},
          {"device", device},
          {"timing", o.backend.backend == "cpu" ? "cpu wall clock" : "gpu timestamps"},
          {"reference_taps", o.referenceTaps},
          {"reference_every", o.referenceEvery},
          {"truth_rays", o.truthRays},
          {"truth_every", source.hasScene() ? o.truthEvery : 0},
          {"unavailable_metrics", unavailable}};
}

}  // namespace

Status checkRunOptions(const RunOptions& o) {
  if (Status st = checkFrameRange(o.width, o.height, o.frames); !st) {
    return st;
  }
#ifdef TSAO_HAS_VULKAN
  const char* available = "cpu, vulkan";
  const bool known = o.backend.backend == "cpu" || o.backend.backend == "vulkan";
#else
  const char* available = "cpu";
  const bool known = o.backend.backend == "cpu";
#endif
  if (!known) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("backend '{}' is not available (available: {})", o.backend.backend, available));
  }
  if (o.referenceTaps < 16 || o.referenceTaps > 4096) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("reference taps {}: must be in [16, 4096]", o.referenceTaps));
  }
  if (o.referenceEvery < 1 || o.referenceEvery > 1000) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("reference every {} frames: must be in [1, 1000]", o.referenceEvery));
  }
  if (o.truthRays < 256 || o.truthRays > 65536 || o.truthRays % 8 != 0) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("truth rays {}: must be a multiple of 8 in [256, 65536]", o.truthRays));
  }
  if (o.truthEvery < 0 || o.truthEvery > 100000) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("truth every {} frames: must be in [0, 100000] (0: never)", o.truthEvery));
  }
  if (Status st = checkGuardBand(o.band, o.width, o.height, "guard band"); !st) {
    return st;
  }
  for (std::size_t i = 0; i < o.configs.size(); ++i) {
    if (Status st =
            checkGuardBand(o.configs[i].band, o.width, o.height, fmt::format("configuration '{}'", o.configs[i].name));
        !st) {
      return st;
    }
    const Settings& a = o.configs[i].settings;
    const Settings& first = o.configs.front().settings;
    if (a.radius != first.radius) {
      // The truth is traced once, with the radius; each distinct converged reference once
      // (RunMetrics, sameReference).
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("configuration '{}': the radius must be the same in every configuration of a "
                                       "comparison (it defines the ray-traced truth)",
                                       o.configs[i].name));
    }
    if (o.backend.backend == "vulkan" && o.configs[i].settings.blurHistory) {
      return Status::error(ErrorCode::Unsupported,
                           fmt::format("configuration '{}': blurHistory=true is not supported by the Vulkan backend",
                                       o.configs[i].name));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (o.configs[i].name == o.configs[j].name) {
        return Status::error(ErrorCode::InvalidArgument,
                             fmt::format("configuration '{}' is given twice", o.configs[i].name));
      }
    }
  }
  if (o.out.empty()) {
    return Status::error(ErrorCode::InvalidArgument, "no output folder given");
  }
  return o.settings.validate();
}

std::vector<NamedConfig> runConfigs(const RunOptions& o) {
  if (!o.configs.empty()) {
    return o.configs;
  }
  return {{"run", o.settings, o.band}};
}

namespace {

// A source of a fixed size or length (a capture) must fit the run.
Status checkSourceFits(const RunOptions& o, const FrameSource& source) {
  if (const auto size = source.fixedSize(); size && (size->x != o.width || size->y != o.height)) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("{} is {}x{}; the run asks for {}x{}", source.name(),
                                                                 size->x, size->y, o.width, o.height));
  }
  if (source.maxFrameCount() > 0 && o.frames > source.maxFrameCount()) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("{} has {} frames; the run asks for {}", source.name(),
                                                                 source.maxFrameCount(), o.frames));
  }
  return {};
}

// Where the time goes, by step (the references' share is RunMetrics::costs()).
struct StepSeconds {
  double gbuffer = 0.0, prepare = 0.0, effect = 0.0, score = 0.0, image = 0.0;
  double frames = 0.0;  // the whole loop
};

// The newest record's times (and tap count) moved to the record of the frame they are of, `late`
// frames earlier (Vulkan's arrive a frame late); the newest record is then untimed until its own
// times arrive.
void placeTimes(nlohmann::json& perFrame, int late) {
  if (late <= 0) {
    return;
  }
  const std::size_t n = perFrame.size();
  nlohmann::json& newest = perFrame[n - 1];
  for (const char* key : {"taps_per_pixel", "ms", "ms_per_pass"}) {
    if (static_cast<std::size_t>(late) < n) {
      perFrame[n - 1 - static_cast<std::size_t>(late)][key] = newest[key];
    }
    newest[key] = nullptr;
  }
}

// Every frame: the G-buffer from its source, its references and masks, every configuration's
// effect on it, each scored, and the first configuration's images. `done` counts the frames
// finished, for a failed run's report.
Status runFrames(const RunOptions& o, FrameSource& source, std::vector<std::unique_ptr<ConfigRun>>& runs,
                 RunMetrics& metrics, RunOutputs& outputs, Progress& progress, StepSeconds& seconds, int& done) {
  using Clock = std::chrono::steady_clock;
  auto timed = [](double& total, auto&& step) {
    const Clock::time_point start = Clock::now();
    Status st = step();
    total += std::chrono::duration<double>(Clock::now() - start).count();
    return st;
  };
  const Clock::time_point runStart = Clock::now();
  GBuffer gb;
  for (int f = 0; f < o.frames; ++f) {
    // The frame from its source, then its references and masks.
    if (Status st = timed(seconds.gbuffer, [&] { return source.frame(f, o.width, o.height, gb); }); !st) {
      return st;
    }
    if (o.backend.inputNormals && !gb.hasNormals) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("--normals: {} has no normals to hand the effect", source.name()));
    }
    if (Status st = timed(seconds.prepare, [&] { return metrics.prepare(f, gb); }); !st) {
      return st;
    }
    // Every configuration on the same frame, each scored.
    for (std::size_t i = 0; i < runs.size(); ++i) {
      ConfigRun& run = *runs[i];
      bool effectTimed = false;
      if (Status st = timed(seconds.effect, [&] { return run.effect.render(gb, effectTimed); }); !st) {
        return st.within(fmt::format("frame {} ({})", f, run.config.name));
      }
      timed(seconds.score, [&] {
        run.perFrame.push_back(metrics.score(i, run.effect.result(), effectTimed, run.previousAo, run.convergence));
        if (effectTimed) {
          placeTimes(run.perFrame, run.effect.timesLate());
        }
        return Status();
      });
    }
    // The first configuration's images.
    if (Status st = timed(seconds.image, [&] { return outputs.frame(gb, runs.front()->effect.result(), metrics); });
        !st) {
      return st;
    }
    done = f + 1;
    progress.update(done);
  }
  seconds.frames = std::chrono::duration<double>(Clock::now() - runStart).count();
  return {};
}

// report.json (the first configuration) and compare.json (every configuration) of a complete run.
void assembleReports(const RunOptions& o, const FrameSource& source,
                     const std::vector<std::unique_ptr<ConfigRun>>& runs, const RunMetrics& metrics,
                     const RunOutputs& outputs, const StepSeconds& seconds, nlohmann::json& report,
                     nlohmann::json& comparison) {
  nlohmann::json configs = nlohmann::json::array();
  for (const auto& run : runs) {
    configs.push_back({{"name", run->config.name},
                       {"settings", settingsJson(run->config.settings)},
                       {"guard_band", run->config.band},
                       {"second_layer", ConfigEffect::usesLayer(run->config.settings) && source.hasSecondLayer()},
                       {"summary", metrics.summary(run->perFrame, run->convergence)},
                       {"per_frame", run->perFrame}});
  }
  const std::optional<double> noise = metrics.truthStandardError();
  const nlohmann::json fields = runFields(o, source, runs.front()->effect.deviceName());
  report = fields;
  report["status"] = "complete";
  report["truth_standard_error"] = noise ? nlohmann::json(*noise) : nlohmann::json(nullptr);
  report["configuration"] = runs.front()->config.name;
  report["settings"] = configs[0]["settings"];
  report["summary"] = configs[0]["summary"];
  report["images"] = outputs.folders();
  report["per_frame"] = configs[0]["per_frame"];
  const RunMetrics::Costs& costs = metrics.costs();
  auto perSecond = [](double work, double secs) {
    return secs > 0.0 ? nlohmann::json(work / secs) : nlohmann::json(nullptr);
  };
  report["harness_seconds"] = {
      {"frames", seconds.frames},
      {"gbuffer", seconds.gbuffer},
      {"reference", costs.referenceSeconds},
      {"truth", costs.truthSeconds},
      {"masks", costs.masksSeconds},
      {"metrics_other",
       std::max(0.0, seconds.prepare - costs.referenceSeconds - costs.truthSeconds - costs.masksSeconds) +
           seconds.score},
      {"effect", seconds.effect},
      {"images", seconds.image},
  };
  report["reference_taps_per_second"] = perSecond(costs.referenceTaps, costs.referenceSeconds);
  report["truth_rays_per_second"] = perSecond(costs.truthRays, costs.truthSeconds);
  comparison = fields;
  comparison["status"] = "complete";
  for (const char* key : {"harness_seconds", "reference_taps_per_second", "truth_rays_per_second"}) {
    comparison[key] = report[key];
  }
  comparison["truth_standard_error"] = report["truth_standard_error"];
  comparison["configs"] = configs;
}

}  // namespace

Status runSequence(const RunOptions& o, FrameSource& source, nlohmann::json& report, nlohmann::json& comparison) {
  if (Status st = checkRunOptions(o); !st) {
    return st;
  }
  if (Status st = checkSourceFits(o, source); !st) {
    return st;
  }
  RunOutputs outputs(o);
  if (Status st = outputs.begin(); !st) {
    return st;
  }
  std::vector<std::unique_ptr<ConfigRun>> runs;
  int done = 0;
  auto fail = [&](const Status& st) {
    outputs.failed(st, done, runFields(o, source, runs.empty() ? std::string() : runs.front()->effect.deviceName()));
    return st;
  };
  if (Status st = startConfigurations(o, runs); !st) {
    return fail(st);
  }
  std::vector<Settings> settings;
  std::vector<int> bands;
  for (const auto& run : runs) {
    settings.push_back(run->config.settings);
    bands.push_back(run->config.band);
  }
  // The frames carry the widest band; each configuration is handed its own part of it.
  if (Status st = source.setGuardBand(*std::max_element(bands.begin(), bands.end())); !st) {
    return fail(st);
  }
  // A second depth layer for the configurations whose settings use one, where the source has
  // one (a capture written without: they run on one layer, as the library does without a layer,
  // and compare.json's second_layer says so).
  const bool layer = source.hasSecondLayer() && std::any_of(settings.begin(), settings.end(), ConfigEffect::usesLayer);
  if (Status st = source.setSecondLayer(layer ? o.layerSeparation : 0.0f); !st) {
    return fail(st);
  }
  RunMetrics metrics(o, source, settings, bands);
  // Frames that trace the truth or compute the reference cost many times the others: the
  // estimate of the time left measures each kind on its own.
  std::vector<int> frameKinds;
  for (int f = 0; f < o.frames; ++f) {
    frameKinds.push_back((tracedFrame(o, source, f) ? 2 : 0) + (scoredFrame(o, f) ? 1 : 0));
  }
  Progress progress(fmt::format("tsao: {} {}x{}, {} configuration{}", source.name(), o.width, o.height, runs.size(),
                                runs.size() == 1 ? "" : "s"),
                    frameKinds, o.progress);
  StepSeconds seconds;
  if (Status st = runFrames(o, source, runs, metrics, outputs, progress, seconds, done); !st) {
    return fail(st);
  }
  progress.finish();
  assembleReports(o, source, runs, metrics, outputs, seconds, report, comparison);
  if (Status st = outputs.finish(report, comparison); !st) {
    return fail(st);
  }
  return {};
}

}  // namespace tsao::harness
