// Runs a scene through one or several configurations of the effect in lock-step (the G-buffer,
// references and ray-traced truth computed once per frame) and writes what a person and later
// tools read: AO frames and debug views of the first configuration, a preview, report.json
// (contract: docs/REPORT.md), compare.json, and report.html.
#ifndef TSAO_HARNESS_SEQUENCE_RUNNER_H
#define TSAO_HARNESS_SEQUENCE_RUNNER_H

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "harness/gbuffer.h"
#include "tsao/tsao.h"

namespace tsao::harness {

// A named configuration of the effect.
struct NamedConfig {
  std::string name;
  Settings settings;
};

// The presets of `tsao compare`, in report order: the article's configuration ("seed": the
// library's defaults), plain SAO, the ablations, and each choice the article leaves open.
const std::vector<NamedConfig>& comparePresets();

// Looks a preset up by name; the error lists the known ones.
Status findPreset(const std::string& name, NamedConfig& out);

struct RunOptions {
  std::string scene = "hall";
  int width = 1280;
  int height = 720;
  int frames = 96;
  std::string backend = "cpu";       // "cpu" or "vulkan"
  int device = -1;                   // Vulkan device index (`tsao info`), -1: the first suitable
  bool validation = false;           // Vulkan validation layers (slow); messages fail the run
  Settings settings;                 // the configuration when `configs` is empty
  std::vector<NamedConfig> configs;  // several configurations, run on the same frames; they share
                                     // radius, intensity and bias, which define the references
  DepthConvention depth = DepthConvention::Standard;
  bool inputNormals = false;  // hand the effect the G-buffer's normals (else from depth)
  bool movingMask = true;     // hand the effect the moving mask (else from motion)
  int referenceTaps = 256;    // taps of the converged reference
  int referenceEvery = 1;     // compute the reference on every Nth frame (and the last);
                              // RMSE is scored on those frames only
  int truthRays = 256;        // rays per pixel of the ray-traced ground truth
  int truthEvery = 8;         // trace it on every Nth frame and the last; 0: never
  bool writeImages = true;    // PNG frames and debug views (first configuration)
  bool writeHtml = true;      // report.html
  std::filesystem::path out;  // output folder (created)
  bool progress = true;       // progress bar on stderr
};

// Checks the options; names the bad one.
Status checkRunOptions(const RunOptions& options);

// Runs the sequence; fills `report` with the first configuration's report (also written to
// out/report.json) and `comparison` with every configuration's summary (out/compare.json).
Status runSequence(const RunOptions& options, nlohmann::json& report, nlohmann::json& comparison);

// The configurations a run uses: `configs`, or one named "run" with `settings`.
std::vector<NamedConfig> runConfigs(const RunOptions& options);

// Settings as a JSON object, every field by its table name.
nlohmann::json settingsJson(const Settings& settings);

}  // namespace tsao::harness

#endif
