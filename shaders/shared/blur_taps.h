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

// One tap, `r` taps from the centre (r != 0), `stride` pixels apart; gauss = tsao_blurGauss(r, k),
// the same for every pixel (computed once per tap by the caller).
TSAO_FN TsaoBlurState tsao_blurTap(TsaoBlurState s, ivec2 pixel, ivec2 axis, int r, float gauss,
                                   TSAO_IN(TsaoConstants) k) {
  int stride = int(k.blurParams.z);
  ivec2 p = clamp(pixel + axis * (r * stride), ivec2(0), ivec2(k.size.x - 1, k.size.y - 1));
  vec2 tap = tsao_loadBlurTap(p);
  float w = tsao_blurWeight(gauss, k.blurParams.x, tsao_blurKey(tap.y), s.key);
  w = TSAO_BLUR_STRENGTH_ON ? w * s.strength : w;
  w = tsao_isBackground(tap.y) ? 0.0f : w;
  TsaoBlurState o;
  o.key = s.key;
  o.sum = s.sum + tap.x * w;
  o.total = s.total + w;
  o.strength = s.strength;
  return o;
}

// The frames of the centre's history, which set its blur strength. Read only when they do
// (blurHistoryScale > 0): the article's default path then reads nothing more than before.
TSAO_FN float tsao_blurCentreFrames(ivec2 pixel, TSAO_IN(TsaoConstants) k) {
  return k.accumBlur.x > 0.0f ? tsao_loadBlurFrames(pixel) : 0.0f;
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
