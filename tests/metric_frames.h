// Synthetic frames for the metrics' tests: an orthographic camera looking down -Z at a wall at
// z = -5, one world unit per 4 pixels.
#ifndef TSAO_TESTS_METRIC_FRAMES_H
#define TSAO_TESTS_METRIC_FRAMES_H

#include <algorithm>
#include <cstddef>

#include <glm/gtc/matrix_transform.hpp>

#include "harness/metrics/metrics.h"

namespace tsao::test {

constexpr int kW = 64;
constexpr int kH = 32;

// The wall seen with the camera moved `pan` world units along +x (0: x in [-8, 8], y in [-4, 4]);
// the reference is 0.8 everywhere.
inline harness::MetricFrame wallFrame(bool reset, float pan = 0.0f) {
  harness::MetricFrame f;
  f.width = kW;
  f.height = kH;
  f.reset = reset;
  f.view = glm::mat4(1.0f);
  f.viewProjection = glm::orthoRH_ZO(-8.0f + pan, 8.0f + pan, -4.0f, 4.0f, 0.1f, 100.0f);
  const std::size_t n = static_cast<std::size_t>(kW) * kH;
  f.viewDepth.assign(n, 5.0f);
  f.position.resize(n);
  f.object.assign(n, 0);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      f.position[static_cast<std::size_t>(y * kW + x)] =
          glm::vec3(-8.0f + pan + (x + 0.5f) / 4.0f, -4.0f + (y + 0.5f) / 4.0f, -5.0f);
    }
  }
  f.reference.resize(kW, kH);
  std::fill(f.reference.pixels.begin(), f.reference.pixels.end(), 0.8f);
  return f;
}

inline Image filled(float v) {
  Image im;
  im.resize(kW, kH);
  std::fill(im.pixels.begin(), im.pixels.end(), v);
  return im;
}

}  // namespace tsao::test

#endif
