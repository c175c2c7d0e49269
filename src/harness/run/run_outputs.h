// The outputs step of a run: the first configuration's per-frame images (PNG, and EXR with
// --exr), the stills and animation the report page shows, and at the end report.json,
// compare.json and report.html (contract: docs/REPORT.md). A run that fails part way leaves a
// report.json that says so and nothing that looks like a finished report.
#ifndef TSAO_HARNESS_RUN_OUTPUTS_H
#define TSAO_HARNESS_RUN_OUTPUTS_H

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include <nlohmann/json.hpp>

#include "harness/run/run.h"
#include "harness/run/run_metrics.h"
#include "harness/sources/frame_source.h"

namespace tsao::harness {

class RunOutputs {
 public:
  explicit RunOutputs(const RunOptions& options);

  // Creates the folders; removes an earlier run's reports from them.
  Status begin();
  // The frame's images and the report's stills and animation, from the first configuration.
  Status frame(const GBuffer& gb, const CpuFrameResult& r, const RunMetrics& metrics);
  // Writes report.json and compare.json (and report.html) from the finished run.
  Status finish(const nlohmann::json& report, const nlohmann::json& comparison);
  // Writes a report.json that says the run failed, why, and after how many frames.
  void failed(const Status& error, int framesDone, const nlohmann::json& runFields);

  // The per-frame image folders and what each holds (report.json's `images`).
  nlohmann::json folders() const;

 private:
  struct Stills {
    int frame = -1;
    bool withHistory = false;  // not a cut: the similarity terms show something
    std::size_t moving = 0;    // moving-object pixels in the still frame
    Image shaded, raw, ao, reference, truth, truthVisibility, error;
    Image simDepth, simVelocity, simSamples, simCombined, moving_;
    Image historyLength;  // frames the history holds, 0 to 16 frames as 0 to 1
  };
  // The frame under the fastest camera with a reference and the truth (ReportPage::motionStills).
  struct MotionStills {
    int frame = -1;
    double speed = 0.0;
    Image ao, reference, truth, error;
    std::vector<std::uint8_t> thin;  // the truth's pixels behind thin occluders
    // Scaled-up crops (output, reference, truth) of the worst contact shadow and the thinnest
    // rail, and where each window starts ((-1, -1): none).
    glm::ivec2 contactAt{-1};
    glm::ivec2 railAt{-1};
    std::vector<Image> contactCrops;
    std::vector<Image> railCrops;
  };
  // Finds the windows of MotionStills and fills its crops.
  void motionCrops();
  const RunOptions& o_;
  Stills stills_;
  MotionStills motion_;
  std::vector<std::vector<std::uint8_t>> animation_;  // raw | output | reference strips
  int animationWidth_ = 0;
  int animationHeight_ = 0;
};

}  // namespace tsao::harness

#endif
