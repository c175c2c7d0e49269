// Frames read from an engine capture folder (capture_format.h, docs/INPUTS.md), and the
// writer of such folders from any frame source (`tsao capture`), which tests the format by round
// trip.
#ifndef TSAO_HARNESS_CAPTURE_SOURCE_H
#define TSAO_HARNESS_CAPTURE_SOURCE_H

#include <filesystem>
#include <memory>

#include "harness/formats/capture_format.h"
#include "harness/sources/frame_source.h"

namespace tsao::harness {

// Opens a capture: reads capture.json and checks that every frame's two files exist.
Status openCaptureSource(const std::filesystem::path& dir, std::unique_ptr<FrameSource>& out);

struct CaptureWriteOptions {
  int width = 640;
  int height = 360;
  int frames = 32;
  int band = 0;                  // pixels of guard band on every side (capture.json's guard_band)
  float layerSeparation = 0.0f;  // > 0: also the second depth layer (capture.json's second_layer)
  std::filesystem::path out;
  bool progress = true;
};

// Writes `source`'s frames as a capture. Files of an earlier capture in the folder are
// replaced; capture.json is written last, and says "failed" with the reason if a frame fails.
Status writeCapture(FrameSource& source, const CaptureWriteOptions& options);

}  // namespace tsao::harness

#endif
