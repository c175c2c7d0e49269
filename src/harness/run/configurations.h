// The configurations of a run: named settings (the presets of `tsao compare`), and the effect
// that renders one configuration on the chosen backend (CPU, or Vulkan through the library's
// public API), giving the CPU result's shape either way.
#ifndef TSAO_HARNESS_CONFIGURATIONS_H
#define TSAO_HARNESS_CONFIGURATIONS_H

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/scene/gbuffer.h"
#include "tsao/cpu.h"
#include "tsao/tsao.h"

namespace tsao::harness {

// A named configuration of the effect: its settings and the guard band it is handed (pixels of
// depth beyond the output on every side, tsao.h's OutputRect; 0: none).
struct NamedConfig {
  std::string name;
  Settings settings;
  int band = 0;
  // A preset's band as a share of the output's height (0: none), turned into `band` for a run's
  // size by bandFor(); `tsao run --band` gives pixels instead.
  float bandShare = 0.0f;
};

// The presets' guard band (the levels' too: tsao::qualityBandShare): 6% of the output's height
// on every side, G3D's 64 pixels at 1080p
// (FIELD-NOTES.md, "Beyond one layer"); what it buys and costs: docs/log/DECISIONS.md and
// docs/log/PERFORMANCE.md, "2026-12-24: the guard band".
inline constexpr float kDefaultBandShare = 0.06f;
// `share` of `height`, rounded up: the band in pixels.
inline int bandFor(float share, int height) {
  return share > 0.0f ? static_cast<int>(std::ceil(share * static_cast<float>(height))) : 0;
}

// The widest guard band the harness renders: 1024 pixels (a G3D-style band is 64 at 1080p).
inline constexpr int kMaxGuardBand = 1024;
// A band is in [0, kMaxGuardBand] and no wider than the output's smaller side; the message names
// `what` (an option or a configuration).
Status checkGuardBand(int band, int width, int height, const std::string& what);

// The library's defaults until 2026-12-24 (SAO), set on `s`: the `default-2026-12` preset and
// the base of every preset but the quality levels'.
void defaults2026_12(Settings& s);

// The presets of `tsao compare`, in report order: the library's defaults, those of 2026-12, the
// article's configuration ("seed"), plain SAO, the ablations, each choice the article leaves
// open, the estimators, the band and the layer, the filters, the quality levels.
const std::vector<NamedConfig>& comparePresets();

// Looks a preset up by name; the error names the close matches.
Status findPreset(const std::string& name, NamedConfig& out);
// The presets whose names are near `name` (a few edits away, or containing it), nearest first,
// at most 5: what an unknown name's error offers.
std::vector<std::string> closePresets(const std::string& name);

// Settings as a JSON object, every field by its table name.
nlohmann::json settingsJson(const Settings& settings);

// Where and how a configuration runs.
struct BackendOptions {
  std::string backend = "cpu";  // "cpu" or "vulkan"
  int device = -1;              // Vulkan device index (`tsao info`), -1: the first suitable
  bool validation = false;      // Vulkan validation layers; any message fails the frame
  bool inputNormals = false;    // hand the effect the G-buffer's normals (else from depth)
  bool movingMask = true;       // hand the effect the moving mask (else from motion)
};

// One configuration's effect on one backend. Not copyable: it owns the effect's history (and,
// on Vulkan, a device and a context).
class ConfigEffect {
 public:
  ConfigEffect();
  ~ConfigEffect();
  ConfigEffect(const ConfigEffect&) = delete;
  ConfigEffect& operator=(const ConfigEffect&) = delete;

  Status init(const BackendOptions& options, const Settings& settings, int band = 0);
  // Whether the settings use a second depth layer (layerTaps, layerThickness): the run renders
  // one for them and hands it over.
  static bool usesLayer(const Settings& s) {
    return s.layerTaps || (s.layerThickness && s.estimator == Estimator::Bitmask);
  }
  // Renders one frame; `timed` tells whether result().times holds measured times (Vulkan's GPU
  // times arrive a frame late, so the newest ready frame's are reported).
  Status render(const GBuffer& gb, bool& timed);
  // How many frames before the last one rendered the times (and tap count) in result() are of:
  // 0 on the CPU, usually 1 on Vulkan.
  int timesLate() const;
  const CpuFrameResult& result() const;
  const std::string& deviceName() const;
  // Memory the effect holds now (Vulkan: device memory; the CPU: its images), and the compute
  // dispatches of the last Vulkan frame (0 on the CPU).
  std::uint64_t memoryBytes() const;
  int dispatches() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tsao::harness

#endif
