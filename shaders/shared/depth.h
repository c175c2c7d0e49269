// Depth math shared by both backends: camera-space Z (CSZ) with the moving bit, the
// rotated-grid mip rule, and view-space position and normal reconstruction.
// Sources: McGuire, Mara, Luebke, "Scalable Ambient Obscurance", HPG 2012 (CSZ, mips);
// the moving bit follows "Temporal Reprojection and SAO" (Bitsquid blog, 2015).
#ifndef TSAO_SHARED_DEPTH_H
#define TSAO_SHARED_DEPTH_H

#include "constants.h"

TSAO_BEGIN

// Camera distance (> 0) of a hardware depth value, capped at TSAO_MAX_Z; the far value
// (cszInfo.w, the cleared background) maps to TSAO_MAX_Z. The constants come from the caller's
// projection matrix, so standard, reversed and infinite-far Z all work.
TSAO_FN float tsao_cameraDistance(float hardwareDepth, vec4 cszInfo) {
  if (hardwareDepth == cszInfo.w) {
    return TSAO_MAX_Z;
  }
  float denom = cszInfo.y * hardwareDepth + cszInfo.z;
  float z = cszInfo.x / denom;
  // denom == 0 is the infinite far plane; a negative z lies beyond it.
  if (!(z > 0.0f) || z > TSAO_MAX_Z) {
    z = TSAO_MAX_Z;
  }
  return z;
}

// The stored CSZ value: the distance, negated when the pixel belongs to a moving object, so
// that every tap reading depth also reads the moving bit.
TSAO_FN float tsao_encodeCsz(float z, bool moving) { return moving ? -z : z; }
TSAO_FN float tsao_cszDistance(float csz) { return abs(csz); }
TSAO_FN bool tsao_cszMoving(float csz) { return csz < 0.0f; }
TSAO_FN bool tsao_isBackground(float z) { return z >= TSAO_MAX_Z; }

// SAO's rotated-grid minification: texel p of level L copies this texel of level L-1.
TSAO_FN ivec2 tsao_mipSourceTexel(ivec2 p) { return ivec2(2 * p.x + (p.y & 1), 2 * p.y + (p.x & 1)); }

// The guard band (constants.h, band). The CSZ chain's level-0 size: the frame's and the band's.
TSAO_FN ivec2 tsao_chainSize(TSAO_IN(TsaoConstants) k) {
  return ivec2(k.size.x + k.band.x + k.band.z, k.size.y + k.band.y + k.band.w);
}
// The chain texel (level 0) of the frame's pixel p; p may lie in the band (negative, or past the
// frame's size).
TSAO_FN ivec2 tsao_chainTexel(ivec2 p, TSAO_IN(TsaoConstants) k) { return ivec2(p.x + k.band.x, p.y + k.band.y); }
// The first and the last pixel, in the frame's coordinates, that the chain holds: where taps are
// clamped. Without a band, the frame's own corners.
TSAO_FN ivec2 tsao_tapLow(TSAO_IN(TsaoConstants) k) { return ivec2(-k.band.x, -k.band.y); }
TSAO_FN ivec2 tsao_tapHigh(TSAO_IN(TsaoConstants) k) { return ivec2(k.size.x + k.band.z - 1, k.size.y + k.band.w - 1); }

// Size of CSZ level `mip` (level 0 is the chain's size: the frame's with the band).
TSAO_FN ivec2 tsao_levelSize(int mip, TSAO_IN(TsaoConstants) k) {
  ivec2 s = tsao_chainSize(k);
  return max(ivec2(1), ivec2(s.x >> mip, s.y >> mip));
}

// Where level `mip` starts in the atlas (constants.h, mipOrigin).
// Constant indices only: a dynamic index into the constants would make GLSL compilers keep a
// private copy of the whole block per invocation (measured: docs/log/PERFORMANCE.md).
TSAO_FN ivec2 tsao_levelOrigin(int mip, TSAO_IN(TsaoConstants) k) {
  ivec4 o = mip < 2 ? k.mipOrigin[0] : (mip < 4 ? k.mipOrigin[1] : (mip < 6 ? k.mipOrigin[2] : k.mipOrigin[3]));
  return (mip & 1) == 0 ? ivec2(o.x, o.y) : ivec2(o.z, o.w);
}

// One texel of level L from its four children at level L-1 (c00 is the child at 2p; c10 at
// 2p + (1,0); ...). `selected` is the child the rotated grid picks. With `orMoving`, the result
// is moving when any child is; otherwise it keeps the selected child's bit.
TSAO_FN float tsao_mipValue(float selected, float c00, float c10, float c01, float c11, bool orMoving) {
  float z = tsao_cszDistance(selected);
  bool moving = tsao_cszMoving(selected);
  if (orMoving) {
    moving = tsao_cszMoving(c00) || tsao_cszMoving(c10) || tsao_cszMoving(c01) || tsao_cszMoving(c11);
  }
  return tsao_encodeCsz(z, moving);
}

