// SAO's separable depth-aware bilateral blur (McGuire et al., HPG 2012): 2R+1 taps spaced
// `stride` pixels, normalized Gaussian weights plus a floor of 0.3, cut by the difference of
// normalized depth.
#ifndef TSAO_SHARED_BLUR_H
#define TSAO_SHARED_BLUR_H

#include "depth.h"

TSAO_BEGIN

TSAO_FN float tsao_blurKey(float z) { return tsao_saturate(z * (1.0f / TSAO_BLUR_KEY_FAR)); }

// Constant indices only (see tsao_levelOrigin in depth.h).
TSAO_FN float tsao_blurGauss(int r, TSAO_IN(TsaoConstants) k) {
  int a = abs(r);
  vec4 g = a < 4 ? k.blurGauss[0] : (a < 8 ? k.blurGauss[1] : k.blurGauss[2]);
  int c = a & 3;
  return c == 0 ? g.x : (c == 1 ? g.y : (c == 2 ? g.z : g.w));
}

// Weight of a tap with Gaussian weight g and blur key tapKey, for a centre of key `key`.
TSAO_FN float tsao_blurWeight(float g, float sharpness, float tapKey, float key) {
  return (0.3f + g) * max(0.0f, 1.0f - sharpness * 2000.0f * abs(tapKey - key));
}

// Running sums of the blur loop (blur_taps.h).
struct TsaoBlurState {
  float key;       // the centre's blur key
  float sum;       // weighted AO
  float total;     // weights
  float strength;  // factor on every off-centre weight (tsao_blurStrength)
  float stride;    // pixels between this pixel's taps (tsao_blurStride)
  float frames;    // frames the centre's history holds (read with the history fix on)
};

// The history fix (blurParams.y = S > 0; NRD's REBLUR runs one while fewer than 3 frames are
// accumulated, RELAX widens its radius as 14 / (1 + N)): a pixel whose history holds n frames
// spaces its taps S / (1 + n) pixels apart, never closer than the blur's own stride, so a
// surface just revealed is reconstructed from a wider footprint and the footprint shrinks as
// its history fills. `frames` counts this frame (1: a history of 0 frames).
TSAO_FN float tsao_blurStride(float frames, TSAO_IN(TsaoConstants) k) {
  float n = max(frames - 1.0f, 0.0f);
  return k.blurParams.y > 0.0f ? max(k.blurParams.z, k.blurParams.y / (1.0f + n)) : k.blurParams.z;
}

// Most a neighbour with a longer history counts over one as young as the centre.
TSAO_CONST float TSAO_HISTORY_FIX_FAVOUR = 4.0f;

// With the history fix on, a tap's weight is scaled by how much longer its history is than the
// centre's (its frames over the centre's, at most TSAO_HISTORY_FIX_FAVOUR): a young pixel leans
// on its converged neighbours, and a converged one takes little from young ones.
TSAO_FN float tsao_historyFixWeight(float tapFrames, float centreFrames) {
  return min(max(tapFrames, 1.0f) / max(centreFrames, 1.0f), TSAO_HISTORY_FIX_FAVOUR);
}

// How strongly the blur acts on a pixel whose history holds `frames` frames: 1 / sqrt(1 +
// frames * scale), at least the floor (k.accumBlur.xy). A running mean of n frames has 1/sqrt(n)
// of one frame's noise, so a blur kept at full strength after convergence only costs detail and
// converged error; NRD's ReBLUR shrinks its radius by the same law. 1 without accumulation.
TSAO_FN float tsao_blurStrength(float frames, TSAO_IN(TsaoConstants) k) {
  float n = tsao_option(k, TSAO_OPT_TEMPORAL) ? max(frames, 0.0f) : 0.0f;
  return max(k.accumBlur.y, inversesqrt(1.0f + n * k.accumBlur.x));
}

TSAO_FN TsaoBlurState tsao_blurBegin(float centreAo, float centreZ, float centreFrames, TSAO_IN(TsaoConstants) k) {
  TsaoBlurState s;
  float wc = 0.3f + tsao_blurGauss(0, k);
  s.key = tsao_blurKey(centreZ);
  s.sum = centreAo * wc;
  s.total = wc;
  s.strength = tsao_blurStrength(centreFrames, k);
  s.stride = tsao_blurStride(centreFrames, k);
  s.frames = centreFrames;
  return s;
}

TSAO_FN float tsao_blurEnd(TsaoBlurState s) { return s.sum / s.total; }

TSAO_END

#endif
