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

}  // namespace tsao::harness
