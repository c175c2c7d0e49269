// The per-frame constants both backends feed to the per-pixel math. Written once here; the
// CPU derives them in src/core/frame_constants.cpp and the Vulkan backend uploads the same bytes.
// Layout: only vec4/ivec4/mat4 members, so std140 and C++ agree without padding rules.
#ifndef TSAO_SHARED_CONSTANTS_H
#define TSAO_SHARED_CONSTANTS_H

#include "prelude.h"

TSAO_BEGIN

// Bits of TsaoConstants.options.x (feature switches).
TSAO_CONST int TSAO_OPT_PIXEL_SPIN = 1;                // per-pixel spiral rotation (SAO hash)
TSAO_CONST int TSAO_OPT_RADIUS_DITHER = 2;             // 4x4 Bayer offset of each tap's radius
TSAO_CONST int TSAO_OPT_MOVING_OR = 4;                 // depth mips OR the moving bits of 4 children
TSAO_CONST int TSAO_OPT_DEPTH_TERM = 8;                // disocclusion term enabled
TSAO_CONST int TSAO_OPT_VELOCITY_TERM = 16;            // velocity term enabled
TSAO_CONST int TSAO_OPT_SAMPLES_TERM = 32;             // dangerous-samples term enabled
TSAO_CONST int TSAO_OPT_SAMPLES_MAX = 64;              // smoothing keeps max(smoothed, current), not min
TSAO_CONST int TSAO_OPT_COMBINE_PRINTED = 128;         // the article's combination, not the normalized
TSAO_CONST int TSAO_OPT_DEPTH_RATIO_PRINTED = 256;     // prev/current as printed, not min/max
TSAO_CONST int TSAO_OPT_USE_HISTORY = 512;             // history is valid this frame (no reset)
TSAO_CONST int TSAO_OPT_NORMALS_INPUT = 1024;          // normals come from the input image
TSAO_CONST int TSAO_OPT_LINEAR = 2048;                 // accumulate 1 - obscurance unclamped; clamp at output
TSAO_CONST int TSAO_OPT_MASK_INPUT = 4096;             // the moving bit comes from the input mask
TSAO_CONST int TSAO_OPT_TEMPORAL = 8192;               // temporal accumulation enabled
TSAO_CONST int TSAO_OPT_GTAO = 16384;                  // the GTAO estimator instead of SAO's
TSAO_CONST int TSAO_OPT_MOVING_IN_RANGE = 32768;       // count only moving taps within the radius
TSAO_CONST int TSAO_OPT_SAMPLES_DISOCCLUSION = 65536;  // the stored samples term is weighted by the disocclusion term
TSAO_CONST int TSAO_OPT_CONFIDENCE = 131072;     // history weight capped by the frames it holds (running mean first)
TSAO_CONST int TSAO_OPT_CUBIC_HISTORY = 262144;  // Catmull-Rom history fetch, not bilinear
TSAO_CONST int TSAO_OPT_ACCUMULATE = 524288;     // the accumulating filter, not the article's similarity
TSAO_CONST int TSAO_OPT_BITMASK = 1048576;       // with TSAO_OPT_GTAO: the visibility bitmask's sectors
TSAO_CONST int TSAO_OPT_BENT_NORMALS = 2097152;  // with TSAO_OPT_GTAO: the bent normal too (bent.h)
TSAO_CONST int TSAO_OPT_LAYER_INPUT = 4194304;   // a second depth layer is given (this frame)
TSAO_CONST int TSAO_OPT_LAYER_TAPS = 8388608;    // each tap also reads the second layer's point
TSAO_CONST int TSAO_OPT_LAYER_THICKNESS = 16777216;  // bitmask: each sample's thickness from the
                                                     // second layer behind it
TSAO_CONST int TSAO_OPT_YOUNG_TAPS = 33554432;  // more evaluations in tiles whose history is short
                                                // (ao_taps.h, tsao_youngEvaluations)

// Camera-space depths at or beyond this are background ("sky"): no AO, no taps.
TSAO_CONST float TSAO_MAX_Z = 100000.0f;
// Mip levels of the depth chain beyond level 0 the taps may read (SAO: 5).
TSAO_CONST int TSAO_MAX_MIP_LEVELS = 8;
// SAO: a tap whose screen radius is below 2^TSAO_LOG_MAX_OFFSET pixels reads level 0.
TSAO_CONST int TSAO_LOG_MAX_OFFSET = 3;
// SAO's normalized-depth blur key: depth divided by this far distance (metres), 300 in SAO.
TSAO_CONST float TSAO_BLUR_KEY_FAR = 300.0f;
// Largest blur radius, in taps, that TsaoConstants.blurGauss holds.
TSAO_CONST int TSAO_MAX_BLUR_RADIUS = 8;

