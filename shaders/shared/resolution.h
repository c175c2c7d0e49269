// Half resolution (Settings::resolution = half): the depth-aware downsample that feeds the
// pipeline a ceil(w/2) x ceil(h/2) frame, and the joint bilateral upsample of its AO to the
// caller's output. docs/ALGORITHM.md, "6. Half resolution", says why each rule is what it is.
//
// The half-resolution frame covers 2 * ceil(w/2) full-resolution pixels across (one more than the
// frame when w is odd), so that half texel i is the 2x2 block of full pixels 2i and 2i + 1 and
// its centre lies exactly between them. The block's second column (or row) past an odd edge
// repeats the last one. The projection the half frame runs with is scaled to match
// (src/core/frame_constants.cpp, halfResolutionCamera), so positions reconstructed at half
// resolution are the full-resolution ones: there is no shifted half pixel at any size.
#ifndef TSAO_SHARED_RESOLUTION_H
#define TSAO_SHARED_RESOLUTION_H

#include "depth.h"

TSAO_BEGIN

// Relative camera-distance difference at which a half texel's upsample weight halves: 2%, the
// order of the depth step between neighbours on a surface seen at a grazing angle. 0.005, 0.05
// and plain bilinear were measured on the hall, Sponza and the rolling ball: depth weighting
// lowers the disocclusion error 4-6%, and the tolerance between 0.005 and 0.05 changes errors
// by under 3% (docs/log/DECISIONS.md, "2026-12-18 (later): half resolution").
TSAO_CONST float TSAO_UPSAMPLE_TOLERANCE = 0.02f;

// TsaoConstants.options.y: the downsample's choice (DownsampleDepth); options.zw: the
// full-resolution frame size (0 at full resolution).
TSAO_CONST int TSAO_DOWNSAMPLE_NEAREST = 0;
TSAO_CONST int TSAO_DOWNSAMPLE_FARTHEST = 1;
TSAO_CONST int TSAO_DOWNSAMPLE_CHECKERBOARD = 2;

TSAO_FN ivec2 tsao_fullSize(TSAO_IN(TsaoConstants) k) { return ivec2(k.options.z, k.options.w); }
// The caller's inputs' size: the full-resolution output's and its guard band (constants.h,
// inputBand).
TSAO_FN ivec2 tsao_inputSize(TSAO_IN(TsaoConstants) k) {
  return ivec2(k.options.z + k.inputBand.x + k.inputBand.z, k.options.w + k.inputBand.y + k.inputBand.w);
}

// The input texel of child c (0: (0,0), 1: (1,0), 2: (0,1), 3: (1,1)) of texel h of the half
// CSZ chain, clamped to the inputs. The blocks are aligned on the output: the half frame's pixel
// (h minus the half band) covers the output's pixels 2 h and 2 h + 1, which sit the input band
// further into the inputs. (Without a band: 2 h and 2 h + 1.)
TSAO_FN ivec2 tsao_blockTexel(ivec2 h, int c, TSAO_IN(TsaoConstants) k) {
  ivec2 p = ivec2(2 * (h.x - k.band.x) + k.inputBand.x + (c & 1), 2 * (h.y - k.band.y) + k.inputBand.y + (c >> 1));
  return clamp(p, ivec2(0), tsao_inputSize(k) - ivec2(1));
}

// Which child of half texel h the downsample keeps, from the children's hardware depths
// d = (d0, d1, d2, d3). Compared as hardware depths, not distances: the comparison is exact, so
// both backends keep the same child. The first child wins a tie.
TSAO_FN int tsao_downsampleChild(vec4 d, ivec2 h, TSAO_IN(TsaoConstants) k) {
  // Nearer is smaller with the far plane at 1 (standard Z), larger with it at 0 (reversed Z).
  float s = k.cszInfo.w > 0.5f ? 1.0f : -1.0f;
  // Farthest: mode 1, or mode 2 on odd blocks. Bits, not comparisons: a compiler turns the
  // comparisons into a switch, which the CPU backend's row loop cannot vectorize.
  int mode = k.options.y;
  int farthest = (mode & 1) | ((mode >> 1) & (h.x + h.y) & 1);
  vec4 key = d * (farthest != 0 ? -s : s);
  int best = 0;
  float bestKey = key.x;
  if (key.y < bestKey) {
    best = 1;
    bestKey = key.y;
  }
  if (key.z < bestKey) {
    best = 2;
    bestKey = key.z;
  }
  if (key.w < bestKey) {
    best = 3;
  }
  return best;
}

