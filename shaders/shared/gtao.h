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
  vec2 screenDir;  // (cos, sin) of the slice angle, in pixels (x right, y down)
  float gamma;     // angle of the projected normal from the view vector, signed toward +dir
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

// --- The visibility bitmask (Therrien, Levesque, Gilet 2023, "Screen Space Indirect Lighting
// with Visibility Bitmask"). A slice's half circle around the projected normal, from gamma -
// pi/2 to gamma + pi/2, is cut into 32 equal sectors, one bit each. A depth sample is an
// occluder from its front (the depth buffer's surface) to its back (the same point pushed away
// from the camera by the thickness); it marks the sectors between the two angles. The slice's
// visibility is the cosine-weighted share of the unmarked sectors, so that with every sector
// open it equals GTAO's (the tangent-plane horizons), and a thin occluder hides only the
// sectors it covers, not everything below it.
TSAO_CONST int TSAO_BITMASK_SECTORS = 32;

// The sectors below sector n (0 to 32) as bits.
TSAO_FN uint tsao_bitmaskBelow(int n) { return n >= TSAO_BITMASK_SECTORS ? 0xFFFFFFFFu : ((1u << uint(n & 31)) - 1u); }

// The sectors an occluder covers between its two angles (signed, from the view vector, + toward
// the slice's screen direction), as bits: every sector the span reaches into. The ends are
// clamped to the half circle (0 and 32 sectors), so that a span wholly below the tangent plane,
// or shorter than the margin below, has its last sector not past its first.
TSAO_FN uint tsao_bitmaskSectors(TSAO_IN(TsaoGtaoSlice) s, float angleA, float angleB) {
  const float perRadian = float(TSAO_BITMASK_SECTORS) / TSAO_PI;
  const float middle = 0.5f * float(TSAO_BITMASK_SECTORS);
  float a = (min(angleA, angleB) - s.gamma) * perRadian + middle;  // 0 and 32: the half circle's ends
  float b = (max(angleA, angleB) - s.gamma) * perRadian + middle;
  // A sector counts once the span reaches 5% into it: a sample on the pixel's own plane (a flat
  // wall's) then marks nothing, rather than an end sector at the whim of float rounding.
  int first = int(clamp(floor(a + 0.05f), 0.0f, float(TSAO_BITMASK_SECTORS)));
  int last = int(clamp(ceil(b - 0.05f), 0.0f, float(TSAO_BITMASK_SECTORS)));
  // The branch is not for this function's sake: written without it, GTAO's folded AO pass (which
  // never calls it) ran 1.3x slower on lavapipe (docs/log/PERFORMANCE.md, 2026-12-25).
  if (last <= first) {
    return 0u;
  }
  return tsao_bitmaskBelow(last) & ~tsao_bitmaskBelow(first);
}

// The angle from the view vector whose cosine is x: the cubic of Abramowitz and Stegun (4.4.45)
// times sqrt(1 - |x|), error under 7e-5 rad (a thousandth of a sector, pi/32), without
// tsao_acos's Newton step and its cosine.
TSAO_FN float tsao_bitmaskAcos(float x) {
  float ax = min(abs(x), 1.0f);
  float r = (((-0.0187293f * ax + 0.0742610f) * ax - 0.2121144f) * ax + 1.5707288f) * sqrt(1.0f - ax);
  return x >= 0.0f ? r : 3.14159265f - r;
}

// A depth sample's angle in the slice: `front` (from the pixel, view space) on `side` (+1 or
// -1), signed from the view vector.
TSAO_FN float tsao_bitmaskFrontAngle(vec3 front, vec3 viewVec, float side) {
  return side * tsao_bitmaskAcos(dot(front, viewVec) / sqrt(max(dot(front, front), 1e-12f)));
}

