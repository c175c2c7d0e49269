// Helpers shared by the tests: small scenes rendered through the real G-buffer source.
#ifndef TSAO_TESTS_TEST_UTIL_H
#define TSAO_TESTS_TEST_UTIL_H

#include <cmath>
#include <cstdint>
#include <vector>

#include "harness/metrics/metrics.h"
#include "harness/run/configurations.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/lab_scenes.h"
#include "tsao/cpu.h"

namespace tsao::test {

using harness::cornerScene;

// SAO under the library's other defaults (the defaults until 2026-12-24, when the bitmask took
// their place): what the tests of SAO's passes and of the filters around them check.
inline Settings saoSettings() {
  Settings s;
  harness::defaults2026_12(s);
  return s;
}

// Converged reference, raw and output RMSE for a frame, over geometry pixels.
struct FrameErrors {
  double output = 0;
  double raw = 0;
};

inline FrameErrors frameErrors(const CpuFrameResult& r, const Image& reference, const harness::GBuffer& gb) {
  const auto mask = harness::geometryMask(gb.depth, 1.0f);
  return {harness::rmse(r.ao, reference, mask), harness::rmse(r.rawAo, reference, mask)};
}

inline Image imageOf(const std::vector<float>& v, int w, int h) {
  Image im;
  im.width = w;
  im.height = h;
  im.pixels = v;
  return im;
}

// The mean of `estimate` over the pixels in `mask` where no truth ray hit anything (open to the
// radius), and how many there are.
struct OpenMean {
  double mean = 0.0;
  int pixels = 0;
};

inline OpenMean meanWhereOpen(const Image& estimate, const harness::TruthImages& truth,
                              const std::vector<std::uint8_t>& mask) {
  OpenMean r;
  double sum = 0.0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] && truth.visibility.pixels[i] == 1.0f) {
      sum += estimate.pixels[i];
      ++r.pixels;
    }
  }
  r.mean = r.pixels > 0 ? sum / r.pixels : 0.0;
  return r;
}

// Frame `frame` of `source` at w x h and its ray-traced truth (`rays` a pixel, radius 1 m).
struct TracedFrame {
  harness::GBuffer gb;
  harness::TruthImages truth;
};

inline TracedFrame tracedFrame(harness::GBufferSource& source, int frame, int w, int h, int rays) {
  TracedFrame t;
  source.render(frame, w, h, t.gb);
  source.traceGroundTruth(t.gb, {1.0f, rays}, t.truth);
  return t;
}

}  // namespace tsao::test

#endif