// Child c's value of d (as tsao_downsampleChild's d), by its bits: a chain of comparisons
// becomes a switch, which the CPU backend's row loop cannot vectorize.
TSAO_FN float tsao_childValue(vec4 d, int c) {
  float top = (c & 1) != 0 ? d.y : d.x;
  float bottom = (c & 1) != 0 ? d.w : d.z;
  return (c & 2) != 0 ? bottom : top;
}

// The motion of a kept child in half-resolution UV units: the half frame's UV is the full
// frame's divided by 2 * ceil(w/2) / w (which is 1 for even sizes), and the full frame's the
// inputs' times motionScale.zw (1 without a guard band).
TSAO_FN vec2 tsao_halfMotion(vec2 mv, TSAO_IN(TsaoConstants) k) {
  vec2 fullExtent = vec2(float(k.options.z), float(k.options.w));
  vec2 halfExtent = vec2(float(2 * k.size.x), float(2 * k.size.y));
  return vec2(mv.x * k.motionScale.z, mv.y * k.motionScale.w) * (fullExtent / halfExtent);
}

// The upsample's footprint for full-resolution pixel p: the half texel below and left of it
// (base, not clamped) and the bilinear fractions toward the next. Pixel p's centre lies at
// (p + 0.5) / 2 - 0.5 in half texels.
struct TsaoUpsampleTap {
  ivec2 base;
  vec2 f;
};

TSAO_FN TsaoUpsampleTap tsao_upsampleTap(ivec2 p) {
  TsaoUpsampleTap t;
  vec2 h = (vec2(p) + vec2(0.5f)) * 0.5f - vec2(0.5f);
  vec2 b = floor(h);
  t.base = ivec2(b);
  t.f = h - b;
  return t;
}

// Half texel q clamped to the half frame.
TSAO_FN ivec2 tsao_clampToHalfFrame(ivec2 q, TSAO_IN(TsaoConstants) k) {
  return clamp(q, ivec2(0), ivec2(k.size.x - 1, k.size.y - 1));
}

// The half texel of the footprint's corner c (as tsao_blockTexel's children), clamped to the
// half frame.
TSAO_FN ivec2 tsao_upsampleTexel(TsaoUpsampleTap t, int c, TSAO_IN(TsaoConstants) k) {
  return tsao_clampToHalfFrame(t.base + ivec2(c & 1, c >> 1), k);
}

// Joint bilateral upsample: the four half texels' AO `ao` (corners 0..3) weighted bilinearly
// and by how close their camera distances `zHalf` are to this pixel's `zFull` (the weights:
// tsao_upsampleWeights, which the bent normal's upsample shares):
// 1 / (1 + (relative difference / TSAO_UPSAMPLE_TOLERANCE)^2), never 0, so the weights always
// sum to more than 0 and a pixel whose four texels all lie on other surfaces takes the nearest
// in depth. Background pixels get 1, as at full resolution.
TSAO_FN vec4 tsao_upsampleWeights(float zFull, vec4 zHalf, vec2 f) {
  vec4 bilinear = vec4((1.0f - f.x) * (1.0f - f.y), f.x * (1.0f - f.y), (1.0f - f.x) * f.y, f.x * f.y);
  vec4 rel = abs(zHalf - vec4(zFull)) * (1.0f / (TSAO_UPSAMPLE_TOLERANCE * zFull));
  vec4 w = bilinear / (vec4(1.0f) + rel * rel);
  // A bilinear weight of 0 (a pixel exactly on a texel row) must not leave the sum at 0.
  return max(w, vec4(1e-30f));
}

TSAO_FN float tsao_upsampleAo(float zFull, vec4 zHalf, vec4 ao, vec2 f) {
  if (tsao_isBackground(zFull)) {
    return 1.0f;
  }
  vec4 w = tsao_upsampleWeights(zFull, zHalf, f);
  return dot(w, ao) / dot(w, vec4(1.0f));
}

TSAO_END

#endif
