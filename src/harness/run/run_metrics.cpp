#include "harness/run/run_metrics.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

namespace tsao::harness {
namespace {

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

// A frame's young error as its record holds it: RMSE by age (null where no pixel is that young).
nlohmann::json byAge(const YoungError& e) {
  nlohmann::json a = nlohmann::json::array();
  for (int age = 0; age < YoungError::kAges; ++age) {
    a.push_back(orNull(e.rmse(age)));
  }
  return a;
}

// The young error of frames `first`.. pooled by pixel count from their records' RMSE by age
// (`key`) and pixels by age.
YoungError pooledYoungError(const nlohmann::json& perFrame, const char* key, std::size_t first) {
  YoungError e;
  for (std::size_t f = first; f < perFrame.size(); ++f) {
    const auto& rec = perFrame[f];
    if (!rec[key].is_array() || !rec["young_pixels_by_age"].is_array()) {
      continue;
    }
    for (int age = 0; age < YoungError::kAges; ++age) {
      const auto& v = rec[key][static_cast<std::size_t>(age)];
      if (v.is_number()) {
        const auto n = rec["young_pixels_by_age"][static_cast<std::size_t>(age)].get<std::size_t>();
        e.squared[age] += v.get<double>() * v.get<double>() * static_cast<double>(n);
        e.pixels[age] += n;
      }
    }
  }
  return e;
}

nlohmann::json passTimes(const PassTimes& t) {
  return {{"validate", t.validate}, {"csz", t.csz},   {"mips", t.mips},        {"ao", t.ao},
          {"temporal", t.temporal}, {"blur", t.blur}, {"resample", t.resample}};
}

}  // namespace

bool sameReference(const Settings& a, const Settings& b) {
  if (a.estimator != b.estimator || a.layerTaps != b.layerTaps || a.layerThickness != b.layerThickness) {
    return false;
  }
  if (a.estimator == Estimator::Bitmask) {
    return a.gtaoPower == b.gtaoPower && a.bitmaskThickness == b.bitmaskThickness &&
           a.bitmaskDepthThickness == b.bitmaskDepthThickness;
  }
  if (a.estimator == Estimator::Gtao) {
    return a.gtaoPower == b.gtaoPower && a.gtaoFalloff == b.gtaoFalloff;
  }
  return a.intensity == b.intensity && a.bias == b.bias;
}

bool scoredFrame(const RunOptions& o, int f) { return f % o.referenceEvery == 0 || f == o.frames - 1; }

bool tracedFrame(const RunOptions& o, const FrameSource& source, int f) {
  return source.hasScene() && o.truthEvery > 0 && (f % o.truthEvery == 0 || f == o.frames - 1);
}

RunMetrics::RunMetrics(const RunOptions& options, FrameSource& source, const std::vector<Settings>& configs,
                       const std::vector<int>& bands)
    : options_(options), source_(source), primary_(configs.at(0)), firstScored_(options.frames > 8 ? 8 : 0) {
  for (std::size_t i = 0; i < configs.size(); ++i) {
    const Settings& c = configs[i];
    const int band = i < bands.size() ? bands[i] : 0;
    std::size_t t = 0;
    while (t < tracks_.size() && !(sameReference(tracks_[t].settings, c) && tracks_[t].band == band)) {
      ++t;
    }
    if (t == tracks_.size()) {
      tracks_.push_back(Track{c, MetricHistory(c.radius), Image(), nullptr, nullptr});
      tracks_.back().band = band;
    }
    trackOf_.push_back(t);
  }
}

Status RunMetrics::prepare(int f, const GBuffer& gb) {
  const RunOptions& o = options_;
  frame_ = f;
  cut_ = gb.camera.resetHistory;
  geometry_.assign(gb.viewDepth.size(), 0);
  for (std::size_t i = 0; i < geometry_.size(); ++i) {
    geometry_[i] = gb.viewDepth[i] > 0.0f ? 1 : 0;
  }
  std::size_t geometryPixels = 0;
  for (std::uint8_t g : geometry_) {
    geometryPixels += g;
  }
  using Clock = std::chrono::steady_clock;
  auto secondsSince = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  scored_ = scoredFrame(o, f);
  if (scored_) {
    const Clock::time_point start = Clock::now();
    // SAO's reference is linear in the intensity before its clamp at 0: one set of taps at
    // intensity 1 serves every SAO configuration with the same bias, guard band and use of the
    // second layer (the most expensive step of a comparison that mixes intensities, like the
    // demo's).
    struct Unit {
      float bias;
      int band;
      bool layerTaps;
      Image linear;  // 1 - obscurance at intensity 1
    };
    std::vector<Unit> unit;
    std::size_t computed = 0;  // references traced this frame
    for (Track& t : tracks_) {
      // The reference sees what the configuration's taps see: its guard band too.
      const CpuFrameInputs in =
          gb.inputs(o.backend.inputNormals, o.backend.movingMask, t.band, ConfigEffect::usesLayer(t.settings));
      if (t.settings.estimator != Estimator::Sao) {
        if (Status st = convergedReference(t.settings, in, o.referenceTaps, t.reference); !st) {
          return st.within(fmt::format("frame {}", f));
        }
        ++computed;
        continue;
      }
      auto shared = std::find_if(unit.begin(), unit.end(), [&](const Unit& u) {
        return u.bias == t.settings.bias && u.band == t.band && u.layerTaps == t.settings.layerTaps;
      });
      if (shared == unit.end()) {
        Settings one = t.settings;
        one.intensity = 1.0f;
        Image clamped;
        unit.push_back({t.settings.bias, t.band, t.settings.layerTaps, Image()});
        if (Status st = convergedReference(one, in, o.referenceTaps, clamped, &unit.back().linear); !st) {
          return st.within(fmt::format("frame {}", f));
        }
        ++computed;
        shared = unit.end() - 1;
      }
      const Image& linear = shared->linear;
      t.reference.resize(linear.width, linear.height);
      for (std::size_t i = 0; i < linear.pixels.size(); ++i) {
        t.reference.pixels[i] = std::max(0.0f, 1.0f - t.settings.intensity * (1.0f - linear.pixels[i]));
      }
    }
    costs_.referenceTaps += static_cast<double>(computed * geometryPixels) * o.referenceTaps;
    costs_.referenceSeconds += secondsSince(start);
  }
  traced_ = tracedFrame(o, source_, f);
  if (traced_) {
    const Clock::time_point start = Clock::now();
    if (Status st = source_.traceGroundTruth(gb, {primary_.radius, o.truthRays}, truth_); !st) {
      return st.within(fmt::format("frame {}", f));
    }
    costs_.truthSeconds += secondsSince(start);
    costs_.truthRays += static_cast<double>(geometryPixels) * o.truthRays;
    double sq = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < geometry_.size(); ++i) {
      if (geometry_[i] != 0) {
        sq += static_cast<double>(truth_.obscuranceError.pixels[i]) * truth_.obscuranceError.pixels[i];
        ++n;
      }
    }
    truthNoise_.push_back(n == 0 ? 0.0 : std::sqrt(sq / static_cast<double>(n)));
    surfaceNormalError_ = meanAngleDegrees(gb.normals, truth_.bentNormal, geometry_);
  } else {
    surfaceNormalError_.reset();
  }
  // Flicker, ghosting and disocclusion follow surfaces through consecutive references.
  const Clock::time_point masksStart = Clock::now();
  for (Track& t : tracks_) {
    t.masks = nullptr;
    t.previous = nullptr;
    if (o.referenceEvery == 1) {
      t.masks = &t.history.push(metricFrameOf(gb, t.reference, source_.hasScene()));
      t.previous = t.history.previous();
    }
  }
  costs_.masksSeconds += secondsSince(masksStart);
  return {};
}