struct TsaoConstants {
  // View-space position of a pixel at camera distance z (z > 0, view looks down -Z):
  // x = z * (px * projInfo.x + projInfo.z), y = z * (py * projInfo.y + projInfo.w),
  // where (px, py) is the pixel's position in pixels (centre of pixel (0,0) is (0.5, 0.5)).
  vec4 projInfo;
  // Hardware depth d to camera distance: z = cszInfo.x / (cszInfo.y * d + cszInfo.z).
  // cszInfo.w: the hardware depth of the far plane / cleared background.
  vec4 cszInfo;
  // x: radius (m), y: radius^2, z: bias (m), w: intensity / radius^6 * 5 (SAO normalization)
  vec4 aoParams;
  // x: projScale (pixels of a 1 m object at 1 m), y: tap count, z: spiral turns,
  // w: per-frame rotation (radians, base-3 Halton)
  vec4 aoPattern;
  // xy: (cos, sin) of the spiral's angle step turns * 2pi / taps; z: the evaluations a young
  // tile adds (TSAO_OPT_YOUNG_TAPS), w: the history length below which a pixel is young (frames)
  vec4 aoStep;
  // x: DEPTH_MIN_SIMILARITY, y: VELOCITY_SCALAR (per pixel/frame),
  // z: LOW_VELOCITY_SIMILARITY, w: HIGH_VELOCITY_SIMILARITY
  vec4 temporalParams;
  // x: MOVING_SAMPLES_SCALAR, y: MOVING_SAMPLES_MIN_SIMILARITY, z: samples smoothing (0.9),
  // w: moving-from-motion threshold (pixels), used when no moving mask is given
  vec4 samplesParams;
  // x: blur sharpness, y: the history fix's stride at a history of 0 frames (pixels; 0: off;
  // blur.h, tsao_blurStride), z: blur stride (pixels), w: blur radius (taps)
  vec4 blurParams;
  // Normalized Gaussian weight of the blur tap r taps from the centre, r = 0..8, at
  // blurGauss[r / 4][r % 4] (derived on the CPU from the blur sigma).
  vec4 blurGauss[3];
  // x: width, y: height, z: mip levels in the chain (level 0 included), w: unused
  ivec4 size;
  // x: TSAO_OPT_* bits; y: the half-resolution downsample's choice (TSAO_DOWNSAMPLE_*,
  // resolution.h); zw: at half resolution the full frame's size, else 0
  ivec4 options;
  // Where each CSZ level sits in the Vulkan backend's one-image atlas: level 2i at
  // mipOrigin[i].xy, level 2i+1 at mipOrigin[i].zw (level 0 at the origin, the others in a
  // column to its right). One image, so a per-pixel level never selects a resource.
  ivec4 mipOrigin[4];
  // GTAO (gtao.h): x, y the falloff weight's slope and offset per unit distance, z the power
  // on visibility, w the shortest step (pixels).
  vec4 gtaoParams;
  // GTAO: x slices per pixel per frame, y steps on each side of a slice.
  ivec4 gtaoCounts;
  // The visibility bitmask (gtao.h): x the occluders' thickness (m), y the thickness added per
  // metre of the pixel's distance; zw unused.
  vec4 bitmaskParams;
  // The sample sequence (noise.h): x its kind (TSAO_SEQ_*), y this frame's blue-noise slice,
  // z this frame's Hilbert-curve offset.
  ivec4 sequence;
  // This frame's phases as 2^32 fractions (uint bits): x the IGN phase, y and z the R2 offsets.
  ivec4 sequenceOffsets;
  // The accumulating filter (temporal.h): x most frames held, y clamp sigma (0: none),
  // z footprint tolerance (share of the distance), w anti-lag.
  vec4 accumParams;
  // x the blur's history scale (0: full strength), y its least strength, z the clamp window's
  // radius (pixels), w the view-change scale (per degree a frame; 0: off).
  vec4 accumBlur;
  // The previous camera's position in this frame's view space (xyz), w unused.
  vec4 prevEye;
  // The guard band (tsao.h, OutputRect): texels of the CSZ chain beyond the pipeline's frame on
  // its left, top, right and bottom (x, y, z, w; all 0 without a band). The chain covers the
  // inputs, the frame (`size`) only the output: the frame's pixel p is the chain's texel
  // p + (x, y), and taps may read the whole chain (depth.h, tsao_chainTexel).
  ivec4 band;
  // At half resolution, the band of the caller's full-resolution inputs around the output (the
  // half chain's band above is its half, rounded up); 0 at full resolution.
  ivec4 inputBand;
  // xy: what the passes multiply the motion they read by, to take it from the inputs' UV to the
  // frame's: the inputs' size over the output's at full resolution, 1 at half resolution (whose
  // downsample converts it); zw: that factor for the downsample. 1 without a band.
  vec4 motionScale;
  // Current view space to previous view space (camera motion only).
  mat4 viewToPrevView;
  // Current view space to previous clip space: reprojection by camera motion only.
  mat4 viewToPrevClip;
};

