#include "harness/configurations.h"

#include <fmt/format.h>

#ifdef TSAO_HAS_VULKAN
#include "harness/vulkan_device.h"
#include "harness/vulkan_effect.h"
#endif

namespace tsao::harness {

// The GTAO presets' power: between the corner scene's best converged value (1.25) and the
// hall's temporal one (1.5); tuned on those two only (docs/DECISIONS.md, "GTAO").
constexpr float kGtaoPresetPower = 1.25f;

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
    // The other sample sequences (shaders/shared/noise.h).
    add("seed-ign", [](Settings& s) { s.sampleSequence = SampleSequence::Ign; });
    add("seed-r2-blue", [](Settings& s) { s.sampleSequence = SampleSequence::R2Blue; });
    add("seed-stbn", [](Settings& s) { s.sampleSequence = SampleSequence::Stbn; });
    add("seed-hilbert-r2", [](Settings& s) { s.sampleSequence = SampleSequence::HilbertR2; });
    // Rejection kept local to where the history is wrong, and the history's frame count
    // (docs/ALGORITHM.md, decisions 9-11).
    add("seed-moving-in-range", [](Settings& s) { s.movingSamplesInRange = true; });
    add("seed-samples-disocclusion", [](Settings& s) { s.samplesHistoryDisocclusion = true; });
    add("seed-confidence", [](Settings& s) { s.historyConfidence = true; });
    add("seed-local", [](Settings& s) {
      s.movingSamplesInRange = true;
      s.samplesHistoryDisocclusion = true;
      s.historyConfidence = true;
    });
    add("seed-local-ign", [](Settings& s) {
      s.movingSamplesInRange = true;
      s.samplesHistoryDisocclusion = true;
      s.historyConfidence = true;
      s.sampleSequence = SampleSequence::Ign;
    });
    // GTAO (shaders/shared/gtao.h) at the article's 6 taps (one slice, 3 steps a side) under
    // the same temporal filter; IGN and the power: docs/DECISIONS.md, "GTAO".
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

struct ConfigEffect::Impl {
  BackendOptions options;
  Settings settings;
  CpuEffect cpu;
  CpuFrameResult asCpu;
  std::string deviceName = "cpu";
  std::uint64_t lastTimed = ~0ull;
#ifdef TSAO_HAS_VULKAN
  std::unique_ptr<VulkanDevice> device;
  std::unique_ptr<VulkanEffect> vulkan;
  VulkanFrameResult vk;

  // The Vulkan result in the CPU result's shape.
  void convert(const GBuffer& gb) {
    CpuFrameResult& r = asCpu;
    r.ao = vk.ao;
    r.rawAo = vk.rawAo;
    r.depthSimilarity = vk.depthSimilarity;
    r.velocitySimilarity = vk.velocitySimilarity;
    r.samplesSimilarity = vk.samplesSimilarity;
    r.similarity = vk.similarity;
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
  return impl_->options.backend == "cpu" ? impl_->cpu.result() : impl_->asCpu;
}

const std::string& ConfigEffect::deviceName() const { return impl_->deviceName; }

Status ConfigEffect::init(const BackendOptions& o, const Settings& settings) {
  Impl& m = *impl_;
  m.options = o;
  m.settings = settings;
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
  return VulkanEffect::create(*m.device, m.vulkan);
#else
  return Status::error("this build of tsao has no Vulkan backend (configure with -DTSAO_VULKAN=ON)");
#endif
}

Status ConfigEffect::render(const GBuffer& gb, bool& timed) {
  Impl& m = *impl_;
  const BackendOptions& o = m.options;
  if (o.backend == "cpu") {
    timed = true;
    return m.cpu.render(m.settings, gb.inputs(o.inputNormals, o.movingMask));
  }
#ifdef TSAO_HAS_VULKAN
  if (Status st = m.vulkan->render(m.settings, gb, o.inputNormals && gb.hasNormals, o.movingMask && gb.hasMovingMask,
                                   m.vk);
      !st) {
    return st;
  }
  if (o.validation && !m.device->validationMessages().empty()) {
    return Status::error("Vulkan validation: " + m.device->validationMessages().front());
  }
  m.convert(gb);
  timed = m.vk.haveTimes && m.vk.times.frameIndex != m.lastTimed;
  if (timed) {
    m.lastTimed = m.vk.times.frameIndex;
    m.asCpu.times = m.vk.times.passes;
    m.asCpu.tapsPerPixel = m.vk.times.tapsPerPixel;
  }
  return {};
#else
  timed = false;
  return Status::error("no Vulkan backend in this build");
#endif
}

}  // namespace tsao::harness