nlohmann::json RunMetrics::score(std::size_t config, const CpuFrameResult& r, bool timed, Image& previousAo,
                                 Convergence& convergence) const {
  const Track& track = tracks_.at(trackOf_.at(config));
  const Image& reference = track.reference;
  const FrameMasks* masks = track.masks;
  std::optional<double> eOut, eRaw, eTruth, eTruthVis, eThinVis, eBent, eFlicker, eGhost, eDisocc, eFar, farWeight,
      darkening, refChange, eFlickerResampled, refChangeResampled, eStability;
  nlohmann::json young = nullptr;
  nlohmann::json youngTruth = nullptr;
  nlohmann::json youngPixels = nullptr;
  if (scored_) {
    eOut = rmse(r.ao, reference, geometry_);
    eRaw = rmse(r.rawAo, reference, geometry_);
    darkening = meanDarkening(reference, geometry_);
  }
  if (traced_) {
    eTruth = rmse(r.ao, truth_.obscurance, geometry_);
    eTruthVis = rmse(r.ao, truth_.visibility, geometry_);
    if (truth_.behindThin.size() == r.ao.pixels.size()) {
      eThinVis = maskedRmse(r.ao, truth_.visibility, truth_.behindThin);
    }
    if (r.bentNormals.pixels.size() == truth_.bentNormal.size()) {  // the configuration estimates them
      eBent = meanAngleDegrees(r.bentNormals.pixels, truth_.bentNormal, geometry_);
    }
  }
  if (masks != nullptr) {
    if (track.previous != nullptr && !previousAo.pixels.empty()) {
      eFlicker = flicker(r.ao, previousAo, reference, track.previous->reference, masks->previous);
      refChange = referenceChange(reference, track.previous->reference, masks->previous);
      eFlickerResampled =
          flickerResampled(r.ao, previousAo, reference, track.previous->reference, masks->previousFootprint);
      refChangeResampled = referenceChange(reference, track.previous->reference, masks->previousFootprint);
    }
    if (track.previous != nullptr && previousAo.pixels.size() == r.ao.pixels.size()) {
      eStability = stability(r.ao, previousAo, masks->previousFootprint, masks->stable);
    }
    const YoungError y = youngError(r.ao, reference, masks->age);
    young = byAge(y);
    youngPixels = nlohmann::json(std::vector<std::size_t>(std::begin(y.pixels), std::end(y.pixels)));
    if (traced_) {
      youngTruth = byAge(youngError(r.ao, truth_.obscurance, masks->age));
    }
    eGhost = maskedRmse(r.ao, reference, masks->ghost);
    eDisocc = maskedRmse(r.ao, reference, masks->disoccluded);
    if (masks->farPixels > 0) {
      eFar = maskedRmse(r.ao, reference, masks->farFromMovers);
      if (r.historyUsed && r.similarity.pixels.size() == masks->farFromMovers.size()) {
        double sum = 0.0;
        for (std::size_t i = 0; i < masks->farFromMovers.size(); ++i) {
          sum += masks->farFromMovers[i] != 0 ? r.similarity.pixels[i] : 0.0f;
        }
        farWeight = sum / static_cast<double>(masks->farPixels);
      }
    }
    previousAo = r.ao;
    if (cut_) {
      convergence.reference.startShot();
      convergence.truth.startShot();
    }
    convergence.reference.add(r.ao, reference, *masks, &r.rawAo);
    if (traced_) {
      convergence.truth.add(r.ao, truth_.obscurance, *masks, &r.rawAo);
    } else {
      convergence.truth.follow(*masks);
    }
  }
  return {{"frame", frame_},
          {"cut", cut_},
          {"history_used", r.historyUsed},
          {"rmse_converged", orNull(eOut)},
          {"rmse_raw_converged", orNull(eRaw)},
          {"rmse_raytraced", orNull(eTruth)},
          {"rmse_raytraced_visibility", orNull(eTruthVis)},
          {"rmse_thin_visibility", orNull(eThinVis)},
          {"surface_normal_error_deg", traced_ ? orNull(surfaceNormalError_) : nlohmann::json(nullptr)},
          {"bent_normal_error_deg", orNull(eBent)},
          {"flicker", orNull(eFlicker)},
          {"flicker_resampled", orNull(eFlickerResampled)},
          {"stability", orNull(eStability)},
          {"stable_pixels", masks ? nlohmann::json(masks->stablePixels) : nlohmann::json(nullptr)},
          {"young_error_by_age", young},
          {"young_error_raytraced_by_age", youngTruth},
          {"young_pixels_by_age", youngPixels},
          {"ghosting", orNull(eGhost)},
          {"disocclusion_error", orNull(eDisocc)},
          {"far_error", orNull(eFar)},
          {"far_history_weight", orNull(farWeight)},
          {"far_pixels", masks ? nlohmann::json(masks->farPixels) : nlohmann::json(nullptr)},
          {"reference_darkening", orNull(darkening)},
          {"reference_change", orNull(refChange)},
          {"reference_change_resampled", orNull(refChangeResampled)},
          {"ghost_pixels", masks ? nlohmann::json(masks->ghostPixels) : nlohmann::json(nullptr)},
          {"disoccluded_pixels", masks ? nlohmann::json(masks->disoccludedPixels) : nlohmann::json(nullptr)},
          {"taps_per_pixel", timed ? nlohmann::json(r.tapsPerPixel) : nlohmann::json(nullptr)},
          {"ms", timed ? nlohmann::json(r.times.total) : nlohmann::json(nullptr)},
          {"ms_per_pass", timed ? passTimes(r.times) : nlohmann::json(nullptr)}};
}

