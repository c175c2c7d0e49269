// The temporal pass at one pixel: reprojection, history fetches and the similarity blend.
// Included where its accessors are in scope (see ao.h for the pattern); requires temporal.h
// and depth.h at file scope. Accessors (texels already clamped by the caller of each):
//   vec2 tsao_loadCurrent(ivec2 p)   -- (this frame's AO, moving taps)
//   float tsao_loadCurrentZ(ivec2 p) -- this frame's camera distance
//   vec2 tsao_loadMotion(ivec2 p)    -- motion vector, uv_prev = uv + mv
//   vec3 tsao_loadHistory(ivec2 p)   -- previous (AO, samples term, frame count)
//   float tsao_loadPrevZ(ivec2 p)    -- previous camera distance
//   int tsao_clampWindow()           -- the accumulating filter's clamp window radius,
//                                       tsao_clampRadius(k) (an accessor so that the CPU can
//                                       make it a constant of a row loop)
// The accumulating filter (TSAO_OPT_ACCUMULATE) also reads this frame's AO and camera distance
// around p, so its accessors must serve any p, not only the pixel being filtered.

// Bilinear history AO at a pixel position (centres at +0.5), edge-clamped, from four texels.
TSAO_FN float tsao_historyBilinear(vec2 pos, TSAO_IN(TsaoConstants) k) {
  TsaoBilinear b = tsao_bilinearAt(pos, k);
  float top = tsao_lerp(tsao_loadHistory(b.p0).x, tsao_loadHistory(ivec2(b.p1.x, b.p0.y)).x, b.t.x);
  float bottom = tsao_lerp(tsao_loadHistory(ivec2(b.p0.x, b.p1.y)).x, tsao_loadHistory(b.p1).x, b.t.x);
  return tsao_lerp(top, bottom, b.t.y);
}

// Catmull-Rom weights of the four texels around a sample at fraction t of the way from the
// second to the third.
TSAO_FN vec4 tsao_catmullRomWeights(float t) {
  return vec4(t * (-0.5f + t * (1.0f - 0.5f * t)), 1.0f + t * t * (-2.5f + 1.5f * t),
              t * (0.5f + t * (2.0f - 1.5f * t)), t * t * (-0.5f + 0.5f * t));
}

// One row of the Catmull-Rom filter: four texels of row y at columns x0..x3, weighted.
TSAO_FN float tsao_catmullRomRow(int x0, int x1, int x2, int x3, int y, vec4 w) {
  return tsao_loadHistory(ivec2(x0, y)).x * w.x + tsao_loadHistory(ivec2(x1, y)).x * w.y +
         tsao_loadHistory(ivec2(x2, y)).x * w.z + tsao_loadHistory(ivec2(x3, y)).x * w.w;
}

// Catmull-Rom history AO at a pixel position over the 4x4 texels around it, edge-clamped, then
// clamped to the range of the 4 nearest (the filter's overshoot at edges would invent AO).
// Repeated bilinear resampling blurs a moving view's history a little more every frame; this
// keeps its detail (docs/log/DECISIONS.md, "History filter").
TSAO_FN float tsao_historyCatmullRom(vec2 pos, TSAO_IN(TsaoConstants) k) {
  vec2 f = pos - vec2(0.5f);
  vec2 f0 = floor(f);
  vec2 t = f - f0;
  ivec2 base = ivec2(f0);
  ivec2 last = ivec2(k.size.x - 1, k.size.y - 1);
  vec4 wx = tsao_catmullRomWeights(t.x);
  vec4 wy = tsao_catmullRomWeights(t.y);
  // The four columns and rows, each clamped once (edge-clamped texels).
  int x0 = clamp(base.x - 1, 0, last.x);
  int x1 = clamp(base.x, 0, last.x);
  int x2 = clamp(base.x + 1, 0, last.x);
  int x3 = clamp(base.x + 2, 0, last.x);
  int y0 = clamp(base.y - 1, 0, last.y);
  int y1 = clamp(base.y, 0, last.y);
  int y2 = clamp(base.y + 1, 0, last.y);
  int y3 = clamp(base.y + 2, 0, last.y);
  float sum = tsao_catmullRomRow(x0, x1, x2, x3, y0, wx) * wy.x;
  sum += tsao_catmullRomRow(x0, x1, x2, x3, y1, wx) * wy.y;
  sum += tsao_catmullRomRow(x0, x1, x2, x3, y2, wx) * wy.z;
  sum += tsao_catmullRomRow(x0, x1, x2, x3, y3, wx) * wy.w;
  float a = tsao_loadHistory(ivec2(x1, y1)).x;
  float b = tsao_loadHistory(ivec2(x2, y1)).x;
  float c = tsao_loadHistory(ivec2(x1, y2)).x;
  float d = tsao_loadHistory(ivec2(x2, y2)).x;
  return clamp(sum, min(min(a, b), min(c, d)), max(max(a, b), max(c, d)));
}

