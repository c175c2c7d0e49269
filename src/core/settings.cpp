// The settings table: one row per field of tsao::Settings, used by --set, reports and --help,
// and the range checks of Settings::validate().
#include <charconv>
#include <cmath>
#include <functional>
#include <numeric>
#include <string>

#include <fmt/format.h>

#include "tsao/tsao.h"

namespace tsao {
namespace {

struct Row {
  SettingInfo info;
  std::function<double(const Settings&)> get;
  std::function<void(Settings&, double)> set;
  double min = 0;
  double max = 0;
};

template <class T>
Row number(std::string_view name, std::string_view help, T Settings::*field, double lo, double hi) {
  Row r;
  r.info.name = name;
  r.info.help = help;
  r.info.isInt = std::is_integral_v<T>;
  r.get = [field](const Settings& s) { return static_cast<double>(s.*field); };
  r.set = [field](Settings& s, double v) { s.*field = static_cast<T>(v); };
  r.min = lo;
  r.max = hi;
  return r;
}

Row flag(std::string_view name, std::string_view help, bool Settings::*field) {
  Row r;
  r.info.name = name;
  r.info.help = help;
  r.info.isBool = true;
  r.get = [field](const Settings& s) { return s.*field ? 1.0 : 0.0; };
  r.set = [field](Settings& s, double v) { s.*field = v != 0.0; };
  r.min = 0;
  r.max = 1;
  return r;
}

template <class E>
Row choice(std::string_view name, std::string_view help, E Settings::*field, std::vector<std::string_view> names) {
  Row r;
  r.info.name = name;
  r.info.help = help;
  r.info.choices = std::move(names);
  r.get = [field](const Settings& s) { return static_cast<double>(static_cast<int>(s.*field)); };
  r.set = [field](Settings& s, double v) { s.*field = static_cast<E>(static_cast<int>(v)); };
  r.min = 0;
  r.max = static_cast<double>(r.info.choices.size() - 1);
  return r;
}

const std::vector<Row>& rows() {
  static const std::vector<Row> table = {
      choice("estimator",
             "per-pixel estimator: SAO's obscurance, GTAO's visibility, or the visibility bitmask (GTAO's slices "
             "with occluders of a thickness)",
             &Settings::estimator, {"sao", "gtao", "bitmask"}),
      number("gtaoSlices", "GTAO slices per pixel per frame, tapCount / (2 slices) steps a side, [1, 16]",
             &Settings::gtaoSlices, 1, 16),
      number("gtaoPower", "GTAO visibility^power, [0.1, 10]", &Settings::gtaoPower, 0.1, 10),
      number("gtaoFalloff", "GTAO: share of the radius over which occluders fade out, [0.01, 1]",
             &Settings::gtaoFalloff, 0.01, 1),
      number("bitmaskThickness", "bitmask: how far behind each depth sample its occluder reaches, m, [0.001, 100]",
             &Settings::bitmaskThickness, 0.001, 100),
      number("bitmaskDepthThickness", "bitmask: thickness added per metre of the pixel's distance, [0, 1]",
             &Settings::bitmaskDepthThickness, 0, 1),
      flag("layerTaps",
           "second depth layer given: each tap also reads the surface behind the visible one; what occludes more "
           "counts",
           &Settings::layerTaps),
      flag("layerThickness",
           "second depth layer given, bitmask: each sample's thickness reaches to the layer behind it",
           &Settings::layerThickness),
      flag("bentNormals", "also estimate the bent normal from the slices (gtao and bitmask)", &Settings::bentNormals),
      choice("resolution", "resolution of the AO and its filter: full, or half in each axis (upsampled on depth)",
             &Settings::resolution, {"full", "half"}),
      choice("downsampleDepth", "half resolution: which depth of each 2x2 block is kept", &Settings::downsampleDepth,
             {"nearest", "farthest", "checkerboard"}),
      number("radius", "world-space sample radius, scene units, (0, 100]", &Settings::radius, 1e-6, 100),
      number("intensity", "darkening strength, [0, 10]", &Settings::intensity, 0, 10),
      number("bias", "surface offset against self-occlusion, scene units, [0, 1]", &Settings::bias, 0, 1),
      number("tapCount", "depth taps per pixel per frame, [1, 64]", &Settings::tapCount, 1, 64),
      number("spiralTurns", "spiral turns, best coprime with tapCount, [1, 64]", &Settings::spiralTurns, 1, 64),
      number("mipLevels", "depth mip levels including level 0, [1, 8]", &Settings::mipLevels, 1, 8),
      flag("haltonRotation", "per-frame spiral rotation from base-3 Halton", &Settings::haltonRotation),
      flag("pixelSpin", "per-pixel spiral rotation (SAO hash)", &Settings::pixelSpin),
      flag("radiusDither", "4x4 Bayer offset of each tap's radius", &Settings::radiusDither),
      choice("sampleSequence", "how taps turn per pixel and frame (others replace the three switches above)",
             &Settings::sampleSequence, {"halton-bayer", "ign", "r2-blue", "stbn", "hilbert-r2"}),
      choice("movingBitMips", "how depth mips carry the moving bit", &Settings::movingBitMips, {"sampled", "or"}),
      flag("temporal", "accumulate AO through time", &Settings::temporal),
      flag("linearAccumulation", "accumulate unclamped 1 - obscurance; clamp at output", &Settings::linearAccumulation),
      flag("depthTerm", "disocclusion term of the similarity", &Settings::depthTerm),
      flag("velocityTerm", "velocity term of the similarity", &Settings::velocityTerm),
      flag("samplesTerm", "dangerous-samples term of the similarity", &Settings::samplesTerm),
      number("depthMinSimilarity", "DEPTH_MIN_SIMILARITY, [0, 1]", &Settings::depthMinSimilarity, 0, 1),
      choice("depthRatio", "disocclusion ratio: printed prev/current or symmetric min/max", &Settings::depthRatio,
             {"printed", "symmetric"}),
      number("velocityScalar", "VELOCITY_SCALAR, per pixel/frame, [0, 10]", &Settings::velocityScalar, 0, 10),
      number("lowVelocitySimilarity", "LOW_VELOCITY_SIMILARITY, history weight when still, [0, 0.99]",
             &Settings::lowVelocitySimilarity, 0, 0.99),
      number("highVelocitySimilarity", "HIGH_VELOCITY_SIMILARITY, [0, lowVelocitySimilarity]",
             &Settings::highVelocitySimilarity, 0, 0.99),
      number("movingSamplesScalar", "MOVING_SAMPLES_SCALAR, per moving tap, [0, 10]", &Settings::movingSamplesScalar, 0,
             10),
      number("movingSamplesMinSimilarity", "MOVING_SAMPLES_MIN_SIMILARITY, [0, lowVelocitySimilarity]",
             &Settings::movingSamplesMinSimilarity, 0, 0.99),
      number("samplesSmoothing", "lerp factor toward the previous samples term, [0, 1]", &Settings::samplesSmoothing, 0,
             1),
      flag("movingSamplesInRange", "count only moving taps within the radius (that can occlude the pixel)",
           &Settings::movingSamplesInRange),
      flag("samplesHistoryDisocclusion", "weight the stored samples term by the disocclusion term",
           &Settings::samplesHistoryDisocclusion),
      flag("historyConfidence", "cap the history weight at n / (n + 1) for a history of n frames (running mean first)",
           &Settings::historyConfidence),
      flag("cubicHistory", "fetch the history with a clamped Catmull-Rom filter instead of bilinear",
           &Settings::cubicHistory),
      choice("samplesSmoothingMode", "dangerous-samples smoothing keeps min (printed) or max",
             &Settings::samplesSmoothingMode, {"min", "max"}),
      choice("combine", "similarity combination: printed or normalized", &Settings::combine, {"printed", "normalized"}),
      number("motionMovingThreshold", "non-camera motion (pixels) marking a pixel moving without a mask, [0, 100]",
             &Settings::motionMovingThreshold, 0, 100),
      choice("temporalFilter", "temporal filter: the article's similarity or the accumulating running mean",
             &Settings::temporalFilter, {"article", "accumulate"}),
      number("historyFrames", "accumulate: most frames the running mean holds, [2, 255]", &Settings::historyFrames, 2,
             255),
      number("footprintTolerance", "accumulate: share of the camera distance a history texel may differ by, [0.001, 1]",
             &Settings::footprintTolerance, 0.001, 1),
      number("historyClampSigma",
             "accumulate: clamp history to mean +- this many sigma of the current AO; 0 off, [0, 10]",
             &Settings::historyClampSigma, 0, 10),
      number("historyClampRadius", "accumulate: the clamp window's radius in pixels, [1, 2]",
             &Settings::historyClampRadius, 1, 2),
      number("antiLag", "accumulate: shorten the history by how far the clamp moved it; 0 off, [0, 10]",
             &Settings::antiLag, 0, 10),
      number("viewChangeScale",
             "accumulate: history frames / (1 + this * view change in degrees a frame); 0 off, [0, 100]",
             &Settings::viewChangeScale, 0, 100),
      number("blurHistoryScale", "blur strength 1 / sqrt(1 + frames * this) of the history length; 0: full, [0, 10]",
             &Settings::blurHistoryScale, 0, 10),
      number("blurMinStrength", "the least blur strength blurHistoryScale leaves, [0, 1]", &Settings::blurMinStrength,
             0, 1),
      number("historyFixStride",
             "history fix: blur tap spacing at a history of 0 frames, / (1 + n) at n frames; 0 off, [0, 8]",
             &Settings::historyFixStride, 0, 8),
      number("youngEvaluations",
             "young tiles (a pixel's history under youngFrames) take this many more evaluations; 0 off, [0, 3]",
             &Settings::youngEvaluations, 0, 3),
      number("youngFrames", "a pixel is young while its reprojected history holds fewer whole frames, [1, 16]",
             &Settings::youngFrames, 1, 16),
      flag("blur", "depth-aware bilateral blur of the output", &Settings::blur),
      number("blurRadius", "blur taps on each side, [1, 8]", &Settings::blurRadius, 1, 8),
      number("blurStride", "pixels between blur taps, [1, 4]", &Settings::blurStride, 1, 4),
      number("blurSigma", "blur Gaussian sigma in taps, [0.5, 8]", &Settings::blurSigma, 0.5, 8),
      number("blurSharpness", "blur edge sharpness, [0, 10]", &Settings::blurSharpness, 0, 10),
      flag("blurHistory", "store the blurred AO as history", &Settings::blurHistory),
  };
  return table;
}

const Row* findRow(std::string_view name) {
  for (const Row& r : rows()) {
    if (r.info.name == name) {
      return &r;
    }
  }
  return nullptr;
}

std::string formatNumber(double v, bool isInt) {
  if (isInt) {
    return fmt::format("{}", static_cast<long long>(v));
  }
  return fmt::format("{:g}", static_cast<float>(v));
}

std::string knownNames() {
  std::string out;
  for (const Row& r : rows()) {
    out += out.empty() ? "" : ", ";
    out += r.info.name;
  }
  return out;
}

}  // namespace

const std::vector<SettingInfo>& settingsTable() {
  static const std::vector<SettingInfo> infos = [] {
    std::vector<SettingInfo> v;
    for (const Row& r : rows()) {
      v.push_back(r.info);
    }
    return v;
  }();
  return infos;
}

Status setSetting(Settings& settings, std::string_view name, std::string_view value) {
  const Row* row = findRow(name);
  if (row == nullptr) {
    return Status::error(ErrorCode::InvalidSetting,
                         fmt::format("unknown setting '{}'; known settings: {}", name, knownNames()));
  }
  const SettingInfo& info = row->info;
  if (!info.choices.empty()) {
    for (size_t i = 0; i < info.choices.size(); ++i) {
      if (info.choices[i] == value) {
        row->set(settings, static_cast<double>(i));
        return {};
      }
    }
    std::string names;
    for (auto c : info.choices) {
      names += names.empty() ? "" : ", ";
      names += c;
    }
    return Status::error(ErrorCode::InvalidSetting,
                         fmt::format("setting '{}': '{}' is not one of: {}", name, value, names));
  }
  if (info.isBool) {
    if (value == "true" || value == "1" || value == "on") {
      row->set(settings, 1.0);
      return {};
    }
    if (value == "false" || value == "0" || value == "off") {
      row->set(settings, 0.0);
      return {};
    }
    return Status::error(ErrorCode::InvalidSetting,
                         fmt::format("setting '{}': '{}' is not a boolean (true or false)", name, value));
  }
  double v = 0;
  const char* end = value.data() + value.size();
  auto [ptr, ec] = std::from_chars(value.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v)) {
    return Status::error(ErrorCode::InvalidSetting,
                         fmt::format("setting '{}': '{}' is not a finite number", name, value));
  }
  if (info.isInt && v != std::floor(v)) {
    return Status::error(ErrorCode::InvalidSetting,
                         fmt::format("setting '{}': '{}' is not a whole number", name, value));
  }
  if (v < row->min || v > row->max) {
    return Status::error(ErrorCode::InvalidSetting,
                         fmt::format("setting '{}' = {} is out of range [{}, {}]", name, value,
                                     formatNumber(row->min, info.isInt), formatNumber(row->max, info.isInt)));
  }
  row->set(settings, v);
  return {};
}

