// Sample sequences through time: what rotates the spiral and offsets its radii from pixel to
// pixel and from frame to frame (setting sampleSequence, docs/log/DECISIONS.md). Every candidate
// is computed in 32-bit integers, so the CPU and the GPU draw exactly the same value; the
// per-frame parts are derived on the CPU (src/core/frame_constants.cpp).
//
//   halton-bayer  the article's: base-3 Halton rotation per frame, SAO's per-pixel spin, 4x4
//                 Bayer radius offset (ao.h)
//   ign           interleaved gradient noise (Jimenez, "Next Generation Post Processing in Call
//                 of Duty: Advanced Warfare", 2014), moved 5.588238 pixels a frame along the
//                 diagonal (Jimenez et al. 2016)
//   r2-blue       the additive R2 sequence (Roberts, "The Unreasonable Effectiveness of
//                 Quasirandom Sequences", 2018) frame to frame, over a per-pixel 2D blue-noise
//                 offset (slice 0 of the table below)
//   stbn          scalar spatiotemporal blue noise (Wolfe, Morrical, Ramamoorthi, EGSR 2022),
//                 a 32x32x16 table that tsao generates at build time (tools/make_blue_noise.cpp)
//   hilbert-r2    R2 along a 64x64 Hilbert curve, 288 curve steps a frame (XeGTAO's noise)
//
// The blue-noise table is read through one function, declared here and defined by each side:
//   uint tsao_blueNoiseByte(int index)   -- byte `index` of the 32 * 32 * 16 table
// in C++ from the table compiled into libtsao (src/core/blue_noise.cpp), in GLSL from the
// constants buffer that follows TsaoConstants (shaders/vk/frame.glsl).
#ifndef TSAO_SHARED_NOISE_H
#define TSAO_SHARED_NOISE_H

#include "constants.h"

TSAO_BEGIN

TSAO_CONST int TSAO_SEQ_HALTON_BAYER = 0;
TSAO_CONST int TSAO_SEQ_IGN = 1;
TSAO_CONST int TSAO_SEQ_R2_BLUE = 2;
TSAO_CONST int TSAO_SEQ_STBN = 3;
TSAO_CONST int TSAO_SEQ_HILBERT_R2 = 4;

TSAO_CONST int TSAO_BLUE_NOISE_SIZE = 32;    // texels a side of each slice
TSAO_CONST int TSAO_BLUE_NOISE_SLICES = 16;  // frames before it repeats

#ifdef __cplusplus
extern const unsigned char tsao_blueNoiseTable[TSAO_BLUE_NOISE_SIZE * TSAO_BLUE_NOISE_SIZE * TSAO_BLUE_NOISE_SLICES];
TSAO_FN uint tsao_blueNoiseByte(int index) { return tsao_blueNoiseTable[index]; }
#else
uint tsao_blueNoiseByte(int index);
#endif

// Fixed-point constants: round(x * 2^32).
TSAO_CONST uint TSAO_IGN_X = 288237660u;       // 0.06711056
TSAO_CONST uint TSAO_IGN_Y = 25070368u;        // 0.00583715
TSAO_CONST uint TSAO_IGN_SCALE_FRAC = 4221604530u;  // 0.9829189 (of 52.9829189)
TSAO_CONST uint TSAO_R2_A = 3242174889u;       // 0.7548776662 = 1 / plastic number
TSAO_CONST uint TSAO_R2_B = 2447445414u;       // 0.5698402910 = its square

// The high 32 bits of a 32 x 32-bit product.
#ifdef __cplusplus
TSAO_FN uint tsao_mulHi(uint a, uint b) {
  return static_cast<uint>((static_cast<unsigned long long>(a) * b) >> 32);
}
#else
uint tsao_mulHi(uint a, uint b) {
  uint hi;
  uint lo;
  umulExtended(a, b, hi, lo);
  return hi;
}
#endif

// A 32-bit fraction (of 2^32) as a float in [0, 1): its top 24 bits, exactly.
TSAO_FN float tsao_unitFromBits(uint bits) { return float(bits >> 8u) * (1.0f / 16777216.0f); }