// The history under a bilinear footprint at `pos` whose texels are the same surface: each of
// the four texels counts when its camera distance is within `tolerance` of `expectedZ`; the
// valid texels' bilinear weights are renormalized (NRD's footprint; a texel across an edge
// would otherwise mix another surface's AO in). TsaoFootprint: temporal.h.
TSAO_FN TsaoFootprint tsao_historyFootprint(vec2 pos, float expectedZ, float tolerance, TSAO_IN(TsaoConstants) k) {
  TsaoBilinear b = tsao_bilinearAt(pos, k);
  vec2 t = b.t;
  ivec2 p0 = b.p0;
  ivec2 p1 = b.p1;
  ivec2 q1 = ivec2(p1.x, p0.y);
  ivec2 q2 = ivec2(p0.x, p1.y);
  vec3 h0 = tsao_loadHistory(p0);
  vec3 h1 = tsao_loadHistory(q1);
  vec3 h2 = tsao_loadHistory(q2);
  vec3 h3 = tsao_loadHistory(p1);
  float v0 = abs(tsao_loadPrevZ(p0) - expectedZ) <= tolerance ? 1.0f : 0.0f;
  float v1 = abs(tsao_loadPrevZ(q1) - expectedZ) <= tolerance ? 1.0f : 0.0f;
  float v2 = abs(tsao_loadPrevZ(q2) - expectedZ) <= tolerance ? 1.0f : 0.0f;
  float v3 = abs(tsao_loadPrevZ(p1) - expectedZ) <= tolerance ? 1.0f : 0.0f;
  float w0 = (1.0f - t.x) * (1.0f - t.y) * v0;
  float w1 = t.x * (1.0f - t.y) * v1;
  float w2 = (1.0f - t.x) * t.y * v2;
  float w3 = t.x * t.y * v3;
  float sum = w0 + w1 + w2 + w3;
  float inv = sum > 1e-4f ? 1.0f / sum : 0.0f;
  TsaoFootprint fp;
  fp.ao = (w0 * h0.x + w1 * h1.x + w2 * h2.x + w3 * h3.x) * inv;
  fp.samples = (w0 * h0.y + w1 * h1.y + w2 * h2.y + w3 * h3.y) * inv;
  fp.frames = (w0 * h0.z + w1 * h1.z + w2 * h2.z + w3 * h3.z) * inv;
  fp.quality = sum > 1e-4f ? sum : 0.0f;
  fp.full = v0 + v1 + v2 + v3 > 3.5f;
  return fp;
}

// Mean and standard deviation of this frame's AO over the (2r + 1)^2 pixels around p
// (edge-clamped): the box the accumulating filter clamps the history to (HDRP's GTAO clamps to
// a 3x3 box, NRD to mean +- 1.1-2 sigma).
TSAO_FN vec2 tsao_currentStatistics(ivec2 p, int r, TSAO_IN(TsaoConstants) k) {
  ivec2 last = ivec2(k.size.x - 1, k.size.y - 1);
  float sum = 0.0f;
  float sum2 = 0.0f;
  TSAO_UNROLL
  for (int j = -r; j <= r; ++j) {
    TSAO_UNROLL
    for (int i = -r; i <= r; ++i) {
      float v = tsao_loadCurrent(clamp(p + ivec2(i, j), ivec2(0), last)).x;
      sum += v;
      sum2 += v * v;
    }
  }
  float n = float((2 * r + 1) * (2 * r + 1));
  float mean = sum / n;
  return vec2(mean, sqrt(max(sum2 / n - mean * mean, 0.0f)));
}

