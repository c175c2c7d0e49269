// Runs a scene through the effect frame by frame and writes what a person and later tools read:
// AO frames, debug views, a preview, report.json (contract: docs/REPORT.md).
#ifndef TSAO_HARNESS_SEQUENCE_RUNNER_H
#define TSAO_HARNESS_SEQUENCE_RUNNER_H

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "harness/gbuffer.h"
#include "tsao/tsao.h"

namespace tsao::harness {

struct RunOptions {
  std::string scene = "hall";
  int width = 1280;
  int height = 720;
  int frames = 96;
  std::string backend = "cpu";      // "cpu" or "vulkan"
  int device = -1;                  // Vulkan device index (`tsao info`), -1: the first suitable
  bool validation = false;          // Vulkan validation layers (slow); messages fail the run
  Settings settings;
  DepthConvention depth = DepthConvention::Standard;
  bool inputNormals = false;        // hand the effect the G-buffer's normals (else from depth)
  bool movingMask = true;           // hand the effect the moving mask (else from motion)
  int referenceTaps = 256;          // taps of the converged reference
  int referenceEvery = 1;           // compute the reference on every Nth frame (and the last);
                                    // RMSE is scored on those frames only
  bool writeImages = true;          // PNG frames and debug views
  std::filesystem::path out;        // output folder (created)
  bool progress = true;             // progress bar on stderr
};

// Checks the options; names the bad one.
Status checkRunOptions(const RunOptions& options);

// Runs the sequence; fills `report` (also written to out/report.json).
Status runSequence(const RunOptions& options, nlohmann::json& report);

// Settings as a JSON object, every field by its table name.
nlohmann::json settingsJson(const Settings& settings);

}  // namespace tsao::harness

#endif
