// The temporal similarity function of "Temporal Reprojection and SAO" (Bitsquid blog, 2015),
// with the alternatives tsao measures where the article is silent or looks wrong
// (docs/ALGORITHM.md, "Decisions"). Each term is its own function so it can be shown alone.
#ifndef TSAO_SHARED_TEMPORAL_H
#define TSAO_SHARED_TEMPORAL_H

#include "constants.h"

TSAO_BEGIN

// Disocclusion term after Bowles et al. (relative depth). prevZ: camera distance stored in the
// history at the reprojected position; expectedZ: this pixel's distance from the previous camera.
// Printed form: saturate((prevZ / expectedZ)^4 + min); a history that is farther than expected
// (an object moved in front of it) then passes as similar. The symmetric form uses
// min/max of the two, so either direction of mismatch lowers similarity.
TSAO_FN float tsao_depthSimilarity(float prevZ, float expectedZ, float minSimilarity, bool printed) {
  float ratio = printed ? prevZ / expectedZ : min(prevZ, expectedZ) / max(prevZ, expectedZ);
  float r2 = ratio * ratio;
  return tsao_saturate(r2 * r2 + minSimilarity);
}

// Velocity term: grows with screen speed (pixels per frame).
TSAO_FN float tsao_velocitySimilarity(float pixelsPerFrame, float velocityScalar) {
  return tsao_saturate(pixelsPerFrame * velocityScalar);
}

// Dangerous-samples term (smooth invalidation after Mattausch et al., TSSAO).
// current = saturate(moving * SCALAR) * (LOW - MIN); smoothed = lerp(current, prev, smoothing);
// then min(smoothed, current) as printed, or max(smoothed, current) so the invalidation persists
// for a few frames after the moving object has passed.
TSAO_FN float tsao_currentSamplesTerm(float movingTaps, float scalar, float lowSimilarity, float minSimilarity) {
  return tsao_saturate(movingTaps * scalar) * (lowSimilarity - minSimilarity);
}
TSAO_FN float tsao_smoothSamplesTerm(float current, float prev, float smoothing, bool useMax) {
  float s = tsao_lerp(current, prev, smoothing);
  return useMax ? max(s, current) : min(s, current);
}

// Combination. Printed: (depth * LOW - velocity) * (LOW - HIGH) - samples, saturated; a still,
// unoccluded pixel then gets LOW * (LOW - HIGH), not LOW. Normalized: depth * lerp(LOW, HIGH,
// velocity) - samples, so a still pixel keeps LOW and a fast one HIGH.
TSAO_FN float tsao_combineSimilarity(float depthSim, float velocitySim, float samplesSim, float low, float high,
                                     bool printed) {
  float s;
  if (printed) {
    s = (depthSim * low - velocitySim) * (low - high);
  } else {
    s = depthSim * tsao_lerp(low, high, velocitySim);
  }
  return tsao_saturate(s - samplesSim);
}

struct TsaoTemporalTerms {
  float depthSim;
  float velocitySim;
  float samplesSim;
  float similarity;  // history weight of the exponential moving average
  float ao;          // lerp(current, history, similarity)
  float count;       // frames the new history holds (tsao_historyConfidence)
};