// The angle of its back, `thickness` farther along the view ray (-viewVec), from dot products:
// |back|^2 = |front|^2 - 2 t front.v + t^2, back.v = front.v - t.
TSAO_FN float tsao_bitmaskBackAngle(vec3 front, vec3 viewVec, float thickness, float side) {
  float along = dot(front, viewVec);
  float backLen2 = max(dot(front, front) - 2.0f * thickness * along + thickness * thickness, 1e-12f);
  return side * tsao_bitmaskAcos((along - thickness) / sqrt(backLen2));
}

// The sectors a depth sample occludes: from its front's angle to its back's.
TSAO_FN uint tsao_bitmaskSample(TSAO_IN(TsaoGtaoSlice) s, vec3 front, vec3 viewVec, float thickness, float side) {
  return tsao_bitmaskSectors(s, tsao_bitmaskFrontAngle(front, viewVec, side),
                             tsao_bitmaskBackAngle(front, viewVec, thickness, side));
}

// The slice measure's integral from the view vector to angle t: C(t) = sign(t) (cos gamma +
// 2 t sin gamma - cos(2t - gamma)) / 4, that of cos(t - gamma) |sin t| / 2, which
// tsao_gtaoSliceVisibility integrates between the horizons.
TSAO_FN float tsao_bitmaskMeasure(TSAO_IN(TsaoGtaoSlice) s, float t, float cos2tg) {
  return (t >= 0.0f ? 0.25f : -0.25f) * (s.cosGamma + 2.0f * t * s.sinGamma - cos2tg);
}

// The lowest run of set bits of a non-zero mask: its first sector and one past its last.
TSAO_FN ivec2 tsao_bitmaskFirstRun(uint bits) {
  int first = tsao_findLSB(bits);
  uint through = bits | ((1u << uint(first)) - 1u);  // every bit below the run's end set
  return ivec2(first, through == 0xFFFFFFFFu ? TSAO_BITMASK_SECTORS : tsao_findLSB(~through));
}

// The mask with the run that ends before sector `last` cleared (and everything below it).
TSAO_FN uint tsao_bitmaskAfterRun(uint bits, int last) {
  return last >= TSAO_BITMASK_SECTORS ? 0u : (bits & ~((1u << uint(last)) - 1u));
}

// --- Bent normals (docs/ALGORITHM.md, "3d. Bent normals"). The bent normal is the cosine-
// weighted mean of the unoccluded directions, the integral of w (n . w) over the visible part
// of the hemisphere. In a slice, the direction at angle t from the view vector v is
// w(t) = cos t v + sin t o (o: the slice's in-plane axis toward +screenDir), n . w(t) =
// projectedLength cos(t - gamma), and the slices' measure is |sin t| dt, as for the visibility.
// So a slice's share is projectedLength times the integral of cos(t - gamma) |sin t| w(t)
// between its visible angles, in closed form from the antiderivatives below. Summed over
// slice angles it is (2/3) n on an open plane; the estimator scales it by 3/2, so an open
// pixel's moment is its normal and an occluded one's is shorter and leans toward the opening.

// The slice's in-plane axis o in view space: the screen direction made orthogonal to v.
TSAO_FN vec3 tsao_gtaoSliceAxis(TSAO_IN(TsaoGtaoSlice) s, vec3 viewVec) {
  vec3 dir = vec3(s.screenDir.x, -s.screenDir.y, 0.0f);  // view space has +y up
  return normalize(dir - viewVec * dot(dir, viewVec));
}

// The slices are spread evenly in screen angle, which is not even around the view vector v
// when v is off the axis: a slice whose screen direction d lies nearer v's own screen direction
// turns faster around v. Its share of the half turn around v, per unit of screen angle, is
// v.z / (1 - (d . v)^2) (its mean over screen angles is 1); the moment weighs each slice by it,
// so that an open plane's moment is its normal anywhere in the frame (AO's estimate does not:
// its tuning predates it; docs/ALGORITHM.md, "3d. Bent normals").
TSAO_FN float tsao_gtaoSliceDensity(TSAO_IN(TsaoGtaoSlice) s, vec3 viewVec) {
  float dv = s.screenDir.x * viewVec.x - s.screenDir.y * viewVec.y;
  return viewVec.z / max(1.0f - dv * dv, 1e-4f);
}