std::string getSetting(const Settings& settings, std::string_view name) {
  const Row* row = findRow(name);
  if (row == nullptr) {
    return {};
  }
  double v = row->get(settings);
  if (!row->info.choices.empty()) {
    return std::string(row->info.choices[static_cast<size_t>(v)]);
  }
  if (row->info.isBool) {
    return v != 0.0 ? "true" : "false";
  }
  return formatNumber(v, row->info.isInt);
}

Settings qualitySettings(Quality level) {
  Settings s;
  switch (level) {
    // The half levels take more steps than `high`: at half resolution a step costs a quarter,
    // and with one layer and no band 8 and 12 steps on one slice come 0.71-0.95x and 0.55-0.94x
    // GTAO's error on nine scenes, for 0.51x and 0.54x the 2026-12 default's frame on lavapipe
    // (docs/log/DECISIONS.md, "2026-12-25 (later): the levels on what an engine gives").
    case Quality::Low:
      s.resolution = Resolution::Half;
      s.tapCount = 8;
      break;
    case Quality::Medium:
      s.resolution = Resolution::Half;
      s.tapCount = 12;
      // More steps lose less between them, so the power that makes up for it is lower: 1.1
      // against the defaults' 1.25 is closer to the truth on seven of the nine scenes (the
      // same section).
      s.gtaoPower = 1.1f;
      break;
    case Quality::High:
      break;
    case Quality::Ultra:
      s.tapCount = 12;  // one slice, 6 steps a side: 0.55-0.80x GTAO's error where two slices
                        // of 3 give 0.73-0.95x (docs/log/DECISIONS.md, "the quality levels")
      break;
  }
  return s;
}

