#include "harness/run/configurations.h"

#include <algorithm>
#include <utility>

#include <fmt/format.h>

#ifdef TSAO_HAS_VULKAN
#include "harness/vulkan/vulkan_device.h"
#include "harness/vulkan/vulkan_effect.h"
#endif

namespace tsao::harness {

// The GTAO presets' power: the library's default since 2026-12-24, said here so that the
// presets measured before then keep theirs whatever the default becomes.
constexpr float kGtaoPresetPower = 1.25f;

// The library's defaults until 2026-12-24, when `high` (the bitmask) took their place: SAO, the
// estimate unpowered, no second layer. The `default-2026-12` preset, and the base of every
// preset measured before then, so that the tables in docs/ keep meaning what they say.
void defaults2026_12(Settings& s) {
  s.estimator = Estimator::Sao;
  s.gtaoPower = 1.0f;
  s.layerTaps = false;
}

// The article's configuration, whatever the library's defaults become: SAO, its sample
// sequence, no frame count in the history, and the constants as first set by hand on the hall.
void articleConfiguration(Settings& s) {
  defaults2026_12(s);
  s.sampleSequence = SampleSequence::HaltonBayer;
  s.historyConfidence = false;
  s.lowVelocitySimilarity = 0.9f;
  s.highVelocitySimilarity = 0.3f;
  s.velocityScalar = 0.05f;
  s.movingSamplesScalar = 0.5f;
  s.movingSamplesMinSimilarity = 0.1f;
  s.samplesSmoothing = 0.9f;
  s.depthMinSimilarity = 0.0f;
  s.intensity = 0.4f;
}

// The accumulating filter as measured on the eight scenes (docs/log/DECISIONS.md, "2026-12-18: the
// accumulating filter"): 16 frames, a Catmull-Rom history where its footprint is whole, and a
// blur that steps back to a quarter of its strength as the history grows. 16 frames rather than
// 32: the same on the still lab scenes, and the Cornell box's orbit lags with 32 (error 0.032
// against 0.024). No view-change cap since 2026-12-24: chosen by the truth and by stability, not
// by the screen-space reference (docs/log/DECISIONS.md, "2026-12-24 (latest)").
static void accumulatingFilter(Settings& s) {
  s.temporalFilter = TemporalFilter::Accumulate;
  s.historyFrames = 16;
  s.viewChangeScale = 0.0f;  // the setting's default too; said here so the preset reads whole
  s.cubicHistory = true;
  s.blurHistoryScale = 1.0f;
  s.blurMinStrength = 0.25f;
}

// One table, one entry a preset, in the order `tsao run --presets` lists them. It is longer than
// the 100-line guide for functions (CONTRIBUTING.md) because splitting a table would scatter it.
const std::vector<NamedConfig>& comparePresets() {
  static const std::vector<NamedConfig> presets = [] {
    std::vector<NamedConfig> p;
    // A preset of the defaults of 2026-12 with an edit (every preset but the levels').
    auto add = [&p](const char* name, auto edit) {
      Settings s;
      defaults2026_12(s);
      edit(s);
      p.push_back({name, s});
    };
    // The quality levels (tsao::qualitySettings, each with its guard band).
    auto level = [&p](Quality q, std::string name) {
      p.push_back({std::move(name), qualitySettings(q), 0, qualityBandShare(q)});
    };
    // The article's configuration with one change.
    auto seed = [&add](const char* name, auto edit) {
      add(name, [&edit](Settings& s) {
        articleConfiguration(s);
        edit(s);
      });
    };
    level(Quality::High, "default");           // the library's defaults, `high` (DECISIONS.md says why each)
    add("default-2026-12", [](Settings&) {});  // the defaults until 2026-12-24 (SAO)
    seed("seed", [](Settings&) {});            // the article's configuration
    // Plain SAO as published: 11 taps on 7 spiral turns, its per-pixel spin, no per-frame
    // rotation or dither, no history, its 4-tap stride-2 blur.
    seed("sao", [](Settings& s) {
      s.tapCount = 11;
      s.spiralTurns = 7;
      s.haltonRotation = false;
      s.radiusDither = false;
      s.temporal = false;
      s.blurRadius = 4;
      s.blurStride = 2;
    });
    seed("seed-no-temporal", [](Settings& s) { s.temporal = false; });
    seed("seed-no-depth", [](Settings& s) { s.depthTerm = false; });
    seed("seed-no-velocity", [](Settings& s) { s.velocityTerm = false; });
    seed("seed-no-samples", [](Settings& s) { s.samplesTerm = false; });
    // Each choice the article leaves open, the other way (docs/ALGORITHM.md, DECISIONS.md).
    seed("seed-or-mips", [](Settings& s) { s.movingBitMips = MovingBitMips::Or; });
    seed("seed-min-smoothing", [](Settings& s) { s.samplesSmoothingMode = SamplesSmoothing::Min; });
    seed("seed-printed-combine", [](Settings& s) { s.combine = SimilarityCombine::Printed; });
    seed("seed-printed-ratio", [](Settings& s) { s.depthRatio = DepthRatio::Printed; });
    seed("seed-clamped-accumulation", [](Settings& s) { s.linearAccumulation = false; });
    seed("seed-sao-blur", [](Settings& s) {
      s.blurRadius = 4;
      s.blurStride = 2;
    });
    seed("seed-blur-history", [](Settings& s) { s.blurHistory = true; });
    // The other sample sequences (shaders/shared/noise.h).
    seed("seed-ign", [](Settings& s) { s.sampleSequence = SampleSequence::Ign; });
    seed("seed-r2-blue", [](Settings& s) { s.sampleSequence = SampleSequence::R2Blue; });
    seed("seed-stbn", [](Settings& s) { s.sampleSequence = SampleSequence::Stbn; });
    seed("seed-hilbert-r2", [](Settings& s) { s.sampleSequence = SampleSequence::HilbertR2; });
    // Rejection kept local to where the history is wrong, the history's frame count, its
    // filter (docs/ALGORITHM.md, decisions 9-12).
    seed("seed-moving-in-range", [](Settings& s) { s.movingSamplesInRange = true; });
    seed("seed-samples-disocclusion", [](Settings& s) { s.samplesHistoryDisocclusion = true; });
    seed("seed-confidence", [](Settings& s) { s.historyConfidence = true; });
    seed("seed-cubic-history", [](Settings& s) { s.cubicHistory = true; });
    seed("seed-local", [](Settings& s) {
      s.movingSamplesInRange = true;
      s.samplesHistoryDisocclusion = true;
      s.historyConfidence = true;
    });
    // The defaults of 2026-12 with each history choice that is not one of them.
    add("default-local", [](Settings& s) {
      s.movingSamplesInRange = true;
      s.samplesHistoryDisocclusion = true;
    });
    add("default-cubic-history", [](Settings& s) { s.cubicHistory = true; });
    // The defaults of 2026-12 with the article's hand-set constants and intensity: where `tsao
    // tune` started from (docs/TUNING.md).
    add("default-untuned", [](Settings& s) {
      Settings defaults;
      defaults2026_12(defaults);
      articleConfiguration(s);
      s.sampleSequence = defaults.sampleSequence;
      s.historyConfidence = defaults.historyConfidence;
    });
    // GTAO (shaders/shared/gtao.h) at the article's 6 taps (one slice, 3 steps a side) under
    // the same temporal filter; IGN and the power: docs/log/DECISIONS.md, "GTAO".
    auto gtao = [](Settings& s) {
      s.estimator = Estimator::Gtao;
      s.sampleSequence = SampleSequence::Ign;
      s.gtaoPower = kGtaoPresetPower;
    };
    add("gtao", gtao);
    add("gtao-no-temporal", [&](Settings& s) {
      gtao(s);
      s.temporal = false;
    });
    add("gtao-halton-bayer", [&](Settings& s) {
      gtao(s);
      s.sampleSequence = SampleSequence::HaltonBayer;
    });
    // The visibility bitmask (shaders/shared/gtao.h): GTAO's preset with sectors and a
    // thickness instead of horizons.
    auto bitmask = [&gtao](Settings& s) {
      gtao(s);
      s.estimator = Estimator::Bitmask;
    };
    add("bitmask", bitmask);
    // Both with the bent normal (bentNormals; docs/ALGORITHM.md, "3d. Bent normals"), which
    // bent_normal_error_deg scores.
    add("gtao-bent", [&](Settings& s) {
      gtao(s);
      s.bentNormals = true;
    });
    add("bitmask-bent", [&](Settings& s) {
      bitmask(s);
      s.bentNormals = true;
    });
    // Beyond one layer of depth (docs/ALGORITHM.md, 7 and 8): the guard band, and the second
    // depth layer's uses (which the run renders a layer for), alone and together.
    auto banded = [&add, &p](const char* name, auto edit) {
      add(name, edit);
      p.back().bandShare = kDefaultBandShare;
    };
    auto layerTaps = [](Settings& s) { s.layerTaps = true; };
    auto bothUses = [](Settings& s) {
      s.layerTaps = true;
      s.layerThickness = true;
    };
    banded("default-band", [](Settings&) {});
    banded("gtao-band", gtao);
    banded("bitmask-band", bitmask);
    add("default-layer", layerTaps);
    add("gtao-layer", [&](Settings& s) {
      gtao(s);
      layerTaps(s);
    });
    add("bitmask-layer-taps", [&](Settings& s) {
      bitmask(s);
      layerTaps(s);
    });
    add("bitmask-layer-thickness", [&](Settings& s) {
      bitmask(s);
      s.layerThickness = true;
    });
    add("bitmask-layer", [&](Settings& s) {
      bitmask(s);
      bothUses(s);
    });
    banded("bitmask-band-layer", [&](Settings& s) {
      bitmask(s);
      bothUses(s);
    });
    banded("bitmask-band-layer-taps", [&](Settings& s) {
      bitmask(s);
      layerTaps(s);
    });
    banded("gtao-band-layer", [&](Settings& s) {
      gtao(s);
      layerTaps(s);
    });
    // The accumulating filter (temporalFilter = accumulate; docs/log/DECISIONS.md, "The
    // accumulating filter"), then each of its rules taken out alone.
    add("accumulate", accumulatingFilter);
    auto acc = [&add](const char* name, auto edit) {
      add(name, [&edit](Settings& s) {
        accumulatingFilter(s);
        edit(s);
      });
    };
    acc("accumulate-32", [](Settings& s) { s.historyFrames = 32; });
    acc("accumulate-view-change", [](Settings& s) { s.viewChangeScale = 8.0f; });
    acc("accumulate-no-clamp", [](Settings& s) { s.historyClampSigma = 0.0f; });
    acc("accumulate-no-anti-lag", [](Settings& s) { s.antiLag = 0.0f; });
    acc("accumulate-no-samples", [](Settings& s) { s.samplesTerm = false; });
    acc("accumulate-full-blur", [](Settings& s) { s.blurHistoryScale = 0.0f; });
    acc("accumulate-bilinear", [](Settings& s) { s.cubicHistory = false; });
    acc("accumulate-r2-blue", [](Settings& s) { s.sampleSequence = SampleSequence::R2Blue; });
    acc("gtao-accumulate", [&gtao](Settings& s) { gtao(s); });
    // More taps where the history is short (youngEvaluations; docs/ALGORITHM.md, 4d): two
    // evaluations more in young tiles, on today's default, on the 2026-12 default and under
    // the accumulating filter (docs/log/DECISIONS.md, "2026-12-25").
    level(Quality::High, "default-young");
    p.back().settings.youngEvaluations = 2;
    add("default-2026-12-young", [](Settings& s) { s.youngEvaluations = 2; });
    acc("accumulate-young", [](Settings& s) { s.youngEvaluations = 2; });
    // The quality levels (`high` is `default` under a second name; docs/log/DECISIONS.md,
    // "2026-12-24 (later): the quality levels"), the levels of 2026-12 (SAO at half and full
    // resolution), and half resolution's other downsample choices (docs/log/DECISIONS.md,
    // "2026-12-18 (later): half resolution").
    for (Quality q : {Quality::Low, Quality::Medium, Quality::High, Quality::Ultra}) {
      level(q, std::string(qualityName(q)));
    }
    // The half levels until 2026-12-25 (4 and 6 taps), beside today's.
    auto halfLevel = [&p](const char* name, int taps) {
      Settings s;
      s.resolution = Resolution::Half;
      s.tapCount = taps;
      p.push_back({name, s});
    };
    halfLevel("low-2026-12-25", 4);
    halfLevel("medium-2026-12-25", 6);
    add("low-2026-12", [](Settings& s) {
      s.resolution = Resolution::Half;
      s.tapCount = 4;
      s.spiralTurns = 3;
    });
    add("medium-2026-12", [](Settings& s) { s.resolution = Resolution::Half; });
    add("ultra-2026-12", [](Settings& s) {
      s.tapCount = 12;
      s.spiralTurns = 7;
    });
    add("half-farthest", [](Settings& s) {
      s.resolution = Resolution::Half;
      s.downsampleDepth = DownsampleDepth::Farthest;
    });
    add("half-checkerboard", [](Settings& s) {
      s.resolution = Resolution::Half;
      s.downsampleDepth = DownsampleDepth::Checkerboard;
    });
    return p;
  }();
  return presets;
}

Status checkGuardBand(int band, int width, int height, const std::string& what) {
  if (band < 0 || band > kMaxGuardBand || band > std::min(width, height)) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("{}: a guard band of {} pixels is out of range: [0, {}] and at most the output's "
                                     "smaller side ({} for {}x{})",
                                     what, band, kMaxGuardBand, std::min(width, height), width, height));
  }
  return {};
}

