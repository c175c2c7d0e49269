// A run: frames from a source (frame_source.h) through one or several configurations of the
// effect in lock-step (configurations.h), scored by the metrics with the references and the
// ray-traced truth computed once per frame (run_metrics.h), and written out for people and
// tools (run_outputs.h): AO frames and debug views of the first configuration, a preview,
// report.json (contract: docs/REPORT.md), compare.json, and report.html.
#ifndef TSAO_HARNESS_RUN_H
#define TSAO_HARNESS_RUN_H

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/run/configurations.h"
#include "harness/sources/frame_source.h"
#include "tsao/tsao.h"

namespace tsao::harness {

struct RunOptions {
  int width = 1280;
  int height = 720;
  int frames = 96;
  BackendOptions backend;  // cpu or vulkan, normals and mask handed to the effect
  Settings settings;       // the configuration when `configs` is empty
  int band = 0;            // its guard band (NamedConfig::band)
  // The second depth layer's minimum separation behind the first (scene units), rendered for the
  // configurations whose settings use a layer (layerTaps, layerThickness). 0.02: small enough
  // that the layer is a closed object's back face wherever the object is thicker than 2 cm.
  float layerSeparation = 0.02f;
  std::vector<NamedConfig> configs;  // several configurations, run on the same frames; they share
                                     // the radius, which defines the ray-traced truth; the frames
                                     // are rendered with the widest guard band among them
  int referenceTaps = 256;           // taps of the converged reference
  int referenceEvery = 1;            // compute the reference on every Nth frame (and the last);
                                     // RMSE is scored on those frames only
  int truthRays = 256;               // rays per pixel of the ray-traced ground truth
  int truthEvery = 8;                // trace it on every Nth frame and the last; 0: never
  bool writeImages = true;           // PNG frames and debug views (first configuration)
  bool writeExr = false;             // the output AO of every frame as EXR too (ao_exr/)
  bool writeHtml = true;             // report.html
  std::filesystem::path out;         // output folder (created)
  bool progress = true;              // progress bar on stderr
};

// Checks the options; names the bad one.
Status checkRunOptions(const RunOptions& options);

// Runs the sequence; fills `report` with the first configuration's report (also written to
// out/report.json) and `comparison` with every configuration's summary (out/compare.json). If
// it fails part way, report.json says so ("status": "failed", the error, the frames done) and
// no report.html or compare.json is left that would look complete.
Status runSequence(const RunOptions& options, FrameSource& source, nlohmann::json& report, nlohmann::json& comparison);

// The configurations a run uses: `configs`, or one named "run" with `settings`.
std::vector<NamedConfig> runConfigs(const RunOptions& options);

}  // namespace tsao::harness

#endif