// Interleaved gradient noise fract(52.9829189 * fract(0.06711056 x + 0.00583715 y)), with the
// inner fraction `phase` (of 2^32) already offset for the frame: in fixed point,
// fract(52.9829189 f) = 52 f + 0.9829189 f (mod 1).
TSAO_FN uint tsao_ignBits(ivec2 p, uint phase) {
  uint f = uint(p.x) * TSAO_IGN_X + uint(p.y) * TSAO_IGN_Y + phase;
  return f * 52u + tsao_mulHi(f, TSAO_IGN_SCALE_FRAC);
}

// The index of (x, y) along the Hilbert curve that fills a 64 x 64 square.
TSAO_FN uint tsao_hilbertIndex(ivec2 p) {
  uint x = uint(p.x) & 63u;
  uint y = uint(p.y) & 63u;
  uint d = 0u;
  for (uint s = 32u; s > 0u; s >>= 1u) {
    uint rx = (x & s) > 0u ? 1u : 0u;
    uint ry = (y & s) > 0u ? 1u : 0u;
    d += s * s * ((3u * rx) ^ ry);
    if (ry == 0u) {  // rotate the quadrant (the curve's xy-to-index, as on Wikipedia)
      if (rx == 1u) {
        x = 63u - x;
        y = 63u - y;
      }
      uint t = x;
      x = y;
      y = t;
    }
  }
  return d;
}

// The blue-noise table's value at (x, y) of slice t (all wrapped), as a 32-bit fraction.
TSAO_FN uint tsao_blueNoiseBits(ivec2 p, int t) {
  int x = p.x & (TSAO_BLUE_NOISE_SIZE - 1);
  int y = p.y & (TSAO_BLUE_NOISE_SIZE - 1);
  int z = t & (TSAO_BLUE_NOISE_SLICES - 1);
  uint v = tsao_blueNoiseByte((z * TSAO_BLUE_NOISE_SIZE + y) * TSAO_BLUE_NOISE_SIZE + x);
  return (v << 24u) | 0x800000u;  // the middle of the byte's interval
}

// Two numbers in [0, 1) for a pixel this frame: x turns the spiral (a full turn), y offsets
// its radii. k.sequence: x the kind, y the blue-noise slice, z the Hilbert curve offset;
// k.sequenceOffsets: x the IGN phase, y and z the R2 offsets of this frame (2^32 fractions).
TSAO_FN vec2 tsao_sequenceSample(ivec2 p, TSAO_IN(TsaoConstants) k) {
  int kind = tsao_sequenceKind(k);
  uint a = 0u;
  uint b = 0u;
  if (kind == TSAO_SEQ_IGN) {
    // Rotation and radius from two gradients: the second on swapped axes, half a field away.
    a = tsao_ignBits(p, uint(k.sequenceOffsets.x));
    b = tsao_ignBits(ivec2(p.y, p.x), uint(k.sequenceOffsets.x) + 0x80000000u);
  } else if (kind == TSAO_SEQ_R2_BLUE) {
    a = tsao_blueNoiseBits(p, 0) + uint(k.sequenceOffsets.y);
    b = tsao_blueNoiseBits(p + ivec2(TSAO_BLUE_NOISE_SIZE / 2), 0) + uint(k.sequenceOffsets.z);
  } else if (kind == TSAO_SEQ_STBN) {
    a = tsao_blueNoiseBits(p, k.sequence.y);
    b = tsao_blueNoiseBits(p + ivec2(TSAO_BLUE_NOISE_SIZE / 2), k.sequence.y + TSAO_BLUE_NOISE_SLICES / 2);
  } else {
    uint i = tsao_hilbertIndex(p) + uint(k.sequence.z);
    a = 0x80000000u + i * TSAO_R2_A;
    b = 0x80000000u + i * TSAO_R2_B;
  }
  return vec2(tsao_unitFromBits(a), tsao_unitFromBits(b));
}

TSAO_END

#endif
