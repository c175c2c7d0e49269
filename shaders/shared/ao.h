// SAO's obscurance estimator over a spiral of taps, shared by both backends.
// Sources: McGuire, Mara, Luebke, "Scalable Ambient Obscurance", HPG 2012 (spiral, mip
// selection, falloff estimator); "Temporal Reprojection and SAO", Bitsquid blog 2015
// (per-frame Halton rotation, 4x4 Bayer radius dither, counting moving taps).
//
// Accessor the includer defines before this file (GLSL) or as a member (C++):
//   float tsao_loadCsz(ivec2 texel, int mip)  -- stored CSZ (signed: moving bit) at a mip texel,
//                                                texel already clamped to the level's size.
//   ivec2 tsao_mipSize(int mip)
//   float tsao_loadLayer(ivec2 texel, int mip) -- the second depth layer's camera distance at the
//                                                same texel of its own chain (read only when
//                                                the frame has a layer: tsao_layerUse)
#ifndef TSAO_SHARED_AO_H
#define TSAO_SHARED_AO_H

#include "depth.h"
#include "gtao.h"
#include "noise.h"

TSAO_BEGIN

// The 4x4 Bayer matrix value at (x & 3, y & 3), in 0..15, by bit interleaving.
TSAO_FN int tsao_bayer4(ivec2 p) {
  int x = p.x & 3;
  int y = p.y & 3;
  int a = x ^ y;
  return ((a & 1) << 3) | ((y & 1) << 2) | (((a >> 1) & 1) << 1) | ((y >> 1) & 1);
}

// Per-pixel spiral rotation in radians. SAO's pixel hash (3x ^ y + xy) is passed through a
// 32-bit multiplicative hash so that the angle is well spread and bit-identical on CPU and GPU
// (SAO's `hash * 10` radians needs float range reduction that GPUs do not do exactly).
TSAO_FN float tsao_pixelSpin(ivec2 p) {
  int h = (3 * p.x) ^ (p.y + p.x * p.y);
  uint m = uint(h) * 2654435769u;
  return float(m >> 8) * (2.0f * TSAO_PI / 16777216.0f);
}

// The tap pattern one evaluation uses: tap i sits at radius fraction (i + radiusOffset) / count
// and angle startAngle + i * angleStep. startRotation = (cos, sin) of startAngle (one sin/cos
// per pixel); stepRotation = (cos, sin) of angleStep, derived once per frame on the CPU.
struct TsaoTapPattern {
  int count;
  float radiusOffset;
  float startAngle;
  vec2 startRotation;
  vec2 stepRotation;
};

TSAO_FN TsaoTapPattern tsao_makePattern(int count, float radiusOffset, float startAngle, vec2 stepRotation) {
  TsaoTapPattern pat;
  pat.count = count;
  pat.radiusOffset = radiusOffset;
  pat.startAngle = startAngle;
  pat.startRotation = tsao_cosSin(startAngle);
  pat.stepRotation = stepRotation;
  return pat;
}

// The effect's pattern at a pixel: spiral with `turns` turns, turned and offset by the sample
// sequence. The article's (halton-bayer): per-frame Halton rotation, per-pixel spin and Bayer
// radius dither, each switchable by TSAO_OPT_* bits; any other sequence (noise.h) turns the
// spiral by a full turn times its first number and offsets the radii by its second.
TSAO_FN TsaoTapPattern tsao_effectPattern(ivec2 pixel, TSAO_IN(TsaoConstants) c) {
  float turns = c.aoPattern.z;
  float n = tsao_tapCount(c);
  float angleStep = turns * 2.0f * TSAO_PI / n;
  if (tsao_sequenceKind(c) != TSAO_SEQ_HALTON_BAYER) {
    vec2 u = tsao_sequenceSample(pixel, c);
    return tsao_makePattern(int(n), u.y, 2.0f * TSAO_PI * u.x + 0.5f * angleStep, vec2(c.aoStep.x, c.aoStep.y));
  }
  float spin = c.aoPattern.w;
  if (tsao_option(c, TSAO_OPT_PIXEL_SPIN)) {
    spin += tsao_pixelSpin(pixel);
  }
  float radiusOffset = 0.5f;
  if (tsao_option(c, TSAO_OPT_RADIUS_DITHER)) {
    radiusOffset = (float(tsao_bayer4(pixel)) + 0.5f) / 16.0f;
  }
  return tsao_makePattern(int(n), radiusOffset, spin + 0.5f * angleStep, vec2(c.aoStep.x, c.aoStep.y));
}