// The moment's antiderivative from the view vector to angle t: (along o, along v), the
// integrals of cos(t - gamma) |sin t| sin t and of cos(t - gamma) |sin t| cos t from 0 to t.
// For t >= 0 they are cos g sin^3 t / 3 + sin g (cos^3 t / 3 - cos t + 2/3) and
// cos g (1 - cos^3 t) / 3 + sin g sin^3 t / 3; for t < 0 the same negated (|sin t| = -sin t).
TSAO_FN vec2 tsao_bentMoment(TSAO_IN(TsaoGtaoSlice) s, float t, vec2 cs) {
  float c3 = cs.x * cs.x * cs.x;
  float s3 = cs.y * cs.y * cs.y;
  float along = s.cosGamma * s3 + s.sinGamma * (c3 - 3.0f * cs.x + 2.0f);
  float toward = s.cosGamma * (1.0f - c3) + s.sinGamma * s3;
  return (t >= 0.0f ? 1.0f / 3.0f : -1.0f / 3.0f) * vec2(along, toward);
}

// The moment of a slice visible between angles lo and hi (GTAO's horizons), in view space.
TSAO_FN vec3 tsao_gtaoSliceBent(TSAO_IN(TsaoGtaoSlice) s, vec3 viewVec, float lo, float hi) {
  vec2 m = tsao_bentMoment(s, hi, tsao_cosSin(hi)) - tsao_bentMoment(s, lo, tsao_cosSin(lo));
  return s.projectedLength * (m.x * tsao_gtaoSliceAxis(s, viewVec) + m.y * viewVec);
}

// The horizon angles GTAO integrates between (tsao_gtaoSliceVisibility's hMinus, hPlus).
TSAO_FN vec2 tsao_gtaoHorizonAngles(TSAO_IN(TsaoGtaoSlice) s, vec2 horizonCos) {
  return vec2(s.gamma + max(-tsao_acos(horizonCos.y) - s.gamma, -1.5707963f),
              s.gamma + min(tsao_acos(horizonCos.x) - s.gamma, 1.5707963f));
}

// --- The bitmask's walk over its occluded runs, for its visibility and its bent moment
// together. Sector boundary i's angle from the view vector: t_i = gamma - pi/2 + i pi/32.
TSAO_FN float tsao_bitmaskBoundaryAngle(TSAO_IN(TsaoGtaoSlice) s, int i) {
  return s.gamma - 0.5f * TSAO_PI + float(i) * (TSAO_PI / float(TSAO_BITMASK_SECTORS));
}

// The integrals a slice needs at angle t, from cs = (cos t, sin t): the measure's (x,
// tsao_bitmaskMeasure, cos(2t - gamma) from cs's double angle) and, if `moment`, the bent
// moment's (yz, tsao_bentMoment; else 0).
TSAO_FN vec3 tsao_bitmaskIntegrals(TSAO_IN(TsaoGtaoSlice) s, float t, vec2 cs, bool moment) {
  float cos2tg = (cs.x * cs.x - cs.y * cs.y) * s.cosGamma + 2.0f * cs.x * cs.y * s.sinGamma;
  vec2 m = moment ? tsao_bentMoment(s, t, cs) : vec2(0.0f);
  return vec3(tsao_bitmaskMeasure(s, t, cos2tg), m.x, m.y);
}

// The integrals at boundary i, from one cosine and sine.
TSAO_FN vec3 tsao_bitmaskBoundary(TSAO_IN(TsaoGtaoSlice) s, int i, bool moment) {
  float t = tsao_bitmaskBoundaryAngle(s, i);
  if (!moment) {  // a cosine alone (half of tsao_cosSin's polynomials): 2% of the CPU's frame
    return vec3(tsao_bitmaskMeasure(s, t, tsao_cosSin(2.0f * t - s.gamma).x), 0.0f, 0.0f);
  }
  return tsao_bitmaskIntegrals(s, t, tsao_cosSin(t), true);
}