float qualityBandShare(Quality level) {
  // 6% of the height, G3D's 64 pixels at 1080p: most of what a band gains on the scenes
  // measured, for a depth chain 1.19x the output at 1080p (docs/log/DECISIONS.md, "2026-12-24").
  constexpr float kBandShare = 0.06f;
  return level == Quality::High || level == Quality::Ultra ? kBandShare : 0.0f;
}

int qualityGuardBand(Quality level, int outputHeight) {
  float share = qualityBandShare(level);
  return share > 0.0f && outputHeight > 0 ? static_cast<int>(std::ceil(share * static_cast<float>(outputHeight))) : 0;
}

std::string_view qualityName(Quality level) {
  switch (level) {
    case Quality::Low:
      return "low";
    case Quality::Medium:
      return "medium";
    case Quality::High:
      return "high";
    case Quality::Ultra:
      return "ultra";
  }
  return "unknown";
}

Status Settings::validate() const {
  for (const Row& r : rows()) {
    double v = r.get(*this);
    if (!std::isfinite(v) || v < r.min || v > r.max) {
      return Status::error(
          ErrorCode::InvalidSetting,
          fmt::format("setting '{}' = {} is out of range [{}, {}]", r.info.name, formatNumber(v, r.info.isInt),
                      formatNumber(r.min, r.info.isInt), formatNumber(r.max, r.info.isInt)));
    }
  }
  if (slicedEstimator(estimator) && tapCount % (2 * gtaoSlices) != 0) {
    return Status::error(
        ErrorCode::InvalidSetting,
        fmt::format(
            "setting 'tapCount' = {} is not a multiple of 2 * 'gtaoSlices' = {}: GTAO takes the same number of steps "
            "on both sides of every slice",
            tapCount, 2 * gtaoSlices));
  }
  if (bentNormals && !slicedEstimator(estimator)) {
    return Status::error(ErrorCode::InvalidSetting,
                         "setting 'bentNormals' = true needs a horizon estimator: set 'estimator' to gtao or bitmask "
                         "(SAO's spiral has no directions to average)");
  }
  if (highVelocitySimilarity > lowVelocitySimilarity) {
    return Status::error(ErrorCode::InvalidSetting,
                         fmt::format("setting 'highVelocitySimilarity' = {:g} exceeds 'lowVelocitySimilarity' = {:g}",
                                     highVelocitySimilarity, lowVelocitySimilarity));
  }
  if (movingSamplesMinSimilarity > lowVelocitySimilarity) {
    return Status::error(
        ErrorCode::InvalidSetting,
        fmt::format("setting 'movingSamplesMinSimilarity' = {:g} exceeds 'lowVelocitySimilarity' = {:g}",
                    movingSamplesMinSimilarity, lowVelocitySimilarity));
  }
  return {};
}

}  // namespace tsao
