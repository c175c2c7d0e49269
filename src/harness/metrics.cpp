#include "harness/metrics.h"

#include <cmath>

namespace tsao::harness {

double rmse(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    if (!mask.empty() && mask[i] == 0) {
      continue;
    }
    double d = static_cast<double>(a.pixels[i]) - b.pixels[i];
    sum += d * d;
    ++count;
  }
  return count == 0 ? 0.0 : std::sqrt(sum / static_cast<double>(count));
}

std::vector<std::uint8_t> geometryMask(const std::vector<float>& depth, float farDepth) {
  std::vector<std::uint8_t> m(depth.size());
  for (std::size_t i = 0; i < depth.size(); ++i) {
    m[i] = depth[i] != farDepth ? 1 : 0;
  }
  return m;
}

std::vector<std::uint8_t> trailMask(const std::vector<Image>& history, const std::vector<std::uint8_t>& moving,
                                    const std::vector<std::uint8_t>& geometry, int window, float threshold) {
  const Image& now = history.back();
  std::vector<std::uint8_t> mask(now.pixels.size(), 0);
  const auto count = static_cast<std::ptrdiff_t>(history.size());
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (moving[i] != 0 || geometry[i] == 0) {
      continue;
    }
    for (std::ptrdiff_t back = 1; back <= window && back < count; ++back) {
      if (std::abs(history[static_cast<std::size_t>(count - 1 - back)].pixels[i] - now.pixels[i]) > threshold) {
        mask[i] = 1;
        break;
      }
    }
  }
  return mask;
}

}  // namespace tsao::harness
