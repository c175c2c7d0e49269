// Where thin occluders matter, for the metric rmse_thin_visibility (docs/METRICS.md): the
// pixels within the AO radius of an occluder thinner than kThinOccluder along the view ray,
// and behind it in view. Horizon-based AO darkens those (a halo); the truth does not.
#ifndef TSAO_HARNESS_SCENE_THIN_H
#define TSAO_HARNESS_SCENE_THIN_H

#include <cstdint>
#include <vector>

#include "harness/scene/gbuffer.h"

namespace tsao::harness {

// An occluder at most this thick along the camera ray counts as thin (m): rails, poles, chair
// legs and plates, not walls or furniture bodies.
constexpr float kThinOccluder = 0.1f;

// 1 where the surface the pixel shows is thin: the camera ray, continued past it, meets the next
// surface (its back) within kThinOccluder. Empty when the source traces nothing.
std::vector<std::uint8_t> thinPixels(const GBufferSource& source, const GBuffer& gb);

// 1 on the surface pixels, not thin themselves, that lie within `radius` (m) of a thin pixel's
// surface point and farther from the camera than it.
std::vector<std::uint8_t> behindThinOccluders(const GBuffer& gb, const std::vector<std::uint8_t>& thin, float radius);

}  // namespace tsao::harness

#endif
