// The bilateral blur loop along one axis. Included where its accessor is in scope (see ao.h
// for the pattern); requires blur.h at file scope.
//   vec2 tsao_loadBlurTap(ivec2 pixel) -- (ao, camera distance) at a pixel, pixel already clamped.

// radius: taps on each side (k.blurParams.w; 0 copies the centre).
TSAO_FN float tsao_blurAxis(ivec2 pixel, ivec2 axis, int radius, float centreAo, float centreZ,
                            TSAO_IN(TsaoConstants) k) {
  float key = tsao_blurKey(centreZ);
  int stride = int(k.blurParams.z);
  float wc = 0.3f + tsao_blurGauss(0, k);
  float sum = centreAo * wc;
  float total = wc;
  ivec2 last = ivec2(k.size.x - 1, k.size.y - 1);
  for (int r = -radius; r <= radius; ++r) {
    if (r != 0) {
      ivec2 p = clamp(pixel + axis * (r * stride), ivec2(0), last);
      vec2 tap = tsao_loadBlurTap(p);
      if (!tsao_isBackground(tap.y)) {
        float w = tsao_blurWeight(tsao_blurGauss(r, k), k.blurParams.x, tsao_blurKey(tap.y), key);
        sum += tap.x * w;
        total += w;
      }
    }
  }
  return sum / total;
}

// The blur pass at one pixel along `axis` with `radius` taps a side: background stays 1.
TSAO_FN float tsao_blurAtPixel(ivec2 p, ivec2 axis, int radius, TSAO_IN(TsaoConstants) k) {
  vec2 centre = tsao_loadBlurTap(p);
  if (tsao_isBackground(centre.y)) {
    return 1.0f;
  }
  return tsao_blurAxis(p, axis, radius, centre.x, centre.y, k);
}
