#include "harness/sequence_runner.h"

#include <algorithm>
#include <fstream>
#include <optional>
#include <system_error>

#include <fmt/format.h>
#include <tbb/task_group.h>

#include "harness/image_io.h"
#include "harness/metrics.h"
#include "harness/progress.h"
#include "harness/report_html.h"
#include "harness/scene.h"
#include "tsao/cpu.h"
#ifdef TSAO_HAS_VULKAN
#include "harness/vulkan_device.h"
#include "harness/vulkan_effect.h"
#endif

namespace tsao::harness {
namespace {

// Runs the chosen backend on a G-buffer; result() has the CPU result's shape for either.
class BackendRunner {
 public:
  Status init(const RunOptions& o) {
    options_ = &o;
    if (o.backend == "cpu") {
      return {};
    }
#ifdef TSAO_HAS_VULKAN
    VulkanDeviceOptions vo;
    vo.validation = o.validation;
    vo.deviceIndex = o.device;
    if (Status st = VulkanDevice::create(vo, device_); !st) {
      return st;
    }
    deviceName_ = device_->deviceName();
    return VulkanEffect::create(*device_, vulkan_);
#else
    return Status::error("this build of tsao has no Vulkan backend (configure with -DTSAO_VULKAN=ON)");
#endif
  }

  // Renders one frame; `timed` tells whether result().times holds measured times.
  Status render(const GBuffer& gb, bool& timed) {
    const RunOptions& o = *options_;
    if (o.backend == "cpu") {
      timed = true;
      return cpu_.render(o.settings, gb.inputs(o.inputNormals, o.movingMask));
    }
#ifdef TSAO_HAS_VULKAN
    if (Status st = vulkan_->render(o.settings, gb, o.inputNormals, o.movingMask, vk_); !st) {
      return st;
    }
    if (o.validation && !device_->validationMessages().empty()) {
      return Status::error("Vulkan validation: " + device_->validationMessages().front());
    }
    CpuFrameResult& r = asCpu_;
    r.ao = vk_.ao;
    r.rawAo = vk_.rawAo;
    r.depthSimilarity = vk_.depthSimilarity;
    r.velocitySimilarity = vk_.velocitySimilarity;
    r.samplesSimilarity = vk_.samplesSimilarity;
    r.similarity = vk_.similarity;
    r.movingTaps = vk_.movingTaps;
    r.mipLevel = vk_.mipLevel;
    r.moving = vk_.csz;
    for (float& v : r.moving.pixels) {
      v = v < 0.0f ? 1.0f : 0.0f;
    }
    r.historyUsed = !gb.camera.resetHistory;
    // GPU times and counted taps arrive a frame late; the newest ready frame's are reported.
    timed = vk_.haveTimes && vk_.times.frameIndex != lastTimed_;
    if (timed) {
      lastTimed_ = vk_.times.frameIndex;
      r.times = vk_.times.passes;
      r.tapsPerPixel = vk_.times.tapsPerPixel;
    }
    return {};
#else
    return Status::error("no Vulkan backend in this build");
#endif
  }

  const CpuFrameResult& result() const { return options_->backend == "cpu" ? cpu_.result() : asCpu_; }
  const std::string& deviceName() const { return deviceName_; }

