// `tsao tune`: a coordinate search over the temporal filter's constants (and the estimator's
// strength: SAO's intensity, GTAO's power) that minimizes a stated weighted sum of error,
// flicker and ghosting on training scenes, then scores the result on scenes left out of the
// training. Each step runs every candidate value of one constant on the same frames of each
// training scene (one run, one truth and one reference per scene). Method and recorded
// results: docs/TUNING.md.
#ifndef TSAO_HARNESS_TUNE_H
#define TSAO_HARNESS_TUNE_H

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/run/configurations.h"
#include "harness/sources/frame_source.h"
#include "tsao/tsao.h"

namespace tsao::harness {

// What the search minimizes, per scene: the weighted mean of each metric's ratio to the base
// configuration's on that scene (so every scene counts alike whatever its scale), over the
// metrics the scene has (ghosting needs movers); then the mean over scenes. 1 is the base.
struct TuneWeights {
  double error = 1.0;     // rmse_raytraced (SAO) or rmse_raytraced_visibility (GTAO)
  double flicker = 0.5;   // flicker
  double ghosting = 0.5;  // ghosting
};

// One configuration's scores on one scene, and the mean darkening (1 - AO) of its converged
// reference: flicker and ghosting are differences of AO values and shrink with the darkening
// (a lower intensity) whatever the filter does, so the objective compares them per unit of it.
// The error is against the ray-traced truth, which does not move with the intensity.
struct TuneScores {
  std::optional<double> error, flicker, ghosting, darkening;
};

// The scene's objective of `s` against `base`: 1 when equal, lower is better. Metrics either
// lacks (or the base has at 0) are left out.
double tuneObjective(const TuneScores& s, const TuneScores& base, const TuneWeights& w);

struct TuneOptions {
  std::vector<SourceSpec> train;    // at least one
  std::vector<SourceSpec> heldOut;  // may be empty
  NamedConfig base;                 // where the search starts and what the ratios divide by
  std::vector<std::string> params;  // the constants searched, in order (empty: tuneParameters(base))
  int width = 320;
  int height = 180;
  int frames = 48;     // per scene (a shot's own count is not used: every scene the same)
  int truthEvery = 8;  // frames between ray-traced truths
  int rounds = 2;      // passes over the constants; each later round takes half the steps
  TuneWeights weights;
  std::filesystem::path out;                    // tune.json, tune.md and each scene's last runs (runs/)
  std::function<void(const std::string&)> log;  // one line per step; may be empty
};

// The constants searched by default for the base's estimator.
std::vector<std::string> tuneParameters(const Settings& base);

// Checks the options; names the bad one.
Status checkTuneOptions(const TuneOptions& options);

// Runs the search; fills `result` (also written to out/tune.json, with a Markdown summary in
// out/tune.md): the weights, the steps, the tuned settings that differ from the base, and the
// training and held-out tables of base against tuned.
Status runTune(const TuneOptions& options, nlohmann::json& result);

}  // namespace tsao::harness

#endif
