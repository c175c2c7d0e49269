// The spiral tap loop. Included where its accessors are in scope (see ao.h): after them in a
// GLSL entry point, inside the kernel struct in C++. No include guard: each kernel includes it
// once. Requires ao.h included at file scope first.
//
// The loop is written as begin / one tap / end so that a CPU can run the same tap step over a
// row of pixels in SIMD lanes (taps outer, pixels inner); tsao_ambientObscurance is the plain
// loop that GLSL and scalar code use.

// Accumulates one tap (index i) into `s`. ssRadius: the effect radius projected to pixels at
// this depth; invCount = 1 / taps.
TSAO_FN TsaoAoState tsao_aoTap(TsaoAoState s, int i, ivec2 pixel, vec3 c, vec3 n, float ssRadius, float radiusOffset,
                               float invCount, vec2 step, TSAO_IN(TsaoConstants) k) {
  float ssR = (float(i) + radiusOffset) * invCount * ssRadius;
  int mip = tsao_tapMip(ssR, k.size.z);
  ivec2 tap = pixel + ivec2(floor(s.dir.x * ssR + 0.5f), floor(s.dir.y * ssR + 0.5f));
  tap = clamp(tap, tsao_tapLow(k), tsao_tapHigh(k));
  ivec2 mipSize = tsao_mipSize(mip);
  ivec2 chain = tsao_chainTexel(tap, k);
  ivec2 texel = min(ivec2(chain.x >> mip, chain.y >> mip), mipSize - ivec2(1));
  float csz = tsao_loadCsz(texel, mip);
  vec2 tapPos = vec2(float(tap.x) + 0.5f, float(tap.y) + 0.5f);
  vec3 q = tsao_viewPosition(tapPos, tsao_cszDistance(csz), k.projInfo);
  float contribution = tsao_tapContribution(c, n, q, k.aoParams.y, k.aoParams.z);
  if (tsao_layerUse(TSAO_OPT_LAYER_TAPS, k)) {  // uniform: folded or unswitched
    // The surface behind the visible one at the tap (docs/ALGORITHM.md, "8. Second depth
    // layer"): what occludes more counts. Background behind: no contribution.
    vec3 q2 = tsao_viewPosition(tapPos, tsao_loadLayer(texel, mip), k.projInfo);
    contribution = max(contribution, tsao_tapContribution(c, n, q2, k.aoParams.y, k.aoParams.z));
  }
  TsaoAoState r;
  r.sum = s.sum + contribution;
  r.moving = s.moving + (tsao_tapCountsAsMoving(csz, c, q, k) ? 1.0f : 0.0f);
  r.mipSum = s.mipSum + float(mip);
  // Incremental rotation: one cos/sin per pixel (the pattern's), a complex multiply per tap.
  r.dir = vec2(s.dir.x * step.x - s.dir.y * step.y, s.dir.x * step.y + s.dir.y * step.x);
  return r;
}

// The camera-facing view-space normal at a pixel: the input normal (accessor
// tsao_loadNormal, used when TSAO_OPT_NORMALS_INPUT is set) or reconstructed from level 0.
TSAO_FN vec3 tsao_pixelNormal(ivec2 p, vec3 c, TSAO_IN(TsaoConstants) k) {
  if (tsao_option(k, TSAO_OPT_NORMALS_INPUT)) {
    return normalize(tsao_loadNormal(p));  // uniform: a vectorizer unswitches it
  }
  // The neighbours may lie in the guard band: the chain's edges are the image's.
  ivec2 first = tsao_tapLow(k);
  ivec2 last = tsao_tapHigh(k);
  ivec2 pl = ivec2(max(p.x - 1, first.x), p.y);
  ivec2 pr = ivec2(min(p.x + 1, last.x), p.y);
  ivec2 pu = ivec2(p.x, max(p.y - 1, first.y));
  ivec2 pd = ivec2(p.x, min(p.y + 1, last.y));
  vec3 left = tsao_viewPosition(vec2(float(pl.x) + 0.5f, float(pl.y) + 0.5f),
                                tsao_cszDistance(tsao_loadCsz(tsao_chainTexel(pl, k), 0)), k.projInfo);
  vec3 right = tsao_viewPosition(vec2(float(pr.x) + 0.5f, float(pr.y) + 0.5f),
                                 tsao_cszDistance(tsao_loadCsz(tsao_chainTexel(pr, k), 0)), k.projInfo);
  vec3 up = tsao_viewPosition(vec2(float(pu.x) + 0.5f, float(pu.y) + 0.5f),
                              tsao_cszDistance(tsao_loadCsz(tsao_chainTexel(pu, k), 0)), k.projInfo);
  vec3 down = tsao_viewPosition(vec2(float(pd.x) + 0.5f, float(pd.y) + 0.5f),
                                tsao_cszDistance(tsao_loadCsz(tsao_chainTexel(pd, k), 0)), k.projInfo);
  return tsao_reconstructNormal(c, left, right, up, down, p.x == first.x, p.x == last.x, p.y == first.y, p.y == last.y);
}