// The two numbers of a pixel's pattern this frame for estimators that are not a spiral (GTAO):
// x turns the slices (a fraction of their full range), y offsets the steps. The article's
// sequence gives its Halton rotation plus the pixel spin (as a fraction of a turn) and its
// Bayer offset; the others their two numbers (noise.h).
TSAO_FN vec2 tsao_patternNumbers(ivec2 pixel, TSAO_IN(TsaoConstants) c) {
  if (tsao_sequenceKind(c) != TSAO_SEQ_HALTON_BAYER) {
    return tsao_sequenceSample(pixel, c);
  }
  float turn = c.aoPattern.w;
  if (tsao_option(c, TSAO_OPT_PIXEL_SPIN)) {
    turn += tsao_pixelSpin(pixel);
  }
  turn = turn * (1.0f / (2.0f * TSAO_PI));
  float offset = 0.5f;
  if (tsao_option(c, TSAO_OPT_RADIUS_DITHER)) {
    offset = (float(tsao_bayer4(pixel)) + 0.5f) / 16.0f;
  }
  return vec2(turn - floor(turn), offset);
}

// The effect's pattern at a pixel shifted by `shift` in [0, 1): the spiral turned further by
// that share of its angle step and its radii moved by that share of a tap's spacing, and the
// sliced estimators' two numbers moved by it (tsao_patternNumbersShifted). The young tiles'
// further evaluations (tsao_youngEvaluations) take shifts j / (n + 1).
TSAO_FN TsaoTapPattern tsao_effectPatternShifted(ivec2 pixel, float shift, TSAO_IN(TsaoConstants) c) {
  TsaoTapPattern pat = tsao_effectPattern(pixel, c);
  float angleStep = c.aoPattern.z * 2.0f * TSAO_PI / tsao_tapCount(c);
  float offset = pat.radiusOffset + shift;
  return tsao_makePattern(pat.count, offset - floor(offset), pat.startAngle + shift * angleStep, pat.stepRotation);
}

TSAO_FN vec2 tsao_patternNumbersShifted(ivec2 pixel, float shift, TSAO_IN(TsaoConstants) c) {
  vec2 u = tsao_patternNumbers(pixel, c) + vec2(shift);
  return u - floor(u);
}

// Whether a tap counts toward num_moving_samples: it read a moving texel and, with
// TSAO_OPT_MOVING_IN_RANGE, its point lies within the radius of the pixel's (the only taps
// that can occlude it; a mover far in front of the pixel's surface cannot).
TSAO_FN bool tsao_tapCountsAsMoving(float csz, vec3 c, vec3 q, TSAO_IN(TsaoConstants) k) {
  if (!tsao_cszMoving(csz)) {
    return false;
  }
  vec3 v = q - c;
  return !tsao_option(k, TSAO_OPT_MOVING_IN_RANGE) || dot(v, v) < k.aoParams.y;
}

// SAO's tap mip level for a tap at screen radius ssR (pixels): floor(log2(ssR)) - 3, clamped.
// floor(log2(x)) is the float's unbiased exponent for x >= 1 (read from its bits: the same on
// CPU and GPU, and vectorizable); radii below one pixel read level 0.
TSAO_FN int tsao_tapMip(float ssR, int mipLevels) {
  int level = ((tsao_floatBits(max(ssR, 1.0f)) >> 23) - 127) - TSAO_LOG_MAX_OFFSET;
  return clamp(level, 0, mipLevels - 1);
}