namespace {

// Edits (insert, delete, replace a character) between a and b.
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) {
    row[j] = j;
  }
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::vector<std::string> closePresets(const std::string& name) {
  // Within a third of the name's length in edits (at least 2), or containing it (at least 3
  // characters): nearest first, at most 5.
  std::vector<std::pair<std::size_t, std::string>> near;
  for (const NamedConfig& c : comparePresets()) {
    const std::size_t d = editDistance(name, c.name);
    if (d <= std::max<std::size_t>(2, name.size() / 3) ||
        (name.size() >= 3 && c.name.find(name) != std::string::npos)) {
      near.emplace_back(d, c.name);
    }
  }
  std::stable_sort(near.begin(), near.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (std::size_t i = 0; i < near.size() && i < 5; ++i) {
    out.push_back(near[i].second);
  }
  return out;
}

Status findPreset(const std::string& name, NamedConfig& out) {
  for (const NamedConfig& c : comparePresets()) {
    if (c.name == name) {
      out = c;
      return {};
    }
  }
  const std::vector<std::string> near = closePresets(name);
  const std::string hint = near.empty() ? std::string() : fmt::format("; did you mean {}?", fmt::join(near, ", "));
  return Status::error(ErrorCode::InvalidArgument,
                       fmt::format("preset '{}' is not known{} (`tsao compare --list` names all {})", name, hint,
                                   comparePresets().size()));
}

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

namespace {

// At half resolution the debug images have the half frame's size: each pixel of the frame
// takes its block's texel, so that metrics and debug views line up with the output.
void debugImagesToFrameSize(CpuFrameResult& r) {
  const int w = r.ao.width;
  const int h = r.ao.height;
  for (Image* im : {&r.rawAo, &r.depthSimilarity, &r.velocitySimilarity, &r.samplesSimilarity, &r.similarity, &r.moving,
                    &r.movingTaps, &r.mipLevel, &r.historyFrames}) {
    if ((im->width == w && im->height == h) || im->pixels.empty()) {
      continue;
    }
    Image full;
    full.resize(w, h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        full.at(x, y) = im->at(std::min(x / 2, im->width - 1), std::min(y / 2, im->height - 1));
      }
    }
    *im = std::move(full);
  }
}

}  // namespace

