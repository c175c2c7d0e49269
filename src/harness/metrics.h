// Image metrics of the harness. Definitions: docs/METRICS.md.
#ifndef TSAO_HARNESS_METRICS_H
#define TSAO_HARNESS_METRICS_H

#include <cstdint>
#include <vector>

#include "tsao/cpu.h"

namespace tsao::harness {

// Root-mean-square difference over pixels where mask is non-zero (all pixels when mask is
// empty). Returns 0 when no pixel is selected.
double rmse(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask = {});

// The mask of pixels that hold geometry (hardware depth differs from the far value).
std::vector<std::uint8_t> geometryMask(const std::vector<float>& depth, float farDepth);

// Pixels where an object just passed: the reference changed by more than `threshold` against
// any of the previous `window` references (oldest first in `history`, the current one last),
// excluding pixels on moving objects and background. Valid for a fixed camera only.
std::vector<std::uint8_t> trailMask(const std::vector<Image>& history, const std::vector<std::uint8_t>& moving,
                                    const std::vector<std::uint8_t>& geometry, int window = 8,
                                    float threshold = 0.05f);

}  // namespace tsao::harness

#endif