// The depth slope at p (camera distance per pixel, each axis's smaller one-sided difference,
// so that a silhouette beside p does not count): how much a history texel up to a pixel away
// may differ from the distance expected at the reprojected point on a slanted surface.
TSAO_FN float tsao_depthSlope(ivec2 p, float z, TSAO_IN(TsaoConstants) k) {
  ivec2 last = ivec2(k.size.x - 1, k.size.y - 1);
  float l = abs(tsao_loadCurrentZ(clamp(p - ivec2(1, 0), ivec2(0), last)) - z);
  float r = abs(tsao_loadCurrentZ(clamp(p + ivec2(1, 0), ivec2(0), last)) - z);
  float d = abs(tsao_loadCurrentZ(clamp(p - ivec2(0, 1), ivec2(0), last)) - z);
  float u = abs(tsao_loadCurrentZ(clamp(p + ivec2(0, 1), ivec2(0), last)) - z);
  return min(l, r) + min(d, u);
}

// The accumulating filter at one pixel, from what tsao_temporalAtPixel derived: the footprint,
// the clamp and the blend (temporal.h).
TSAO_FN TsaoTemporalTerms tsao_accumulateAtPixel(ivec2 p, vec2 cur, float z, vec3 c, vec2 prevPos, float expectedZ,
                                                 bool valid, TSAO_IN(TsaoConstants) k) {
  float tolerance = k.accumParams.z * expectedZ + tsao_depthSlope(p, z, k);
  TsaoFootprint fp = tsao_historyFootprint(prevPos, expectedZ, tolerance, k);
  bool cubic = tsao_option(k, TSAO_OPT_CUBIC_HISTORY) && fp.full;
  float history = cubic ? tsao_historyCatmullRom(prevPos, k) : fp.ao;
  bool clampOn = k.accumParams.y > 0.0f;
  vec2 stats = tsao_currentStatistics(p, tsao_clampWindow(), k);
  float halfWidth = clampOn ? k.accumParams.y * stats.y + 0.01f : 1.0f;
  float clamped = clampOn ? clamp(history, stats.x - halfWidth, stats.x + halfWidth) : history;
  bool historyValid = valid && fp.quality > 0.0f;
  float viewChange = tsao_viewChange(c, vec3(k.prevEye.x, k.prevEye.y, k.prevEye.z), expectedZ, z);
  return tsao_accumulateBlend(cur.x, cur.y, historyValid ? clamped : cur.x, fp.frames, abs(history - clamped),
                              halfWidth, fp.quality, fp.samples, viewChange, historyValid, k);
}

// Whether a pixel is young before its AO is computed (TSAO_OPT_YOUNG_TAPS, docs/ALGORITHM.md,
// "4d"): its history would hold fewer than aoStep.w whole frames. The prediction: the previous
// history's frame count at the nearest texel of the reprojected position, where that texel's
// camera distance passes the accumulating filter's footprint test (tolerance and depth slope);
// 0 frames without history, off screen or disoccluded. This frame's own terms (the velocity,
// the clamp, the samples term) are not known yet and do not count. Background: never young.
TSAO_FN bool tsao_youngPixel(ivec2 p, TSAO_IN(TsaoConstants) k) {
  float z = tsao_loadCurrentZ(p);
  vec2 size = vec2(float(k.size.x), float(k.size.y));
  vec2 prevPos = tsao_previousPixelPos(p, tsao_loadMotion(p), size);
  bool inside = prevPos.x >= 0.0f && prevPos.y >= 0.0f && prevPos.x < size.x && prevPos.y < size.y;
  vec3 c = tsao_viewPosition(vec2(float(p.x) + 0.5f, float(p.y) + 0.5f), z, k.projInfo);
  float expectedZ = -(k.viewToPrevView[0].z * c.x + k.viewToPrevView[1].z * c.y + k.viewToPrevView[2].z * c.z +
                      k.viewToPrevView[3].z);
  ivec2 pp = clamp(ivec2(prevPos), ivec2(0), ivec2(k.size.x - 1, k.size.y - 1));
  float tolerance = k.accumParams.z * expectedZ + tsao_depthSlope(p, z, k);
  bool same = abs(tsao_loadPrevZ(pp) - expectedZ) <= tolerance;
  bool valid = tsao_option(k, TSAO_OPT_USE_HISTORY) && inside && same;
  float frames = valid ? tsao_loadHistory(pp).z : 0.0f;
  // The count to the nearest whole frame: the counts gather just under whole numbers (a still
  // history's, discounted by similarities just under 1), so a threshold halfway between them
  // does not part pixels by rounding, nor by the GPU's half-float history.
  return !tsao_isBackground(z) && frames + 0.5f < k.aoStep.w;
}