struct ConfigEffect::Impl {
  BackendOptions options;
  Settings settings;
  int band = 0;  // the guard band handed to the effect (GBuffer::inputs)
  CpuEffect cpu;
  CpuFrameResult asCpu;
  std::string deviceName = "cpu";
  std::uint64_t lastTimed = ~0ull;
  int late = 0;  // timesLate()
#ifdef TSAO_HAS_VULKAN
  std::unique_ptr<VulkanDevice> device;
  std::unique_ptr<VulkanEffect> vulkan;
  VulkanFrameResult vk;

  // The Vulkan result in the CPU result's shape.
  void convert(const GBuffer& gb) {
    CpuFrameResult& r = asCpu;
    r.ao = vk.ao;
    r.bentNormals = vk.bentNormals;
    r.rawAo = vk.rawAo;
    r.depthSimilarity = vk.depthSimilarity;
    r.velocitySimilarity = vk.velocitySimilarity;
    r.samplesSimilarity = vk.samplesSimilarity;
    r.similarity = vk.similarity;
    r.historyFrames = vk.historyFrames;
    r.movingTaps = vk.movingTaps;
    r.mipLevel = vk.mipLevel;
    r.moving = vk.csz;
    for (float& v : r.moving.pixels) {
      v = v < 0.0f ? 1.0f : 0.0f;
    }
    r.historyUsed = !gb.camera.resetHistory;
  }
#endif
};