// Whether a use of the second depth layer (TSAO_OPT_LAYER_TAPS, TSAO_OPT_LAYER_THICKNESS) is on
// this frame: the setting chose it and the frame has a layer.
TSAO_FN bool tsao_layerUse(int use, TSAO_IN(TsaoConstants) k) {
  return tsao_option(k, use) && tsao_option(k, TSAO_OPT_LAYER_INPUT);
}

// One tap's contribution: SAO's recommended falloff f^3 * max((vn - bias) / (vv + eps), 0).
TSAO_FN float tsao_tapContribution(vec3 c, vec3 n, vec3 q, float radius2, float bias) {
  vec3 v = q - c;
  float vv = dot(v, v);
  float vn = dot(v, n);
  float f = max(radius2 - vv, 0.0f);
  return f * f * f * max((vn - bias) / (vv + 0.01f), 0.0f);
}

struct TsaoAoResult {
  float ao;           // SAO's visibility max(0, linear), in [0, 1]; 1 = unoccluded
  float linear;       // 1 - obscurance before the clamp at 0: what temporal accumulation
                      // averages when linearAccumulation is on (docs/log/DECISIONS.md)
  float movingTaps;   // taps whose moving bit was set (num_moving_samples)
  float meanMip;      // mean mip level the taps read
  float taps;         // depth taps taken
  vec3 bent;          // GTAO and the bitmask with TSAO_OPT_BENT_NORMALS: the bent normal's
                      // moment (gtao.h, tsao_gtaoSliceBent), view space; else 0
};

// The output from the accumulated (and blurred) value: clamped to [0, 1]; for GTAO with
// linear accumulation also raised to gtaoPower here, after the average, since a power of each
// frame's noisy estimate would not average to the power of the mean.
TSAO_FN float tsao_outputValue(float v, TSAO_IN(TsaoConstants) k) {
  float o = tsao_saturate(v);
  if (tsao_option(k, TSAO_OPT_GTAO) && tsao_option(k, TSAO_OPT_LINEAR)) {
    o = pow(max(o, 1e-6f), k.gtaoParams.z);
  }
  return o;
}

// What the temporal pass accumulates from this frame's AO: the unclamped value with
// TSAO_OPT_LINEAR (docs/ALGORITHM.md, decision 4), SAO's clamped one otherwise.
TSAO_FN float tsao_accumulationInput(TsaoAoResult r, TSAO_IN(TsaoConstants) k) {
  return tsao_option(k, TSAO_OPT_LINEAR) ? r.linear : r.ao;
}

// Running sums of the tap loop (ao_taps.h).
struct TsaoAoState {
  vec2 dir;      // direction of the next tap
  float sum;     // sum of tap contributions
  float moving;  // taps that read a moving texel
  float mipSum;  // sum of the mip levels read
};

TSAO_FN TsaoAoState tsao_aoBegin(vec2 startRotation) {
  TsaoAoState s;
  s.dir = startRotation;
  s.sum = 0.0f;
  s.moving = 0.0f;
  s.mipSum = 0.0f;
  return s;
}

TSAO_FN TsaoAoResult tsao_aoEnd(TsaoAoState s, int count, TSAO_IN(TsaoConstants) k) {
  float invCount = 1.0f / float(count);
  TsaoAoResult r;
  r.linear = 1.0f - s.sum * k.aoParams.w * invCount;
  r.ao = max(0.0f, r.linear);
  r.movingTaps = s.moving;
  r.meanMip = s.mipSum * invCount;
  r.taps = float(count);
  r.bent = vec3(0.0f);
  return r;
}