// Visibility at a pixel whose view position is c and normal n, from taps of `pattern`.
TSAO_FN TsaoAoResult tsao_ambientObscurance(ivec2 pixel, vec3 c, vec3 n, float ssRadius,
                                            TSAO_IN(TsaoTapPattern) pattern, TSAO_IN(TsaoConstants) k) {
  TsaoAoState s = tsao_aoBegin(pattern.startRotation);
  float invCount = 1.0f / float(pattern.count);
  for (int i = 0; i < pattern.count; ++i) {
    s = tsao_aoTap(s, i, pixel, c, n, ssRadius, pattern.radiusOffset, invCount, pattern.stepRotation, k);
  }
  return tsao_aoEnd(s, pattern.count, k);
}

TSAO_FN TsaoAoPixel tsao_aoSetup(ivec2 p, TSAO_IN(TsaoConstants) k) {
  TsaoAoPixel px;
  float z = tsao_cszDistance(tsao_loadCsz(tsao_chainTexel(p, k), 0));
  px.background = tsao_isBackground(z);
  px.c = tsao_viewPosition(vec2(float(p.x) + 0.5f, float(p.y) + 0.5f), z, k.projInfo);
  px.n = tsao_pixelNormal(p, px.c, k);  // finite and unused on background pixels
  px.ssRadius = px.background ? 0.0f : k.aoPattern.x * k.aoParams.x / z;
  return px;
}

// Everything the AO pass does at one pixel: set-up, the tap loop, the result. (The CPU backend
// runs the same three steps, each over a row of pixels in SIMD lanes.)
TSAO_FN TsaoAoResult tsao_aoAtPixel(ivec2 p, TSAO_IN(TsaoTapPattern) pattern, TSAO_IN(TsaoConstants) k) {
  TsaoAoPixel px = tsao_aoSetup(p, k);
  if (px.background) {
    return tsao_aoFinish(tsao_aoBegin(pattern.startRotation), true, pattern.count, k);
  }
  return tsao_ambientObscurance(p, px.c, px.n, px.ssRadius, pattern, k);
}

// One tap of a slice through the pixel px (not background): step j of `steps` (offset by
// stepOffset) on `side` (0: toward the slice's screen direction, 1: away). GTAO raises that
// side's horizon; with TSAO_OPT_BITMASK the tap marks the sectors it occludes instead. The
// taps' order does not matter (maxima, a union and whole counts). (The CPU backend runs each
// tap over a row of pixels in SIMD lanes, as SAO's.)
TSAO_FN TsaoGtaoSamples tsao_gtaoSliceTap(TsaoGtaoSamples g, ivec2 p, TSAO_IN(TsaoAoPixel) px, vec3 viewVec, int j,
                                          int steps, int side, float stepOffset, TSAO_IN(TsaoConstants) k) {
  float dist = tsao_gtaoStepDistance(j, steps, stepOffset, px.ssRadius, k);
  int mip = tsao_tapMip(dist, k.size.z);
  ivec2 mipSize = tsao_mipSize(mip);
  float sign = side == 0 ? 1.0f : -1.0f;
  ivec2 tap = p + ivec2(floor(sign * g.s.screenDir.x * dist + 0.5f), floor(sign * g.s.screenDir.y * dist + 0.5f));
  tap = clamp(tap, tsao_tapLow(k), tsao_tapHigh(k));
  ivec2 chain = tsao_chainTexel(tap, k);
  ivec2 texel = min(ivec2(chain.x >> mip, chain.y >> mip), mipSize - ivec2(1));
  float csz = tsao_loadCsz(texel, mip);
  vec2 tapPos = vec2(float(tap.x) + 0.5f, float(tap.y) + 0.5f);
  vec3 q = tsao_viewPosition(tapPos, tsao_cszDistance(csz), k.projInfo);
  // The second depth layer behind the sample (docs/ALGORITHM.md, "8. Second depth layer"),
  // read only where a use of it is on; background behind reads TSAO_MAX_Z.
  bool layerTaps = tsao_layerUse(TSAO_OPT_LAYER_TAPS, k);
  bool layerThickness = tsao_layerUse(TSAO_OPT_LAYER_THICKNESS, k);
  float z2 = (layerTaps || layerThickness) ? tsao_loadLayer(texel, mip) : TSAO_MAX_Z;
  vec3 q2 = tsao_viewPosition(tapPos, z2, k.projInfo);
  if (tsao_option(k, TSAO_OPT_BITMASK)) {
    // Samples within the radius occlude from their front to their back, thickness metres
    // (plus a share of the pixel's distance) farther along the view (gtao.h); with the layer,
    // the sample's back is the layer's surface behind it, where there is one.
    vec3 front = q - px.c;
    float thickness = k.bitmaskParams.x + k.bitmaskParams.y * length(px.c);
    float sampleThickness = layerThickness && !tsao_isBackground(z2) ? length(q2 - q) : thickness;
    if (dot(front, front) < k.aoParams.y) {
      g.occluded |= tsao_bitmaskSample(g.s, front, viewVec, sampleThickness, sign);
    }
    // The layer's own surface occludes from its front, with the constant thickness.
    vec3 behind = q2 - px.c;
    if (layerTaps && dot(behind, behind) < k.aoParams.y) {
      g.occluded |= tsao_bitmaskSample(g.s, behind, viewVec, thickness, sign);
    }
  } else {
    vec2 low = tsao_gtaoLowHorizons(g.s);
    float h = tsao_gtaoHorizonCos(q - px.c, viewVec, side == 0 ? low.x : low.y, k);
    // The layer's point raises the horizon where it lies higher (its falloff applies).
    h = layerTaps ? max(h, tsao_gtaoHorizonCos(q2 - px.c, viewVec, side == 0 ? low.x : low.y, k)) : h;
    if (side == 0) {
      g.horizon.x = max(g.horizon.x, h);
    } else {
      g.horizon.y = max(g.horizon.y, h);
    }
  }
  g.moving += tsao_tapCountsAsMoving(csz, px.c, q, k) ? 1.0f : 0.0f;
  g.mipSum += float(mip);
  return g;
}