ConfigEffect::ConfigEffect() : impl_(std::make_unique<Impl>()) {}
ConfigEffect::~ConfigEffect() = default;

const CpuFrameResult& ConfigEffect::result() const {
  const bool direct = impl_->options.backend == "cpu" && impl_->settings.resolution == Resolution::Full;
  return direct ? impl_->cpu.result() : impl_->asCpu;
}

const std::string& ConfigEffect::deviceName() const { return impl_->deviceName; }

std::uint64_t ConfigEffect::memoryBytes() const {
#ifdef TSAO_HAS_VULKAN
  if (impl_->vulkan) {
    return impl_->vulkan->context().deviceMemoryBytes();
  }
#endif
  return impl_->cpu.memoryBytes();
}

int ConfigEffect::timesLate() const { return impl_->late; }

int ConfigEffect::dispatches() const {
#ifdef TSAO_HAS_VULKAN
  if (impl_->vulkan) {
    return impl_->vulkan->context().lastFrameDispatches();
  }
#endif
  return 0;
}

Status ConfigEffect::init(const BackendOptions& o, const Settings& settings, int band) {
  Impl& m = *impl_;
  m.options = o;
  m.settings = settings;
  m.band = band;
  if (o.backend == "cpu") {
    return {};
  }
#ifdef TSAO_HAS_VULKAN
  VulkanDeviceOptions vo;
  vo.validation = o.validation;
  vo.deviceIndex = o.device;
  if (Status st = VulkanDevice::create(vo, m.device); !st) {
    return st;
  }
  m.deviceName = m.device->deviceName();
  return VulkanEffect::create(*m.device, m.vulkan, false, true, settings.bentNormals, usesLayer(settings));
#else
  return Status::error(ErrorCode::Unsupported,
                       "this build of tsao has no Vulkan backend (configure with -DTSAO_VULKAN=ON)");
#endif
}