// Everything one pixel's reprojection decides. `historyValid`: the reprojected position is on
// screen and history exists (no reset); otherwise the history weight is 0.
TSAO_FN TsaoTemporalTerms tsao_temporalBlend(float currentAo, float movingTaps, float expectedZ, float prevZ,
                                             float historyAo, float prevSamples, float pixelsPerFrame,
                                             bool historyValid, TSAO_IN(TsaoConstants) k) {
  TsaoTemporalTerms t;
  float low = k.temporalParams.z;
  float high = k.temporalParams.w;
  t.depthSim = tsao_option(k, TSAO_OPT_DEPTH_TERM)
                   ? tsao_depthSimilarity(prevZ, expectedZ, k.temporalParams.x, tsao_option(k, TSAO_OPT_DEPTH_RATIO_PRINTED))
                   : 1.0f;
  t.velocitySim =
      tsao_option(k, TSAO_OPT_VELOCITY_TERM) ? tsao_velocitySimilarity(pixelsPerFrame, k.temporalParams.y) : 0.0f;
  float current = 0.0f;
  if (tsao_option(k, TSAO_OPT_SAMPLES_TERM)) {
    current = tsao_currentSamplesTerm(movingTaps, k.samplesParams.x, low, k.samplesParams.y);
  }
  float prev = historyValid ? prevSamples : 0.0f;
  if (tsao_option(k, TSAO_OPT_SAMPLES_DISOCCLUSION)) {
    prev *= t.depthSim;  // the stored term belongs to the surface the history came from
  }
  t.samplesSim = tsao_smoothSamplesTerm(current, prev, k.samplesParams.z, tsao_option(k, TSAO_OPT_SAMPLES_MAX));
  t.similarity = tsao_combineSimilarity(t.depthSim, t.velocitySim, t.samplesSim, low, high,
                                        tsao_option(k, TSAO_OPT_COMBINE_PRINTED));
  if (!historyValid) {
    t.similarity = 0.0f;
  }
  t.ao = tsao_lerp(currentAo, historyAo, t.similarity);
  t.count = 1.0f;
  return t;
}

// The history's frame count: `historyCount` frames held, discounted by how far the similarity
// trusts it (similarity / LOW), plus this frame; at most 255. With TSAO_OPT_CONFIDENCE the
// weight is also capped at m / (m + 1) for a discounted count m, so a new surface averages its
// first frames equally (1/2, 2/3, ...) instead of keeping its first frame's noise at LOW^n.
TSAO_FN TsaoTemporalTerms tsao_historyConfidence(TsaoTemporalTerms t, float currentAo, float historyAo,
                                                 float historyCount, TSAO_IN(TsaoConstants) k) {
  float low = k.temporalParams.z;
  float m = low > 0.0f ? historyCount * min(t.similarity / low, 1.0f) : 0.0f;
  t.count = min(m + 1.0f, 255.0f);
  if (tsao_option(k, TSAO_OPT_CONFIDENCE)) {
    t.similarity = min(t.similarity, m / (m + 1.0f));
    t.ao = tsao_lerp(currentAo, historyAo, t.similarity);
  }
  return t;
}

// ---- The accumulating filter (TSAO_OPT_ACCUMULATE; docs/ALGORITHM.md, 4b) ----
// A running mean whose length is a frame count, not a fixed exponential weight: a new surface
// averages its frames equally (1/2, 2/3, ...) up to `historyFrames`. What shortens the history
// is what says it is wrong: its depth footprint, how far a clamp to this frame's local
// statistics moved it (NRD's ReBLUR and HDRP's GTAO reject the same ways), the dangerous-samples
// term, and how much the view of the point changed. Screen speed alone lowers nothing. The view
// change does, because screen-space AO depends on the view: its converged value moves under
// a moving camera, as a specular signal does (NRD caps those by parallax).

// The four texels of a bilinear fetch at a pixel position (centres at +0.5), edge-clamped: the
// top-left one p0, the bottom-right one p1, and the fraction t of the way from p0 to p1.
struct TsaoBilinear {
  vec2 t;
  ivec2 p0;
  ivec2 p1;
};

TSAO_FN TsaoBilinear tsao_bilinearAt(vec2 pos, TSAO_IN(TsaoConstants) k) {
  vec2 f = pos - vec2(0.5f);
  vec2 f0 = floor(f);
  ivec2 last = ivec2(k.size.x - 1, k.size.y - 1);
  TsaoBilinear b;
  b.t = f - f0;
  b.p0 = clamp(ivec2(f0), ivec2(0), last);
  b.p1 = clamp(ivec2(f0) + ivec2(1), ivec2(0), last);
  return b;
}

// The history under a bilinear footprint whose texels are the same surface
// (tsao_historyFootprint in temporal_taps.h).
struct TsaoFootprint {
  float ao;       // history AO of the valid texels (bilinear, renormalized)
  float samples;  // their stored samples term
  float frames;   // their frame count
  float quality;  // the valid share of the bilinear weights, in [0, 1]
  bool full;      // all four texels valid (a Catmull-Rom fetch is then safe)
};

