// Bent normals (Settings::bentNormals; docs/ALGORITHM.md, "3d. Bent normals"): what needs no
// image. The estimate itself is the slices' moment (gtao.h); the temporal step and the output
// that read images are in bent_taps.h.
#ifndef TSAO_SHARED_BENT_H
#define TSAO_SHARED_BENT_H

#include "resolution.h"

TSAO_BEGIN

// The bent moment's spatial window: (2 r + 1)^2 pixels (bent_taps.h, tsao_bentSpatial); r = 1
// measured against r = 0, 2 and 3 on the corner (docs/log/DECISIONS.md, "bent normals").
#ifndef TSAO_BENT_RADIUS
#define TSAO_BENT_RADIUS 1
#endif

// The bent normal a moment stands for: its direction; a moment of (almost) no length, which
// only a background pixel has, stands for the direction toward the camera.
TSAO_FN vec3 tsao_bentDirection(vec3 m) {
  float len2 = dot(m, m);
  return len2 > 1e-12f ? m * (1.0f / sqrt(len2)) : vec3(0.0f, 0.0f, 1.0f);
}

// Octahedral encoding of a unit vector into [-1, 1]^2 (what the Vulkan output's RG16_SNORM
// holds): project onto the octahedron |x| + |y| + |z| = 1, fold the lower half (z < 0) over
// the diagonals. tsao::decodeBentNormal (tsao.h) is its inverse for callers.
TSAO_FN vec2 tsao_octahedralEncode(vec3 n) {
  float l1 = abs(n.x) + abs(n.y) + abs(n.z);
  vec2 p = vec2(n.x, n.y) * (1.0f / max(l1, 1e-20f));
  if (n.z < 0.0f) {
    float sx = p.x >= 0.0f ? 1.0f : -1.0f;
    float sy = p.y >= 0.0f ? 1.0f : -1.0f;
    p = vec2((1.0f - abs(p.y)) * sx, (1.0f - abs(p.x)) * sy);
  }
  return p;
}

TSAO_FN vec3 tsao_octahedralDecode(vec2 e) {
  vec3 n = vec3(e.x, e.y, 1.0f - abs(e.x) - abs(e.y));
  float t = max(-n.z, 0.0f);
  n.x += n.x >= 0.0f ? -t : t;
  n.y += n.y >= 0.0f ? -t : t;
  return normalize(n);
}

// The history's moment, stored in the previous frame's view space, in this frame's: the
// inverse (transposed) rotation of viewToPrevView, which maps this frame's view to the last's.
TSAO_FN vec3 tsao_bentToCurrentView(vec3 h, TSAO_IN(TsaoConstants) k) {
  return vec3(k.viewToPrevView[0].x * h.x + k.viewToPrevView[0].y * h.y + k.viewToPrevView[0].z * h.z,
              k.viewToPrevView[1].x * h.x + k.viewToPrevView[1].y * h.y + k.viewToPrevView[1].z * h.z,
              k.viewToPrevView[2].x * h.x + k.viewToPrevView[2].y * h.y + k.viewToPrevView[2].z * h.z);
}

// At half resolution, the output pixel's moment from the four half texels around it
// (tsao_upsampleTap's corners 0..3: moments m0..m3, camera distances zHalf), weighted as the
// AO's upsample weighs them; its direction. Background (zFull): (0, 0, 1).
TSAO_FN vec3 tsao_bentUpsample(float zFull, vec4 zHalf, vec3 m0, vec3 m1, vec3 m2, vec3 m3, vec2 f) {
  vec4 w = tsao_upsampleWeights(zFull, zHalf, f);
  vec3 m = m0 * w.x + m1 * w.y + m2 * w.z + m3 * w.w;
  return tsao_isBackground(zFull) ? vec3(0.0f, 0.0f, 1.0f) : tsao_bentDirection(m);
}

TSAO_END

#endif
