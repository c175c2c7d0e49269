// The bilateral blur loop along one axis. Included where its accessor is in scope (see ao.h
// for the pattern); requires blur.h at file scope.
//   vec2 tsao_loadBlurTap(ivec2 pixel) -- (ao, camera distance) at a pixel, pixel already clamped.
//   float tsao_loadBlurFrames(ivec2 pixel) -- frames the pixel's history holds (read at the centre
//                                             only, for tsao_blurStrength).
// TSAO_BLUR_STRENGTH_ON: whether the strength applies at all (a GLSL entry point may bind it to a
// specialization constant, so a driver folds it away; always on in C++, where the strength is 1
// unless blurHistoryScale > 0).
// Written as begin / one tap / end (like the AO taps) so that a CPU can run one tap over a row
// of pixels in SIMD lanes; tsao_blurAxis is the plain loop.

#ifndef TSAO_BLUR_STRENGTH_ON
#define TSAO_BLUR_STRENGTH_ON true
#endif
// TSAO_HISTORY_FIX_ON: whether the history fix (blurParams.y, blur.h) may apply; as the strength,
// a GLSL entry point binds it to the pipeline that reads the history's frame count.
#ifndef TSAO_HISTORY_FIX_ON
#define TSAO_HISTORY_FIX_ON true
#endif

// Adds the texel at p (already clamped) to the running sums, its weight scaled by `share`.
TSAO_FN TsaoBlurState tsao_blurAdd(TsaoBlurState s, ivec2 p, float gauss, float share, bool fix,
                                   TSAO_IN(TsaoConstants) k) {
  vec2 tap = tsao_loadBlurTap(p);
  float w = tsao_blurWeight(gauss, k.blurParams.x, tsao_blurKey(tap.y), s.key);
  w = TSAO_BLUR_STRENGTH_ON ? w * s.strength : w;
  w = fix ? w * tsao_historyFixWeight(tsao_loadBlurFrames(p), s.frames) : w;
  w = tsao_isBackground(tap.y) ? 0.0f : w * share;
  TsaoBlurState o = s;
  o.sum = s.sum + tap.x * w;
  o.total = s.total + w;
  return o;
}

// One tap, `r` taps from the centre (r != 0), `stride` pixels apart; gauss = tsao_blurGauss(r, k),
// the same for every pixel (computed once per tap by the caller). With the history fix the
// spacing is the centre's own (TsaoBlurState.stride, a fraction of pixels): the tap then lies
// between two texels and takes both, each by its share, so that the output changes smoothly
// with the history's length (a rounded position would jump where the count crosses a step).
TSAO_FN TsaoBlurState tsao_blurTap(TsaoBlurState s, ivec2 pixel, ivec2 axis, int r, float gauss,
                                   TSAO_IN(TsaoConstants) k) {
  bool fix = TSAO_HISTORY_FIX_ON && k.blurParams.y > 0.0f;
  ivec2 last = ivec2(k.size.x - 1, k.size.y - 1);
  int sgn = r < 0 ? -1 : 1;
  float at = float(abs(r)) * s.stride;
  int inner = int(at);
  float f = fix ? at - float(inner) : 0.0f;
  int d = fix ? sgn * inner : r * int(k.blurParams.z);
  TsaoBlurState o = tsao_blurAdd(s, clamp(pixel + axis * d, ivec2(0), last), gauss, 1.0f - f, fix, k);
  if (fix) {
    o = tsao_blurAdd(o, clamp(pixel + axis * (d + sgn), ivec2(0), last), gauss, f, fix, k);
  }
  return o;
}

// The frames of the centre's history, which set its blur strength and the history fix's stride.
// Read only when they do (blurHistoryScale > 0 or the fix on): the article's default path then
// reads nothing more than before.
TSAO_FN float tsao_blurCentreFrames(ivec2 pixel, TSAO_IN(TsaoConstants) k) {
  return k.accumBlur.x > 0.0f || k.blurParams.y > 0.0f ? tsao_loadBlurFrames(pixel) : 0.0f;
}

// radius: taps on each side (k.blurParams.w; 0 copies the centre).
TSAO_FN float tsao_blurAxis(ivec2 pixel, ivec2 axis, int radius, float centreAo, float centreZ,
                            TSAO_IN(TsaoConstants) k) {
  TsaoBlurState s = tsao_blurBegin(centreAo, centreZ, tsao_blurCentreFrames(pixel, k), k);
  for (int r = -radius; r <= radius; ++r) {
    if (r != 0) {
      s = tsao_blurTap(s, pixel, axis, r, tsao_blurGauss(r, k), k);
    }
  }
  return tsao_blurEnd(s);
}

// The blur pass at one pixel along `axis` with `radius` taps a side: background stays 1.
TSAO_FN float tsao_blurAtPixel(ivec2 p, ivec2 axis, int radius, TSAO_IN(TsaoConstants) k) {
  vec2 centre = tsao_loadBlurTap(p);
  if (tsao_isBackground(centre.y)) {
    return 1.0f;
  }
  return tsao_blurAxis(p, axis, radius, centre.x, centre.y, k);
}
