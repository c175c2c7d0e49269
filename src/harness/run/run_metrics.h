// The metrics step of a run: per frame, the references every configuration is scored against
// (converged reference, ray-traced truth where the source has a scene) and the masks that
// follow surfaces through time; per configuration and frame, one record of every metric; per
// configuration, the summary. Definitions: docs/METRICS.md.
#ifndef TSAO_HARNESS_RUN_METRICS_H
#define TSAO_HARNESS_RUN_METRICS_H

#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/metrics/metrics.h"
#include "harness/run/run.h"
#include "harness/sources/frame_source.h"

namespace tsao::harness {

// Whether two configurations' converged references are the same image: the same estimator and
// its parameters (SAO: intensity and bias; GTAO: power and falloff). The radius is shared by
// every configuration of a run (checkRunOptions).
bool sameReference(const Settings& a, const Settings& b);

// Whether frame `f` of a run gets the converged reference (every `referenceEvery`th and the
// last) and the ray-traced truth (every `truthEvery`th and the last, when the source has a
// scene): the frames that cost the most.
bool scoredFrame(const RunOptions& o, int f);
bool tracedFrame(const RunOptions& o, const FrameSource& source, int f);

// A configuration's error by pixel age: against the converged reference (every scored frame),
// and against the ray-traced truth (the traced frames; the points are followed through the
// others, so lag against the truth needs it traced at ages 4 and 16: `--truth-every` 1, 2 or 4).
struct Convergence {
  ConvergenceCurve reference;
  ConvergenceCurve truth;
};

class RunMetrics {
 public:
  // `configs`: every configuration's settings, in the order score() is given them; the first
  // one's radius defines the truth. Configurations whose converged references differ
  // (sameReference) are each scored against their own, with their own masks.
  // `bands`: each configuration's guard band (empty: none), with which its reference is computed.
  RunMetrics(const RunOptions& options, FrameSource& source, const std::vector<Settings>& configs,
             const std::vector<int>& bands = {});

  // Computes frame `f`'s references and masks from its G-buffer.
  Status prepare(int f, const GBuffer& gb);

  // One configuration's record for the prepared frame; `previousAo` is that configuration's
  // output of the frame before (empty at the start), updated here, and `convergence` its
  // error by pixel age, to which the frame is added.
  nlohmann::json score(std::size_t config, const CpuFrameResult& r, bool timed, Image& previousAo,
                       Convergence& convergence) const;

  // A configuration's summary from its per-frame records (means from `firstScored()` on) and
  // its convergence curves.
  nlohmann::json summary(const nlohmann::json& perFrame, const Convergence& convergence) const;

  bool scored() const { return scored_; }  // this frame has a converged reference
  bool traced() const { return traced_; }  // this frame has ray-traced truth
  bool tracesTruth() const { return source_.hasScene() && options_.truthEvery > 0; }  // some frames will
  const Image& reference() const { return tracks_.front().reference; }                // the first configuration's
  const TruthImages& truth() const { return truth_; }
  int frame() const { return frame_; }
  int firstScored() const { return firstScored_; }
  // RMS of the truth's standard error, mean over traced frames; empty without truth.
  std::optional<double> truthStandardError() const;

  // What the references cost so far: wall seconds and the work done (depth taps of the
  // converged references, rays of the truth, over pixels with geometry), and the seconds the
  // masks that follow surfaces took.
  struct Costs {
    double referenceSeconds = 0.0;
    double referenceTaps = 0.0;
    double truthSeconds = 0.0;
    double truthRays = 0.0;
    double masksSeconds = 0.0;
  };
  const Costs& costs() const { return costs_; }

 private:
  const RunOptions& options_;
  FrameSource& source_;
  // One converged reference and the masks that follow it through time.
  struct Track {
    Settings settings;
    MetricHistory history;
    Image reference;
    const FrameMasks* masks = nullptr;
    const MetricFrame* previous = nullptr;
    int band = 0;  // the guard band its reference sees
  };
  Settings primary_;
  std::vector<Track> tracks_;
  std::vector<std::size_t> trackOf_;  // by configuration
  int firstScored_;
  int frame_ = -1;
  bool cut_ = false;
  bool scored_ = false;
  bool traced_ = false;
  TruthImages truth_;
  std::optional<double> surfaceNormalError_;  // degrees, on traced frames (surfaceNormalError)
  std::vector<std::uint8_t> geometry_;
  std::vector<double> truthNoise_;
  Costs costs_;
};

}  // namespace tsao::harness

#endif