// A slice whose occluded sectors are `occluded`, walked a run at a time (so that an open slice
// costs nothing per sector): the whole half circle's integrals less each occluded run's. x: the
// cosine-weighted visibility before projectedLength; yz: if `moment`, the bent moment's in-slice
// components before it (tsao_bitmaskWalkBent).
TSAO_FN vec3 tsao_bitmaskSliceWalk(TSAO_IN(TsaoGtaoSlice) s, uint occluded, bool moment) {
  vec3 sum = tsao_bitmaskBoundary(s, TSAO_BITMASK_SECTORS, moment) - tsao_bitmaskBoundary(s, 0, moment);
  uint m = occluded;
  for (int run = 0; run < TSAO_BITMASK_SECTORS / 2 && m != 0u; ++run) {
    ivec2 r = tsao_bitmaskFirstRun(m);
    sum -= tsao_bitmaskBoundary(s, r.y, moment) - tsao_bitmaskBoundary(s, r.x, moment);
    m = tsao_bitmaskAfterRun(m, r.y);
  }
  return sum;
}

// The same integrals as tsao_bitmaskSliceWalk, summed over every sector boundary instead of
// walked over the runs: boundary i counts where an open run starts or ends (beyond the half
// circle's ends counts as occluded), and its cosine and sine come from the slice's by the angle
// sum with i pi/32 (`a`: their cosine and sine), constants where i is. No branch and no loop
// whose length depends on the pixel: the CPU backend's rows run the 33 boundaries in SIMD
// lanes, for less than a walk a pixel at a time (docs/log/PERFORMANCE.md, 2026-12-23). Equal to
// the walk up to float rounding (tests/test_bitmask.cpp). Boundary i's share:
TSAO_FN vec3 tsao_bitmaskBoundaryTerm(TSAO_IN(TsaoGtaoSlice) s, uint occluded, int i, vec2 a, bool moment) {
  uint previous = i == 0 ? 1u : (occluded >> uint(i - 1)) & 1u;
  uint current = i == TSAO_BITMASK_SECTORS ? 1u : (occluded >> uint(i)) & 1u;
  float weight = float(int(current) - int(previous));  // -1: open from here, +1: open until here
  vec2 cs = vec2(s.sinGamma * a.x + s.cosGamma * a.y, s.sinGamma * a.y - s.cosGamma * a.x);
  return weight * tsao_bitmaskIntegrals(s, tsao_bitmaskBoundaryAngle(s, i), cs, moment);
}

TSAO_FN vec3 tsao_bitmaskSliceSum(TSAO_IN(TsaoGtaoSlice) s, uint occluded, bool moment) {
  vec3 sum = vec3(0.0f);
  for (int i = 0; i <= TSAO_BITMASK_SECTORS; ++i) {
    vec2 a = tsao_cosSin(float(i) * (TSAO_PI / float(TSAO_BITMASK_SECTORS)));
    sum += tsao_bitmaskBoundaryTerm(s, occluded, i, a, moment);
  }
  return sum;
}

// The cosine-weighted visibility of a slice whose occluded sectors are `occluded`.
TSAO_FN float tsao_bitmaskSliceVisibility(TSAO_IN(TsaoGtaoSlice) s, uint occluded) {
  return s.projectedLength * tsao_bitmaskSliceWalk(s, occluded, false).x;
}

// The moment of a bitmask slice, in view space, from its walk (tsao_bitmaskSliceWalk).
TSAO_FN vec3 tsao_bitmaskWalkBent(TSAO_IN(TsaoGtaoSlice) s, vec3 viewVec, vec3 walk) {
  return s.projectedLength * (walk.y * tsao_gtaoSliceAxis(s, viewVec) + walk.z * viewVec);
}

TSAO_FN vec3 tsao_bitmaskSliceBent(TSAO_IN(TsaoGtaoSlice) s, vec3 viewVec, uint occluded) {
  return tsao_bitmaskWalkBent(s, viewVec, tsao_bitmaskSliceWalk(s, occluded, true));
}

TSAO_END

#endif