nlohmann::json RunMetrics::summary(const nlohmann::json& perFrame, const Convergence& curves) const {
  const ConvergenceCurve& convergence = curves.reference;
  const auto first = static_cast<std::size_t>(firstScored_);
  auto meanOf = [&perFrame](const char* key, std::size_t from) { return meanFrom(seriesOf(perFrame, key), from); };
  auto timedMean = [&meanOf](const char* key) {  // over every timed frame; 0 without any
    const nlohmann::json m = meanOf(key, 0);
    return m.is_null() ? nlohmann::json(0.0) : m;
  };
  PassTimes sum;
  int timed = 0;
  for (const auto& f : perFrame) {
    if (f["ms_per_pass"].is_object()) {
      const auto& p = f["ms_per_pass"];
      sum += PassTimes{p["validate"].get<double>(), p["csz"].get<double>(),      p["mips"].get<double>(),
                       p["ao"].get<double>(),       p["temporal"].get<double>(), p["blur"].get<double>(),
                       p["resample"].get<double>(), f["ms"].get<double>()};
      ++timed;
    }
  }
  const std::vector<std::optional<double>> curve = convergence.curve();
  nlohmann::json curveJson = nlohmann::json::object();
  for (std::size_t k = 0; k < curve.size(); ++k) {
    curveJson[std::to_string(ConvergenceCurve::kAges[k])] = orNull(curve[k]);
  }
  nlohmann::json perShot = nlohmann::json::array();
  for (const auto& h : convergence.halfLifePerShot()) {
    perShot.push_back(orNull(h));
  }
  const YoungError young = pooledYoungError(perFrame, "young_error_by_age", first);
  const YoungError youngTruth = pooledYoungError(perFrame, "young_error_raytraced_by_age", first);
  return {
      {"rmse_converged", meanOf("rmse_converged", first)},
      {"rmse_raw_converged", meanOf("rmse_raw_converged", first)},
      {"rmse_first_frame", firstScored_},
      {"taps_per_pixel", timedMean("taps_per_pixel")},
      {"ms_per_frame", timedMean("ms")},
      {"ms_per_pass", passTimes(sum / std::max(1, timed))},
      {"rmse_raytraced", meanOf("rmse_raytraced", first)},
      {"rmse_raytraced_visibility", meanOf("rmse_raytraced_visibility", first)},
      {"rmse_thin_visibility", meanOf("rmse_thin_visibility", first)},
      {"surface_normal_error_deg", meanOf("surface_normal_error_deg", first)},
      {"bent_normal_error_deg", meanOf("bent_normal_error_deg", first)},
      {"flicker", meanOf("flicker", first)},
      {"flicker_resampled", meanOf("flicker_resampled", first)},
      {"stability", meanOf("stability", first)},
      {"young_error", orNull(young.rmse())},
      {"young_error_age0", orNull(young.rmse(0))},
      {"young_error_age1", orNull(young.rmse(1))},
      {"young_error_age2", orNull(young.rmse(2))},
      {"young_error_raytraced", orNull(youngTruth.rmse())},
      {"young_error_raytraced_age0", orNull(youngTruth.rmse(0))},
      {"young_error_raytraced_age1", orNull(youngTruth.rmse(1))},
      {"young_pixels", young.pixels[0] + young.pixels[1] + young.pixels[2]},
      {"ghosting", meanOf("ghosting", first)},
      {"disocclusion_error", meanOf("disocclusion_error", first)},
      {"far_error", meanOf("far_error", first)},
      {"far_history_weight", meanOf("far_history_weight", first)},
      {"reference_darkening", meanOf("reference_darkening", first)},
      {"reference_change", meanOf("reference_change", first)},
      {"reference_change_resampled", meanOf("reference_change_resampled", first)},
      {"convergence_frames", orNull(convergence.halfLife())},
      {"convergence_gain", orNull(convergence.gain())},
      {"lag", orNull(convergence.lag())},
      {"lag_raytraced", orNull(curves.truth.lag())},
      {"convergence_curve", curveJson},
      {"convergence_cohort", convergence.cohort()},
      {"convergence_frames_per_shot", perShot},
  };
}

std::optional<double> RunMetrics::truthStandardError() const {
  if (truthNoise_.empty()) {
    return std::nullopt;
  }
  double noise = 0.0;
  for (double v : truthNoise_) {
    noise += v / static_cast<double>(truthNoise_.size());
  }
  return noise;
}

}  // namespace tsao::harness