// What the tap loop needs at a pixel, and whether it is background (no taps).
struct TsaoAoPixel {
  vec3 c;          // view position
  vec3 n;          // normal
  float ssRadius;  // effect radius in pixels at this depth
  bool background;
};

// The result of a pixel from its final loop state (background: unoccluded, no taps).
TSAO_FN TsaoAoResult tsao_aoFinish(TsaoAoState s, bool background, int count, TSAO_IN(TsaoConstants) k) {
  TsaoAoResult r = tsao_aoEnd(s, count, k);
  if (background) {
    r.ao = 1.0f;
    r.linear = 1.0f;
    r.movingTaps = 0.0f;
    r.meanMip = 0.0f;
    r.taps = 0.0f;
  }
  return r;
}

// --- The sliced estimators' steps at a pixel that read no image (the taps: ao_taps.h,
// tsao_gtaoSliceTap).

// One slice of GTAO or the bitmask at a pixel: the slice's frame, and what its taps found.
struct TsaoGtaoSamples {
  TsaoGtaoSlice s;
  vec2 horizon;   // GTAO: the horizon cosines (+ side, - side)
  uint occluded;  // the bitmask: the occluded sectors
  float moving;   // taps whose moving bit was set
  float mipSum;   // the taps' mip levels, summed
};

// A slice at angle sliceAngle (radians) through a pixel: its frame, the tangent-plane
// horizons, no sector occluded, no taps yet.
TSAO_FN TsaoGtaoSamples tsao_gtaoSliceBegin(float sliceAngle, vec3 viewVec, vec3 n) {
  TsaoGtaoSamples g;
  g.s = tsao_gtaoSlice(sliceAngle, viewVec, n);
  g.horizon = tsao_gtaoLowHorizons(g.s);
  g.occluded = 0u;
  g.moving = 0.0f;
  g.mipSum = 0.0f;
  return g;
}

// The sum over a pixel's slices so far.
struct TsaoGtaoSum {
  float visibility;
  float moving;
  float mipSum;
  vec3 bent;  // with TSAO_OPT_BENT_NORMALS: the slices' moments, each weighted by its density
};

TSAO_FN TsaoGtaoSum tsao_gtaoSumBegin() {
  TsaoGtaoSum t;
  t.visibility = 0.0f;
  t.moving = 0.0f;
  t.mipSum = 0.0f;
  t.bent = vec3(0.0f);
  return t;
}

// Adds one slice's visibility (and moment) to the sum, given the bitmask's walk over its runs
// (tsao_bitmaskSliceWalk; unused by GTAO).
TSAO_FN TsaoGtaoSum tsao_gtaoSumWalked(TsaoGtaoSum t, TSAO_IN(TsaoGtaoSamples) g, vec3 walk, vec3 viewVec,
                                       TSAO_IN(TsaoConstants) k) {
  bool bitmask = tsao_option(k, TSAO_OPT_BITMASK);
  t.visibility += bitmask ? g.s.projectedLength * walk.x : tsao_gtaoSliceVisibility(g.s, g.horizon);
  if (tsao_option(k, TSAO_OPT_BENT_NORMALS)) {
    vec2 h = tsao_gtaoHorizonAngles(g.s, g.horizon);
    vec3 m = bitmask ? tsao_bitmaskWalkBent(g.s, viewVec, walk) : tsao_gtaoSliceBent(g.s, viewVec, h.x, h.y);
    t.bent += m * tsao_gtaoSliceDensity(g.s, viewVec);
  }
  t.moving += g.moving;
  t.mipSum += g.mipSum;
  return t;
}

// The bitmask's walk over a slice's runs, which gives both its visibility and its moment (with
// TSAO_OPT_BENT_NORMALS); GTAO: none.
TSAO_FN vec3 tsao_gtaoWalk(TSAO_IN(TsaoGtaoSamples) g, TSAO_IN(TsaoConstants) k) {
  return tsao_option(k, TSAO_OPT_BITMASK)
             ? tsao_bitmaskSliceWalk(g.s, g.occluded, tsao_option(k, TSAO_OPT_BENT_NORMALS))
             : vec3(0.0f);
}