// Anti-lag: the frames a clamped history still counts as, shortened by the share of the clamp
// window's half-width the clamp had to move it (a history far outside this frame's statistics
// is stale, so the running mean restarts; NRD's SIGMA and AMD's shadow denoiser scale their
// frame counts by the same distance).
TSAO_FN float tsao_antiLag(float frames, float moved, float halfWidth, float strength) {
  return frames * tsao_saturate(1.0f - strength * moved / max(halfWidth, 1e-3f));
}

// The frames a history may count as when the dangerous-samples term allows it a weight of at
// most 1 - samples: n / (n + 1) <= 1 - samples.
TSAO_FN float tsao_samplesFrames(float frames, float samples) {
  float cap = 1.0f - samples;
  return min(frames, cap / max(1.0f - cap, 1e-4f));
}

// How much the view of a point changed since the previous frame, in degrees: the angle between
// the rays to it from the previous and the current camera (c: the point in this frame's view
// space, prevEye: the previous camera there), plus the relative change of its distance
// (prevZ / z) as 1% = 0.57 degree. Screen-space AO is a function of the view: the converged
// reference moves by about 0.004 a frame at a followed point on the hall's dolly, 0.01 on the
// Cornell box's orbit (reference_change in docs/METRICS.md).
TSAO_FN float tsao_viewChange(vec3 c, vec3 prevEye, float expectedZ, float z) {
  // The chord between the unit rays for the angle, and the difference over the nearer distance
  // for |log(prevZ / z)|: both within 1% below 30 degrees and 30% a frame, and free of asin and
  // log, which a CPU's row loop cannot run in SIMD lanes.
  vec3 now = normalize(c);
  vec3 before = normalize(c - prevEye);
  float angle = length(now - before);
  float scale = abs(expectedZ - z) / max(min(expectedZ, z), 1e-6f);
  return (angle + scale) * (180.0f / TSAO_PI);
}

// The blend of the accumulating filter. `historyAo` is already clamped, `moved` how far the
// clamp moved it and `halfWidth` the clamp's half-width (0 and 1 without a clamp), `frames` the
// frames the footprint's valid texels hold, discounted by `quality` (the valid share of the
// footprint's bilinear weights).
TSAO_FN TsaoTemporalTerms tsao_accumulateBlend(float currentAo, float movingTaps, float historyAo, float frames,
                                               float moved, float halfWidth, float quality, float prevSamples,
                                               float viewChange, bool historyValid, TSAO_IN(TsaoConstants) k) {
  TsaoTemporalTerms t;
  float maxFrames = k.accumParams.x / (1.0f + k.accumBlur.w * viewChange);
  t.depthSim = historyValid ? quality : 0.0f;
  t.velocitySim = historyValid ? tsao_saturate(moved / max(halfWidth, 1e-3f)) : 0.0f;
  // The dangerous-samples term with LOW = 1: at most 1 - MOVING_SAMPLES_MIN_SIMILARITY.
  float current = tsao_option(k, TSAO_OPT_SAMPLES_TERM)
                      ? tsao_currentSamplesTerm(movingTaps, k.samplesParams.x, 1.0f, k.samplesParams.y)
                      : 0.0f;
  float prev = historyValid ? prevSamples * quality : 0.0f;
  t.samplesSim = tsao_smoothSamplesTerm(current, prev, k.samplesParams.z, tsao_option(k, TSAO_OPT_SAMPLES_MAX));
  float n = historyValid ? frames * quality : 0.0f;
  n = tsao_antiLag(n, moved, halfWidth, k.accumParams.w);
  n = tsao_samplesFrames(n, t.samplesSim);
  n = min(n, max(maxFrames - 1.0f, 0.0f));
  t.similarity = n / (n + 1.0f);
  t.ao = tsao_lerp(currentAo, historyAo, t.similarity);
  t.count = n + 1.0f;
  return t;
}

TSAO_END

#endif