// The values that choose code, read through these accessors and never as fields. The Vulkan
// backend compiles a pipeline for a given set of them as specialization constants
// (shaders/vk/frame.glsl defines TSAO_SPECIALIZED and declares them), so that every driver
// folds the branches and loop bounds they choose; a pipeline built without them
// (TSAO_FOLDED false) reads the buffer, as the CPU always does. The bits of options.x that
// can change from frame to frame under the same settings (a reset, the optional inputs) are
// always read from the buffer.
TSAO_CONST int TSAO_OPT_PER_FRAME =
    TSAO_OPT_USE_HISTORY | TSAO_OPT_NORMALS_INPUT | TSAO_OPT_MASK_INPUT | TSAO_OPT_LAYER_INPUT;
#ifndef TSAO_SPECIALIZED
TSAO_CONST bool TSAO_FOLDED = false;
TSAO_CONST int TSAO_FOLDED_OPTIONS = 0;
TSAO_CONST int TSAO_FOLDED_TAPS = 0;
TSAO_CONST int TSAO_FOLDED_SEQUENCE = 0;
TSAO_CONST int TSAO_FOLDED_GTAO_SLICES = 0;
TSAO_CONST int TSAO_FOLDED_GTAO_STEPS = 0;
TSAO_CONST int TSAO_FOLDED_CLAMP_RADIUS = 0;
#endif

// TSAO_OPT_* bits.
TSAO_FN int tsao_options(TSAO_IN(TsaoConstants) k) {
  return TSAO_FOLDED ? (TSAO_FOLDED_OPTIONS | (k.options.x & TSAO_OPT_PER_FRAME)) : k.options.x;
}
// Whether option `flag` (one TSAO_OPT_* bit) is on: what every test of an option calls. In a
// folded pipeline a bit that is not per frame is a constant, written so that the compiler sees
// it as one: Mesa's NIR does not fold (folded | (x & perFrame)) & flag, and a layer branch left
// in SAO's taps that way made lavapipe's AO pass 1.45x slower (docs/log/PERFORMANCE.md, 2026-12-24).
TSAO_FN bool tsao_option(TSAO_IN(TsaoConstants) k, int flag) {
  return (TSAO_FOLDED && (flag & TSAO_OPT_PER_FRAME) == 0) ? tsao_hasFlag(TSAO_FOLDED_OPTIONS, flag)
                                                           : tsao_hasFlag(tsao_options(k), flag);
}
// SAO's taps per pixel (aoPattern.y).
TSAO_FN float tsao_tapCount(TSAO_IN(TsaoConstants) k) { return TSAO_FOLDED ? float(TSAO_FOLDED_TAPS) : k.aoPattern.y; }
// The sample sequence's kind (sequence.x, TSAO_SEQ_*).
TSAO_FN int tsao_sequenceKind(TSAO_IN(TsaoConstants) k) { return TSAO_FOLDED ? TSAO_FOLDED_SEQUENCE : k.sequence.x; }
// GTAO's slices per pixel and steps on each side of a slice (gtaoCounts.xy).
TSAO_FN int tsao_gtaoSlices(TSAO_IN(TsaoConstants) k) { return TSAO_FOLDED ? TSAO_FOLDED_GTAO_SLICES : k.gtaoCounts.x; }
TSAO_FN int tsao_gtaoSteps(TSAO_IN(TsaoConstants) k) { return TSAO_FOLDED ? TSAO_FOLDED_GTAO_STEPS : k.gtaoCounts.y; }
// The accumulating filter's clamp window radius in pixels (accumBlur.z).
TSAO_FN int tsao_clampRadius(TSAO_IN(TsaoConstants) k) {
  return TSAO_FOLDED ? TSAO_FOLDED_CLAMP_RADIUS : int(k.accumBlur.z);
}

TSAO_END

#endif
