#include "harness/scene/thin.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>
#include <glm/gtc/matrix_inverse.hpp>

namespace tsao::harness {

std::vector<std::uint8_t> thinPixels(const GBufferSource& source, const GBuffer& gb) {
  const std::size_t n = gb.viewDepth.size();
  if (!source.status() || gb.position.size() != n) {
    return {};
  }
  std::vector<std::uint8_t> thin(n, 0);
  const glm::vec3 eye(glm::inverse(gb.camera.view)[3]);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    if (gb.viewDepth[i] <= 0.0f) {
      return;
    }
    const glm::vec3 dir = glm::normalize(gb.position[i] - eye);
    // Past the front surface by a millimetre, so that the ray does not meet it again.
    thin[i] = source.castRay(gb.position[i] + 1e-3f * dir, dir, kThinOccluder) ? 1 : 0;
  });
  return thin;
}

std::vector<std::uint8_t> behindThinOccluders(const GBuffer& gb, const std::vector<std::uint8_t>& thin, float radius) {
  const int w = gb.width;
  const int h = gb.height;
  std::vector<std::uint8_t> behind(gb.viewDepth.size(), 0);
  if (thin.size() != behind.size()) {
    return behind;
  }
  // Pixels per metre at distance 1 m, from the projection's vertical scale.
  const float projScale = std::abs(gb.camera.projection[1][1]) * static_cast<float>(h) * 0.5f;
  const float r2 = radius * radius;
  // Each output row on its own task: a pixel is marked when a thin pixel (every other one in
  // each axis: the reach is tens of pixels, so the mask is the same but for its edge, at a
  // quarter of the work) within its reach lies in front of it within the radius.
  std::vector<int> reachOf(thin.size(), -1);
  int maxReach = 0;
  for (std::size_t q = 0; q < thin.size(); ++q) {
    if (thin[q] != 0) {
      reachOf[q] = std::min(std::max(w, h), static_cast<int>(std::ceil(projScale * radius / gb.viewDepth[q])));
      maxReach = std::max(maxReach, reachOf[q]);
    }
  }
  tbb::parallel_for(0, h, [&](int v) {
    for (int y = std::max(0, v - maxReach) & ~1; y <= std::min(h - 1, v + maxReach); y += 2) {
      for (int x = 0; x < w; x += 2) {
        const std::size_t q = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
        const int reach = reachOf[q];
        if (reach < 0 || std::abs(y - v) > reach) {
          continue;
        }
        const float zq = gb.viewDepth[q];
        for (int u = std::max(0, x - reach); u <= std::min(w - 1, x + reach); ++u) {
          const std::size_t p = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
          if (behind[p] != 0 || thin[p] != 0 || gb.viewDepth[p] <= zq) {
            continue;
          }
          const glm::vec3 d = gb.position[p] - gb.position[q];
          if (glm::dot(d, d) < r2) {
            behind[p] = 1;
          }
        }
      }
    }
  });
  return behind;
}

}  // namespace tsao::harness
