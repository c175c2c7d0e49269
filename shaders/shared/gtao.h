// Ground-truth ambient occlusion (GTAO): Jimenez, Wu, Pesce, Jarabo, "Practical Real-Time
// Strategies for Accurate Indirect Occlusion", SIGGRAPH 2016 course notes. Per slice through
// the view vector: the highest horizon on each side within the radius, then the cosine-weighted
// visible arc between them, integrated in closed form against the normal projected into the
// slice. Its mean over slices estimates the visibility AO that the ray-traced truth's
// `visibility` measures. Here the math that needs no image; the tap loop is in ao_taps.h.
//
// What differs from SAO under the article's temporal filter: docs/ALGORITHM.md, "GTAO".
#ifndef TSAO_SHARED_GTAO_H
#define TSAO_SHARED_GTAO_H

#include "constants.h"

TSAO_BEGIN

// acos with the same float operations on every backend (GPU acos is loosely specified): the
// degree-1 approximation of Lagarde (max error 1e-3 rad) refined by one Newton step on cos,
// which brings it under 2e-5 rad (the worst near |x| = 1, where acos is steepest).
TSAO_FN float tsao_acos(float x) {
  float ax = min(abs(x), 1.0f);
  float r = (-0.156583f * ax + 1.5707963f) * sqrt(1.0f - ax);
  vec2 cs = tsao_cosSin(r);
  r = r + (cs.x - ax) / max(cs.y, 1e-4f);  // Newton: cos(r) = ax
  r = clamp(r, 0.0f, 1.5707963f);
  return x >= 0.0f ? r : 3.14159265f - r;
}

// One slice's frame: the slice direction in view space, and the normal projected into it.
struct TsaoGtaoSlice {
  vec2 screenDir;    // (cos, sin) of the slice angle, in pixels (x right, y down)
  float gamma;       // angle of the projected normal from the view vector, signed toward +dir
  float cosGamma;
  float sinGamma;
  float projectedLength;  // |normal projected into the slice plane|
};

TSAO_FN TsaoGtaoSlice tsao_gtaoSlice(float angle, vec3 viewVec, vec3 n) {
  TsaoGtaoSlice s;
  s.screenDir = tsao_cosSin(angle);
  vec3 dir = vec3(s.screenDir.x, -s.screenDir.y, 0.0f);  // view space has +y up
  vec3 ortho = dir - viewVec * dot(dir, viewVec);
  vec3 axis = normalize(cross(ortho, viewVec));
  vec3 projected = n - axis * dot(n, axis);
  s.projectedLength = length(projected);
  float sign = dot(ortho, projected) >= 0.0f ? 1.0f : -1.0f;
  float cosN = tsao_saturate(dot(projected, viewVec) / max(s.projectedLength, 1e-6f));
  s.gamma = sign * tsao_acos(cosN);
  vec2 g = tsao_cosSin(s.gamma);
  s.cosGamma = g.x;
  s.sinGamma = g.y;
  return s;
}

// The tangent-plane horizons (no occluder): cos(gamma + pi/2) on the + side, cos(gamma - pi/2)
// on the - side.
TSAO_FN vec2 tsao_gtaoLowHorizons(TSAO_IN(TsaoGtaoSlice) s) { return vec2(-s.sinGamma, s.sinGamma); }

// One sample's horizon cosine, faded to the tangent plane's (`low`) over the outer part of the
// radius: weight 1 up to (1 - gtaoFalloff) r, 0 at r (k.gtaoParams.xy).
TSAO_FN float tsao_gtaoHorizonCos(vec3 delta, vec3 viewVec, float low, TSAO_IN(TsaoConstants) k) {
  float len = length(delta);
  float h = dot(delta, viewVec) / max(len, 1e-6f);
  float w = tsao_saturate(len * k.gtaoParams.x + k.gtaoParams.y);
  return tsao_lerp(low, h, w);
}

// The slice's visibility from its two horizon cosines (+ side, - side): the arcs clamped to the
// hemisphere around the projected normal, integrated against it (the paper's equation 10).
TSAO_FN float tsao_gtaoSliceVisibility(TSAO_IN(TsaoGtaoSlice) s, vec2 horizonCos) {
  float hPlus = s.gamma + min(tsao_acos(horizonCos.x) - s.gamma, 1.5707963f);
  float hMinus = s.gamma + max(-tsao_acos(horizonCos.y) - s.gamma, -1.5707963f);
  float arcPlus = s.cosGamma + 2.0f * hPlus * s.sinGamma - tsao_cosSin(2.0f * hPlus - s.gamma).x;
  float arcMinus = s.cosGamma + 2.0f * hMinus * s.sinGamma - tsao_cosSin(2.0f * hMinus - s.gamma).x;
  return s.projectedLength * 0.25f * (arcPlus + arcMinus);
}

// The screen distance (pixels) of step j of `steps` on one side, for a step offset in [0, 1):
// squared, so that samples crowd near the pixel where horizons change fastest; at least
// gtaoParams.w pixels, so that no step reads the pixel itself.
TSAO_FN float tsao_gtaoStepDistance(int j, int steps, float offset, float ssRadius, TSAO_IN(TsaoConstants) k) {
  float s = (float(j) + offset) / float(steps);
  return max(s * s * ssRadius, k.gtaoParams.w);
}

TSAO_END

#endif
