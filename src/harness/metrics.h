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

}  // namespace tsao::harness

#endif