Status ConfigEffect::render(const GBuffer& gb, bool& timed) {
  Impl& m = *impl_;
  const BackendOptions& o = m.options;
  if (o.backend == "cpu") {
    timed = true;
    if (Status st = m.cpu.render(m.settings, gb.inputs(o.inputNormals, o.movingMask, m.band, usesLayer(m.settings)));
        !st) {
      return st;
    }
    if (m.settings.resolution == Resolution::Half) {
      m.asCpu = m.cpu.result();
      debugImagesToFrameSize(m.asCpu);
    }
    return {};
  }
#ifdef TSAO_HAS_VULKAN
  if (Status st = m.vulkan->render(m.settings, gb, o.inputNormals && gb.hasNormals, o.movingMask && gb.hasMovingMask,
                                   m.vk, true, m.band, usesLayer(m.settings));
      !st) {
    return st;
  }
  if (o.validation && !m.device->validationMessages().empty()) {
    return Status::error(ErrorCode::Device, "Vulkan validation: " + m.device->validationMessages().front());
  }
  m.convert(gb);
  debugImagesToFrameSize(m.asCpu);
  timed = m.vk.haveTimes && m.vk.times.frameIndex != m.lastTimed;
  if (timed) {
    m.lastTimed = m.vk.times.frameIndex;
    m.late = static_cast<int>(gb.camera.frameIndex - m.vk.times.frameIndex);
    m.asCpu.times = m.vk.times.passes;
    m.asCpu.tapsPerPixel = m.vk.times.tapsPerPixel;
  }
  return {};
#else
  timed = false;
  return Status::error(ErrorCode::Unsupported, "no Vulkan backend in this build");
#endif
}

}  // namespace tsao::harness