// GTAO at a pixel (gtao.h): `slices` slices turned by angleOffset, `steps` steps a side offset
// by stepOffset; 2 * slices * steps depth taps.
TSAO_FN TsaoAoResult tsao_gtaoAtPixel(ivec2 p, float angleOffset, float stepOffset, int slices, int steps,
                                      TSAO_IN(TsaoConstants) k) {
  TsaoAoPixel px = tsao_aoSetup(p, k);
  if (px.background) {
    return tsao_gtaoBackground();
  }
  vec3 viewVec = normalize(-px.c);
  TsaoGtaoSum t = tsao_gtaoSumBegin();
  for (int slice = 0; slice < slices; ++slice) {
    TsaoGtaoSamples g = tsao_gtaoSliceBegin(tsao_gtaoSliceAngle(slice, slices, angleOffset), viewVec, px.n);
    for (int j = 0; j < steps; ++j) {
      for (int side = 0; side < 2; ++side) {
        g = tsao_gtaoSliceTap(g, p, px, viewVec, j, steps, side, stepOffset, k);
      }
    }
    t = tsao_gtaoSumSlice(t, g, viewVec, k);
  }
  return tsao_gtaoFinish(t, px.n, slices, steps, k);
}

// The effect's AO at a pixel with the estimator the settings choose.
TSAO_FN TsaoAoResult tsao_effectAoAtPixel(ivec2 p, TSAO_IN(TsaoConstants) k) {
  if (tsao_option(k, TSAO_OPT_GTAO)) {
    vec2 u = tsao_patternNumbers(p, k);
    return tsao_gtaoAtPixel(p, u.x, u.y, tsao_gtaoSlices(k), tsao_gtaoSteps(k), k);
  }
  return tsao_aoAtPixel(p, tsao_effectPattern(p, k), k);
}

// The effect's estimate at a pixel with its pattern this frame shifted by `shift` (a fraction
// in [0, 1): tsao_effectPatternShifted, tsao_patternNumbersShifted). Shifts j / (n + 1),
// j = 1..n, interleave n more evaluations with this frame's: what a young tile adds
// (tsao_youngEvaluations).
TSAO_FN TsaoAoResult tsao_effectAoShifted(ivec2 p, float shift, TSAO_IN(TsaoConstants) k) {
  if (tsao_option(k, TSAO_OPT_GTAO)) {
    vec2 u = tsao_patternNumbersShifted(p, shift, k);
    return tsao_gtaoAtPixel(p, u.x, u.y, tsao_gtaoSlices(k), tsao_gtaoSteps(k), k);
  }
  return tsao_aoAtPixel(p, tsao_effectPatternShifted(p, shift, k), k);
}

// A pixel of a young tile (TSAO_OPT_YOUNG_TAPS): its estimate this frame, `first`, and the
// aoStep.z evaluations more that the setting youngEvaluations asks for, averaged.
TSAO_FN TsaoAoResult tsao_youngEvaluations(TsaoAoResult first, ivec2 p, TSAO_IN(TsaoConstants) k) {
  int more = int(k.aoStep.z);
  TsaoAoResult r = first;
  for (int j = 1; j <= more; ++j) {
    r = tsao_mergeEvaluation(r, tsao_effectAoShifted(p, float(j) / float(more + 1), k), float(j), k);
  }
  return r;
}