// View-space position (right-handed, camera looks down -Z) of a point at screen position
// `pixelPos` (in pixels, pixel centres at +0.5) and camera distance z.
TSAO_FN vec3 tsao_viewPosition(vec2 pixelPos, float z, TSAO_IN(vec4) projInfo) {
  return vec3(z * (pixelPos.x * projInfo.x + projInfo.z), z * (pixelPos.y * projInfo.y + projInfo.w), -z);
}

// Normal from the centre position and its four neighbours: on each axis the smaller of the two
// one-sided differences, so that a depth edge does not bend the normal. Faces the camera.
// The right/down difference must be 0.1% smaller to win: where the two are equal in exact
// arithmetic (a pixel on a symmetric crease), rounding would otherwise pick either side, and
// CPU and GPU round differently. At the image border the inner side is used, so that no
// pixel gets the degenerate fallback normal (whose AO depends on rounding).
// atLeft..atBottom: the pixel is on that image border, so that neighbour is the pixel itself.
TSAO_FN vec3 tsao_reconstructNormal(vec3 c, vec3 left, vec3 right, vec3 up, vec3 down, bool atLeft, bool atRight,
                                    bool atTop, bool atBottom) {
  vec3 dl = c - left;
  vec3 dr = right - c;
  vec3 du = c - up;
  vec3 dd = down - c;
  // Component-wise selects (no whole-vector select or early return), so that CPU row loops
  // vectorize; the same values as choosing whole vectors.
  // At an image border one neighbour is the pixel itself (a zero difference): use the other.
  bool useRight = atLeft || (!atRight && abs(dr.z) < 0.999f * abs(dl.z));
  bool useDown = atTop || (!atBottom && abs(dd.z) < 0.999f * abs(du.z));
  vec3 dx = vec3(useRight ? dr.x : dl.x, useRight ? dr.y : dl.y, useRight ? dr.z : dl.z);
  vec3 dy = vec3(useDown ? dd.x : du.x, useDown ? dd.y : du.y, useDown ? dd.z : du.z);
  vec3 n = cross(dy, dx);
  float len = length(n);
  bool degenerate = !(len > 0.0f);
  float inv = degenerate ? 0.0f : 1.0f / len;
  n = vec3(degenerate ? 0.0f : n.x * inv, degenerate ? 0.0f : n.y * inv, degenerate ? 1.0f : n.z * inv);
  float facing = dot(n, c) > 0.0f ? -1.0f : 1.0f;
  return vec3(n.x * facing, n.y * facing, n.z * facing);
}

// Camera-only motion vector (UV units, uv_prev = uv + mv) of a static point at view position c.
TSAO_FN vec2 tsao_cameraMotion(vec3 c, vec2 uv, mat4 viewToPrevClip) {
  vec4 clip = viewToPrevClip * vec4(c.x, c.y, c.z, 1.0f);
  vec2 ndc = vec2(clip.x / clip.w, clip.y / clip.w);
  vec2 prevUv = vec2(ndc.x * 0.5f + 0.5f, ndc.y * 0.5f + 0.5f);
  return prevUv - uv;
}

// Fallback moving bit, when the engine gives no mask: the pixel's motion differs from what the
// camera's motion alone explains by more than samplesParams.w pixels.
TSAO_FN bool tsao_movingFromMotion(vec3 c, vec2 uv, vec2 mv, vec2 size, TSAO_IN(TsaoConstants) k) {
  vec2 diff = (mv - tsao_cameraMotion(c, uv, k.viewToPrevClip)) * size;
  return length(diff) > k.samplesParams.w;
}

// The stored CSZ of a pixel from its inputs: hardware depth, the engine's moving mask (when
// TSAO_OPT_MASK_INPUT is set) or else the motion vector.
TSAO_FN float tsao_cszFromInputs(ivec2 pixel, float hardwareDepth, bool maskMoving, vec2 mv, TSAO_IN(TsaoConstants) k) {
  float z = tsao_cameraDistance(hardwareDepth, k.cszInfo);
  bool moving = false;
  if (tsao_option(k, TSAO_OPT_MASK_INPUT)) {
    moving = maskMoving;
  } else if (!tsao_isBackground(z)) {
    vec2 size = vec2(float(k.size.x), float(k.size.y));
    vec2 px = vec2(float(pixel.x) + 0.5f, float(pixel.y) + 0.5f);
    moving = tsao_movingFromMotion(tsao_viewPosition(px, z, k.projInfo), px / size, mv, size, k);
  }
  return tsao_encodeCsz(z, moving);
}

// Pixel position (pixels, centres at +0.5) in the previous frame of the pixel at `pixel`.
TSAO_FN vec2 tsao_previousPixelPos(ivec2 pixel, vec2 mv, vec2 size) {
  vec2 uv = (vec2(float(pixel.x), float(pixel.y)) + vec2(0.5f)) / size;
  return (uv + mv) * size;
}

TSAO_END

#endif