// Adds one slice's visibility (and moment) to the sum.
TSAO_FN TsaoGtaoSum tsao_gtaoSumSlice(TsaoGtaoSum t, TSAO_IN(TsaoGtaoSamples) g, vec3 viewVec,
                                      TSAO_IN(TsaoConstants) k) {
  return tsao_gtaoSumWalked(t, g, tsao_gtaoWalk(g, k), viewVec, k);
}

// The sliced estimators' AO from a visibility: clamped, raised to gtaoPower.
TSAO_FN float tsao_gtaoPowered(float visibility, TSAO_IN(TsaoConstants) k) {
  return pow(max(tsao_saturate(visibility), 1e-6f), k.gtaoParams.z);
}

// The pixel's result from the sum over its `slices` slices of `steps` steps a side (normal n).
TSAO_FN TsaoAoResult tsao_gtaoFinish(TSAO_IN(TsaoGtaoSum) t, vec3 n, int slices, int steps,
                                     TSAO_IN(TsaoConstants) k) {
  TsaoAoResult r;
  float tapCount = float(2 * slices * steps);
  // One slice's estimate can exceed 1 (slices whose plane holds the normal count for more):
  // only the mean over slice angles is the visibility, so the temporal filter accumulates the
  // unclamped value, and the output is clamped and raised to gtaoPower (tsao_outputValue).
  float visibility = t.visibility / float(slices);
  r.ao = tsao_gtaoPowered(visibility, k);
  r.linear = visibility;
  r.movingTaps = t.moving;
  r.meanMip = t.mipSum / tapCount;
  r.taps = tapCount;
  // 3/2: an open plane's moment is then its normal (gtao.h). A wholly occluded pixel's moment
  // is 0; a thousandth of the normal keeps its direction defined (the normal's).
  r.bent = t.bent * (1.5f / float(slices)) + n * 1e-3f;
  return r;
}

// A background pixel's result: unoccluded, no taps.
TSAO_FN TsaoAoResult tsao_gtaoBackground() {
  TsaoAoResult r;
  r.ao = 1.0f;
  r.linear = 1.0f;
  r.movingTaps = 0.0f;
  r.meanMip = 0.0f;
  r.taps = 0.0f;
  r.bent = vec3(0.0f);
  return r;
}

// More taps where the history is short (TSAO_OPT_YOUNG_TAPS, docs/ALGORITHM.md, "4d"): the
// mean of `mean`, which holds `n` evaluations of a pixel, and one more, `next`. The visibility is
// averaged before the clamp (and GTAO's power), the moving taps and mip levels as means (the
// samples term keeps its scale), the taps summed.
TSAO_FN TsaoAoResult tsao_mergeEvaluation(TsaoAoResult mean, TsaoAoResult next, float n, TSAO_IN(TsaoConstants) k) {
  float w = 1.0f / (n + 1.0f);
  TsaoAoResult r;
  r.linear = tsao_lerp(mean.linear, next.linear, w);
  r.ao = tsao_option(k, TSAO_OPT_GTAO) ? tsao_gtaoPowered(r.linear, k) : max(0.0f, r.linear);
  r.movingTaps = tsao_lerp(mean.movingTaps, next.movingTaps, w);
  r.meanMip = tsao_lerp(mean.meanMip, next.meanMip, w);
  r.taps = mean.taps + next.taps;
  r.bent = mean.bent + (next.bent - mean.bent) * w;
  return r;
}

// The slice angle of slice i of `slices` turned by angleOffset (a fraction of the half turn
// they share).
TSAO_FN float tsao_gtaoSliceAngle(int i, int slices, float angleOffset) {
  return (float(i) + angleOffset) / float(slices) * TSAO_PI;
}

TSAO_END

#endif