// Straight-line on purpose (no early return, every load in bounds): the CPU backend runs it
// over a row in SIMD lanes. Background: AO 1, all terms 0. Temporal off: this frame's AO, depth
// term 1. Otherwise the blend; where the history is invalid (reset, off screen) its weight is 0,
// and off-screen pixels show a depth term of 0.
TSAO_FN TsaoTemporalTerms tsao_temporalAtPixel(ivec2 p, TSAO_IN(TsaoConstants) k) {
  vec2 cur = tsao_loadCurrent(p);
  float z = tsao_loadCurrentZ(p);
  bool background = tsao_isBackground(z);
  bool temporal = tsao_option(k, TSAO_OPT_TEMPORAL);
  bool useHistory = tsao_option(k, TSAO_OPT_USE_HISTORY);
  vec2 size = vec2(float(k.size.x), float(k.size.y));
  vec2 mv = tsao_loadMotion(p);
  vec2 prevPos = tsao_previousPixelPos(p, mv, size);
  bool inside = prevPos.x >= 0.0f && prevPos.y >= 0.0f && prevPos.x < size.x && prevPos.y < size.y;
  bool valid = useHistory && inside;
  vec3 c = tsao_viewPosition(vec2(float(p.x) + 0.5f, float(p.y) + 0.5f), z, k.projInfo);
  // This point's distance from the previous camera: row z of viewToPrevView, written out.
  float prevViewZ = k.viewToPrevView[0].z * c.x + k.viewToPrevView[1].z * c.y + k.viewToPrevView[2].z * c.z +
                    k.viewToPrevView[3].z;
  TsaoTemporalTerms t;
#ifndef TSAO_FUSED_TEMPORAL
  // Not in the article's fused AO dispatch (ao.comp): the accumulating filter runs as its own
  // pass (temporal.comp), and the branch alone would cost that dispatch on lavapipe.
  if (tsao_option(k, TSAO_OPT_ACCUMULATE)) {
    t = tsao_accumulateAtPixel(p, cur, z, c, prevPos, -prevViewZ, valid, k);
  } else
#endif
  {
    ivec2 pp = clamp(ivec2(prevPos), ivec2(0), ivec2(k.size.x - 1, k.size.y - 1));
    // Loaded unconditionally (the positions are clamped), then selected.
    float loadedZ = tsao_loadPrevZ(pp);
    vec3 loaded = tsao_loadHistory(pp);
    float loadedAo = tsao_option(k, TSAO_OPT_CUBIC_HISTORY) ? tsao_historyCatmullRom(prevPos, k)
                                                                       : tsao_historyBilinear(prevPos, k);
    float prevZ = valid ? loadedZ : 1.0f;
    float prevSamples = valid ? loaded.y : 0.0f;
    float historyAo = valid ? loadedAo : cur.x;
    float speed = length(vec2(mv.x * size.x, mv.y * size.y));
    t = tsao_temporalBlend(cur.x, cur.y, -prevViewZ, prevZ, historyAo, prevSamples, speed, valid, k);
    t = tsao_historyConfidence(t, cur.x, historyAo, valid ? loaded.z : 0.0f, k);
  }
  t.depthSim = (!valid && useHistory) ? 0.0f : t.depthSim;
  bool passThrough = !temporal;
  t.depthSim = passThrough ? 1.0f : t.depthSim;
  t.velocitySim = passThrough ? 0.0f : t.velocitySim;
  t.samplesSim = passThrough ? 0.0f : t.samplesSim;
  t.similarity = passThrough ? 0.0f : t.similarity;
  t.ao = passThrough ? cur.x : t.ao;
  t.count = passThrough ? 0.0f : t.count;
  t.depthSim = background ? 0.0f : t.depthSim;
  t.velocitySim = background ? 0.0f : t.velocitySim;
  t.samplesSim = background ? 0.0f : t.samplesSim;
  t.similarity = background ? 0.0f : t.similarity;
  t.ao = background ? 1.0f : t.ao;
  t.count = background ? 0.0f : t.count;
  return t;
}