 private:
  const RunOptions* options_ = nullptr;
  CpuEffect cpu_;
  CpuFrameResult asCpu_;
  std::string deviceName_ = "cpu";
  std::uint64_t lastTimed_ = ~0ull;
#ifdef TSAO_HAS_VULKAN
  std::unique_ptr<VulkanDevice> device_;
  std::unique_ptr<VulkanEffect> vulkan_;
  VulkanFrameResult vk_;
#endif
};

// The folders of per-frame images, and what each holds (also listed in report.json).
struct ImageFolder {
  const char* name;
  const char* meaning;
};
constexpr ImageFolder kFolders[] = {
    {"ao", "output AO (1 = unoccluded)"},
    {"raw", "raw single-frame AO, before temporal accumulation and blur"},
    {"reference", "converged screen-space reference"},
    {"sim_depth", "disocclusion term of the similarity"},
    {"sim_velocity", "velocity term of the similarity"},
    {"sim_samples", "dangerous-samples term (smoothed)"},
    {"sim_combined", "combined similarity: the history weight"},
    {"moving", "moving bit"},
    {"mip", "mean mip level of the taps (black 0, white = last level)"},
    {"truth", "ray-traced obscurance (frames with ground truth only)"},
};

using Series = std::vector<std::optional<double>>;

nlohmann::json orNull(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

// One field of every frame's record, no value where the frame has none.
Series seriesOf(const nlohmann::json& perFrame, const char* key) {
  Series v;
  for (const auto& f : perFrame) {
    v.push_back(f[key].is_number() ? std::optional<double>(f[key].get<double>()) : std::nullopt);
  }
  return v;
}

// Mean of the values from frame `first` on; null when there are none.
nlohmann::json meanFrom(const Series& v, std::size_t first) {
  double s = 0.0;
  int n = 0;
  for (std::size_t i = first; i < v.size(); ++i) {
    if (v[i]) {
      s += *v[i];
      ++n;
    }
  }
  return n == 0 ? nlohmann::json(nullptr) : nlohmann::json(s / n);
}

nlohmann::json passTimes(const PassTimes& t) {
  return {{"validate", t.validate}, {"csz", t.csz},  {"mips", t.mips}, {"ao", t.ao},
          {"temporal", t.temporal}, {"blur", t.blur}};
}

// Side-by-side preview: raw | output | reference, grey, with white gaps.
Status writePreview(const std::filesystem::path& path, const Image& raw, const Image& ao, const Image& ref) {
  return writeGreyPng(path, sideBySide({&raw, &ao, &ref}, 4));
}

// One configuration's effect and everything measured of it.
struct ConfigRun {
  NamedConfig config;
  RunOptions options;  // the run's options with this configuration's settings
  BackendRunner effect;
  Image previousAo;
  PassTimes passSum;
  int timedFrames = 0;
  nlohmann::json perFrame = nlohmann::json::array();
};

// What the report shows of the first configuration.
struct Capture {
  std::vector<std::vector<std::uint8_t>> animation;  // raw | output | reference strips
  int animationWidth = 0;
  int animationHeight = 0;
  int stillFrame = -1;
  std::size_t stillMoving = 0;  // moving-object pixels in the still frame
  Image shaded, raw, ao, reference, truth, truthVisibility, error;
  Image simDepth, simVelocity, simSamples, simCombined, moving;
};

// Lambert shading of the G-buffer's normals under one light, times the AO: what the effect
// looks like in a scene.
Image shade(const GBuffer& gb, const Image& ao) {
  Image out;
  out.resize(gb.width, gb.height);
  const glm::vec3 light = glm::normalize(glm::vec3(0.35f, 0.75f, 0.55f));  // view space
  for (std::size_t i = 0; i < out.pixels.size(); ++i) {
    if (gb.viewDepth[i] <= 0.0f) {
      out.pixels[i] = 0.85f;
      continue;
    }
    const float lambert = std::max(0.0f, glm::dot(gb.normals[i], light));
    out.pixels[i] = ao.pixels[i] * (0.3f + 0.6f * lambert);
  }
  return out;
}

}  // namespace

nlohmann::json settingsJson(const Settings& settings) {
  nlohmann::json j = nlohmann::json::object();
  for (const SettingInfo& info : settingsTable()) {
    std::string v = getSetting(settings, info.name);
    if (info.isBool) {
      j[std::string(info.name)] = v == "true";
    } else if (!info.choices.empty()) {
      j[std::string(info.name)] = v;
    } else if (info.isInt) {
      j[std::string(info.name)] = std::stoi(v);
    } else {
      j[std::string(info.name)] = std::stod(v);
    }
  }
  return j;
}

Status checkRunOptions(const RunOptions& o) {
  auto names = builtinSceneNames();
  if (std::find(names.begin(), names.end(), o.scene) == names.end()) {
    return Status::error(
        fmt::format("scene '{}' is not a built-in scene (known: {})", o.scene, fmt::join(names, ", ")));
  }
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192) {
    return Status::error(fmt::format("size {}x{}: width and height must be in [16, 8192]", o.width, o.height));
  }
  if (o.frames < 1 || o.frames > 100000) {
    return Status::error(fmt::format("frames {}: must be in [1, 100000]", o.frames));
  }
#ifdef TSAO_HAS_VULKAN
  const char* available = "cpu, vulkan";
  const bool known = o.backend == "cpu" || o.backend == "vulkan";
#else
  const char* available = "cpu";
  const bool known = o.backend == "cpu";
#endif
  if (!known) {
    return Status::error(fmt::format("backend '{}' is not available (available: {})", o.backend, available));
  }
  if (o.referenceTaps < 16 || o.referenceTaps > 4096) {
    return Status::error(fmt::format("reference taps {}: must be in [16, 4096]", o.referenceTaps));
  }
  if (o.referenceEvery < 1 || o.referenceEvery > 1000) {
    return Status::error(fmt::format("reference every {} frames: must be in [1, 1000]", o.referenceEvery));
  }
  if (o.truthRays < 256 || o.truthRays > 65536 || o.truthRays % 8 != 0) {
    return Status::error(fmt::format("truth rays {}: must be a multiple of 8 in [256, 65536]", o.truthRays));
  }
  if (o.truthEvery < 0 || o.truthEvery > 100000) {
    return Status::error(fmt::format("truth every {} frames: must be in [0, 100000] (0: never)", o.truthEvery));
  }
  for (std::size_t i = 0; i < o.configs.size(); ++i) {
    const Settings& a = o.configs[i].settings;
    const Settings& first = o.configs.front().settings;
    if (a.radius != first.radius || a.intensity != first.intensity || a.bias != first.bias) {
      // The references and the truth are computed once, with the first configuration's estimator.
      return Status::error(
          fmt::format("configuration '{}': radius, intensity and bias must be the same in every "
                      "configuration of a comparison (they define the references)",
                      o.configs[i].name));
    }
    if (o.backend == "vulkan" && o.configs[i].settings.blurHistory) {
      return Status::error(fmt::format("configuration '{}': blurHistory=true is not supported by the Vulkan backend",
                                       o.configs[i].name));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (o.configs[i].name == o.configs[j].name) {
        return Status::error(fmt::format("configuration '{}' is given twice", o.configs[i].name));
      }
    }
  }
  if (o.out.empty()) {
    return Status::error("no output folder given");
  }
  return o.settings.validate();
}

const std::vector<NamedConfig>& comparePresets() {
  static const std::vector<NamedConfig> presets = [] {
    std::vector<NamedConfig> p;
    auto add = [&p](const char* name, auto edit) {
      Settings s;
      edit(s);
      p.push_back({name, s});
    };
    add("seed", [](Settings&) {});  // the article's configuration: the library's defaults
    // Plain SAO as published: 11 taps on 7 spiral turns, its per-pixel spin, no per-frame
    // rotation or dither, no history, its 4-tap stride-2 blur.
    add("sao", [](Settings& s) {
      s.tapCount = 11;
      s.spiralTurns = 7;
      s.haltonRotation = false;
      s.radiusDither = false;
      s.temporal = false;
      s.blurRadius = 4;
      s.blurStride = 2;
    });
    add("seed-no-temporal", [](Settings& s) { s.temporal = false; });
    add("seed-no-depth", [](Settings& s) { s.depthTerm = false; });
    add("seed-no-velocity", [](Settings& s) { s.velocityTerm = false; });
    add("seed-no-samples", [](Settings& s) { s.samplesTerm = false; });
    // Each choice the article leaves open, the other way (docs/ALGORITHM.md, DECISIONS.md).
    add("seed-or-mips", [](Settings& s) { s.movingBitMips = MovingBitMips::Or; });
    add("seed-min-smoothing", [](Settings& s) { s.samplesSmoothingMode = SamplesSmoothing::Min; });
    add("seed-printed-combine", [](Settings& s) { s.combine = SimilarityCombine::Printed; });
    add("seed-printed-ratio", [](Settings& s) { s.depthRatio = DepthRatio::Printed; });
    add("seed-clamped-accumulation", [](Settings& s) { s.linearAccumulation = false; });
    add("seed-sao-blur", [](Settings& s) {
      s.blurRadius = 4;
      s.blurStride = 2;
    });
    add("seed-blur-history", [](Settings& s) { s.blurHistory = true; });
    return p;
  }();
  return presets;
}

Status findPreset(const std::string& name, NamedConfig& out) {
  std::vector<std::string> names;
  for (const NamedConfig& c : comparePresets()) {
    if (c.name == name) {
      out = c;
      return {};
    }
    names.push_back(c.name);
  }
  return Status::error(fmt::format("preset '{}' is not known (known: {})", name, fmt::join(names, ", ")));
}

std::vector<NamedConfig> runConfigs(const RunOptions& o) {
  if (!o.configs.empty()) {
    return o.configs;
  }
  return {{"run", o.settings}};
}

Status runSequence(const RunOptions& o, nlohmann::json& report, nlohmann::json& comparison) {
  if (Status st = checkRunOptions(o); !st) {
    return st;
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) {
    return Status::error(fmt::format("cannot create output folder {}: {}", o.out.string(), ec.message()));
  }
  if (o.writeImages) {
    for (const ImageFolder& f : kFolders) {
      std::filesystem::create_directories(o.out / f.name, ec);
      if (ec) {
        return Status::error(fmt::format("cannot create {}: {}", (o.out / f.name).string(), ec.message()));
      }
    }
  }

  std::vector<std::unique_ptr<ConfigRun>> runs;
  for (const NamedConfig& c : runConfigs(o)) {
    auto run = std::make_unique<ConfigRun>();
    run->config = c;
    run->options = o;
    run->options.settings = c.settings;
    if (Status st = run->config.settings.validate(); !st) {
      return Status::error(fmt::format("configuration '{}': {}", c.name, st.message()));
    }
    if (Status st = run->effect.init(run->options); !st) {
      return st;
    }
    runs.push_back(std::move(run));
  }
  const Settings& primary = runs.front()->config.settings;

  const Scene scene = builtinScene(o.scene);
  GBufferSource source(scene, o.depth);
  GBuffer gb;
  Image reference;
  TruthImages truth;
  MetricHistory history(primary.radius);
  Capture capture;
  Progress progress(fmt::format("tsao: {} {}x{}, {} configuration{}", o.scene, o.width, o.height, runs.size(),
                                runs.size() == 1 ? "" : "s"),
                    o.frames, o.progress);
  const int firstScored = o.frames > 8 ? 8 : 0;
  const bool everyFrame = o.referenceEvery == 1;  // flicker, ghosting, disocclusion need it
  std::vector<bool> resets;
  std::vector<double> truthNoise;
  const int animStep = std::max(1, (o.width + 319) / 320);  // strips of at most 320 px a panel

  for (int f = 0; f < o.frames; ++f) {
    source.render(f, o.width, o.height, gb);
    resets.push_back(gb.camera.resetHistory);
    CpuFrameInputs in = gb.inputs(o.inputNormals, o.movingMask);
    const bool scored = f % o.referenceEvery == 0 || f == o.frames - 1;
    if (scored) {
      if (Status st = convergedReference(primary, in, o.referenceTaps, reference); !st) {
        return Status::error(fmt::format("frame {}: {}", f, st.message()));
      }
    }
    const bool traced = o.truthEvery > 0 && (f % o.truthEvery == 0 || f == o.frames - 1);
    if (traced) {
      source.traceGroundTruth(gb, {primary.radius, o.truthRays}, truth);
      double sq = 0.0;
      std::size_t n = 0;
      for (std::size_t i = 0; i < gb.viewDepth.size(); ++i) {
        if (gb.viewDepth[i] > 0.0f) {
          sq += static_cast<double>(truth.obscuranceError.pixels[i]) * truth.obscuranceError.pixels[i];
          ++n;
        }
      }
      truthNoise.push_back(n == 0 ? 0.0 : std::sqrt(sq / static_cast<double>(n)));
    }
    const FrameMasks* masks = nullptr;
    if (everyFrame) {
      masks = &history.push(metricFrameOf(gb, reference));
    }
    const MetricFrame* previous = everyFrame ? history.previous() : nullptr;
    const float farDepth = o.depth == DepthConvention::Standard ? 1.0f : 0.0f;
    const auto geometry = geometryMask(gb.depth, farDepth);

    for (auto& runPtr : runs) {
      ConfigRun& run = *runPtr;
      bool timed = false;
      if (Status st = run.effect.render(gb, timed); !st) {
        return Status::error(fmt::format("frame {} ({}): {}", f, run.config.name, st.message()));
      }
      const CpuFrameResult& r = run.effect.result();
      std::optional<double> eOut, eRaw, eTruth, eTruthVis, eFlicker, eGhost, eDisocc;
      if (scored) {
        eOut = rmse(r.ao, reference, geometry);
        eRaw = rmse(r.rawAo, reference, geometry);
      }
      if (traced) {
        eTruth = rmse(r.ao, truth.obscurance, geometry);
        eTruthVis = rmse(r.ao, truth.visibility, geometry);
      }
      if (masks != nullptr) {
        if (previous != nullptr && !run.previousAo.pixels.empty()) {
          eFlicker = tsao::harness::flicker(r.ao, run.previousAo, reference, previous->reference, masks->previous);
        }
        eGhost = maskedRmse(r.ao, reference, masks->ghost);
        eDisocc = maskedRmse(r.ao, reference, masks->disoccluded);
        run.previousAo = r.ao;
      }
      if (timed) {
        run.passSum += r.times;
        ++run.timedFrames;
      }
      run.perFrame.push_back(
          {{"frame", f},
           {"cut", gb.camera.resetHistory},
           {"history_used", r.historyUsed},
           {"rmse_converged", orNull(eOut)},
           {"rmse_raw_converged", orNull(eRaw)},
           {"rmse_raytraced", orNull(eTruth)},
           {"rmse_raytraced_visibility", orNull(eTruthVis)},
           {"flicker", orNull(eFlicker)},
           {"ghosting", orNull(eGhost)},
           {"disocclusion_error", orNull(eDisocc)},
           {"ghost_pixels", masks ? nlohmann::json(masks->ghostPixels) : nlohmann::json(nullptr)},
           {"disoccluded_pixels", masks ? nlohmann::json(masks->disoccludedPixels) : nlohmann::json(nullptr)},
           {"taps_per_pixel", timed ? nlohmann::json(r.tapsPerPixel) : nlohmann::json(nullptr)},
           {"ms", timed ? nlohmann::json(r.times.total) : nlohmann::json(nullptr)},
           {"ms_per_pass", timed ? passTimes(r.times) : nlohmann::json(nullptr)}});
    }

    // Images, animation and stills of the first configuration.
    const CpuFrameResult& r = runs.front()->effect.result();
    capture.animation.push_back(
        greyStrip({&r.rawAo, &r.ao, &reference}, animStep, capture.animationWidth, capture.animationHeight));
    // Stills: of the frames with a reference and ground truth (or the last, without truth),
    // from the first scored frame on, the one that shows the most of the moving objects.
    std::size_t movingPixels = 0;
    for (std::uint8_t m : gb.moving) {
      movingPixels += m;
    }
    const bool candidate =
        scored && (o.truthEvery > 0 ? traced : f == o.frames - 1) && (f >= firstScored || f == o.frames - 1);
    if (candidate && (capture.stillFrame < 0 || movingPixels > capture.stillMoving)) {
      capture.stillFrame = f;
      capture.stillMoving = movingPixels;
      capture.shaded = shade(gb, r.ao);
      capture.raw = r.rawAo;
      capture.ao = r.ao;
      capture.reference = reference;
      capture.truth = truth.obscurance;
      capture.truthVisibility = truth.visibility;
      capture.error = absoluteDifference(r.ao, reference);
      capture.simDepth = r.depthSimilarity;
      capture.simVelocity = r.velocitySimilarity;
      capture.simSamples = r.samplesSimilarity;
      capture.simCombined = r.similarity;
      capture.moving = r.moving;
    }
    if (o.writeImages) {
      const std::string file = fmt::format("frame_{:04d}.png", f);
      const float mipMax = static_cast<float>(std::max(1, primary.mipLevels - 1));
      const std::pair<const Image*, float> images[] = {{&r.ao, 1.0f},
                                                       {&r.rawAo, 1.0f},
                                                       {scored ? &reference : nullptr, 1.0f},
                                                       {&r.depthSimilarity, 1.0f},
                                                       {&r.velocitySimilarity, 1.0f},
                                                       {&r.samplesSimilarity, 1.0f},
                                                       {&r.similarity, 1.0f},
                                                       {&r.moving, 1.0f},
                                                       {&r.mipLevel, mipMax},
                                                       {traced ? &truth.obscurance : nullptr, 1.0f}};
      std::vector<Status> results(std::size(images));
      tbb::task_group tasks;
      for (std::size_t i = 0; i < std::size(images); ++i) {
        if (images[i].first == nullptr) {
          continue;
        }
        tasks.run([&, i] {
          results[i] = writeGreyPng(o.out / kFolders[i].name / file, *images[i].first, 0.0f, images[i].second);
        });
      }
      tasks.wait();
      for (const Status& st : results) {
        if (!st) {
          return st;
        }
      }
      if (f == o.frames - 1) {
        if (Status st = writePreview(o.out / "preview.png", r.rawAo, r.ao, reference); !st) {
          return st;
        }
      }
    }
    progress.update(f + 1);
  }
  progress.finish();

  nlohmann::json folders = nlohmann::json::object();
  for (const ImageFolder& f : kFolders) {
    folders[f.name] = f.meaning;
  }
  double noise = 0.0;
  for (double v : truthNoise) {
    noise += v / static_cast<double>(truthNoise.size());
  }
  nlohmann::json configs = nlohmann::json::array();
  for (auto& runPtr : runs) {
    ConfigRun& run = *runPtr;
    const double n = std::max(1, run.timedFrames);
    const auto first = static_cast<std::size_t>(firstScored);
    auto meanOf = [&run](const char* key, std::size_t from) { return meanFrom(seriesOf(run.perFrame, key), from); };
    auto timedMean = [&meanOf](const char* key) {  // over every timed frame; 0 without any
      const nlohmann::json m = meanOf(key, 0);
      return m.is_null() ? nlohmann::json(0.0) : m;
    };
    std::vector<int> convergence = convergenceFrames(seriesOf(run.perFrame, "rmse_converged"), resets);
    double convergenceMean = 0.0;
    for (int c : convergence) {
      convergenceMean += static_cast<double>(c) / static_cast<double>(convergence.size());
    }
    nlohmann::json summary = {
        {"rmse_converged", meanOf("rmse_converged", first)},
        {"rmse_raw_converged", meanOf("rmse_raw_converged", first)},
        {"rmse_first_frame", firstScored},
        {"taps_per_pixel", timedMean("taps_per_pixel")},
        {"ms_per_frame", timedMean("ms")},
        {"ms_per_pass", passTimes(run.passSum / n)},
        {"rmse_raytraced", meanOf("rmse_raytraced", first)},
        {"rmse_raytraced_visibility", meanOf("rmse_raytraced_visibility", first)},
        {"flicker", meanOf("flicker", first)},
        {"ghosting", meanOf("ghosting", first)},
        {"disocclusion_error", meanOf("disocclusion_error", first)},
        {"convergence_frames", convergence.empty() ? nlohmann::json(nullptr) : nlohmann::json(convergenceMean)},
        {"convergence_frames_per_shot", convergence},
    };
    configs.push_back({{"name", run.config.name},
                       {"settings", settingsJson(run.config.settings)},
                       {"summary", summary},
                       {"per_frame", run.perFrame}});
  }
  const ConfigRun& head = *runs.front();
  report = {
      {"scene", o.scene},
      {"width", o.width},
      {"height", o.height},
      {"frames", o.frames},
      {"backend", o.backend},
      {"device", head.effect.deviceName()},
      {"timing", o.backend == "cpu" ? "cpu wall clock" : "gpu timestamps"},
      {"depth_convention", depthConventionName(o.depth)},
      {"reference_taps", o.referenceTaps},
      {"reference_every", o.referenceEvery},
      {"truth_rays", o.truthRays},
      {"truth_every", o.truthEvery},
      {"truth_standard_error", truthNoise.empty() ? nlohmann::json(nullptr) : nlohmann::json(noise)},
      {"configuration", head.config.name},
      {"settings", configs[0]["settings"]},
      {"summary", configs[0]["summary"]},
      {"images", o.writeImages ? folders : nlohmann::json::object()},
      {"per_frame", configs[0]["per_frame"]},
  };
  comparison = report;
  comparison.erase("per_frame");
  comparison.erase("settings");
  comparison.erase("summary");
  comparison.erase("images");
  comparison.erase("configuration");
  comparison["configs"] = configs;

  const std::pair<const char*, const nlohmann::json*> files[] = {{"report.json", &report},
                                                                 {"compare.json", &comparison}};
  for (const auto& [name, json] : files) {
    const auto path = o.out / name;
    std::ofstream file(path);
    file << json->dump(2) << "\n";
    file.close();
    if (!file) {
      return Status::error(fmt::format("cannot write {}", path.string()));
    }
  }
  if (o.writeHtml) {
    ReportPage page;
    page.comparison = &comparison;
    page.stills = {{"shaded scene (AO applied)", &capture.shaded, false},
                   {"raw AO (this frame)", &capture.raw, false},
                   {"output AO", &capture.ao, false},
                   {"converged reference", &capture.reference, false},
                   {"ray-traced obscurance", o.truthEvery > 0 ? &capture.truth : nullptr, false},
                   {"ray-traced visibility", o.truthEvery > 0 ? &capture.truthVisibility : nullptr, false},
                   {"|output - reference| (0 to 0.25)", &capture.error, true}};
    page.debugViews = {{"disocclusion term", &capture.simDepth, false},
                       {"velocity term", &capture.simVelocity, false},
                       {"dangerous-samples term", &capture.simSamples, false},
                       {"combined similarity (history weight)", &capture.simCombined, false},
                       {"moving bit", &capture.moving, false}};
    page.stillFrame = capture.stillFrame;
    page.animation = &capture.animation;
    page.animationWidth = capture.animationWidth;
    page.animationHeight = capture.animationHeight;
    page.animationCaption = "raw AO | output AO | converged reference, every frame, 30 fps";
    if (Status st = writeReportHtml(o.out / "report.html", page); !st) {
      return st;
    }
  }
  return {};
}

}  // namespace tsao::harness
