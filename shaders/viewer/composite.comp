#version 450
// tsao view's last pass: the picture on screen from the G-buffer and tsao's output; one of the
// views (shaded, AO, a debug image) and, with a split, configuration B right of the line.
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_GOOGLE_include_directive : require
#include "shared/dispatch.h"
layout(local_size_x = TSAO_GROUP_SIZE, local_size_y = TSAO_GROUP_SIZE) in;

layout(set = 0, binding = 0, rgba8) uniform writeonly image2D picture;
layout(set = 0, binding = 1, r16f) uniform readonly image2D aoA;
layout(set = 0, binding = 2, r16f) uniform readonly image2D aoB;
layout(set = 0, binding = 3) uniform texture2D normals;
layout(set = 0, binding = 4) uniform texture2D depth;
layout(set = 0, binding = 5, rgba16f) uniform readonly image2D terms;   // A's similarity terms
layout(set = 0, binding = 6, rgba16f) uniform readonly image2D rawAo;   // A's raw AO
layout(set = 0, binding = 7, r32f) uniform readonly image2D csz;        // A's CSZ atlas, level 0 at the origin
layout(set = 0, binding = 8) uniform utexture2D mask;
layout(set = 0, binding = 9) uniform texture2D motion;
layout(set = 0, binding = 10, rg16_snorm) uniform readonly image2D bent;  // A's bent normals, octahedral

layout(push_constant) uniform Push {
  int view;     // ViewMode (src/viewer/renderer.h)
  int split;    // first column of B; >= width: no split
  float farDepth;  // hardware depth of the background
  float mipLevels;
  int debugShift;  // A's terms, raw AO and CSZ are at 1 / 2^debugShift of the picture's size
  int band;        // the G-buffer's guard band: picture pixel p is its texel p + band
  int chainBand;   // A's CSZ atlas's band (half resolution: ceil(band / 2))
} pc;

vec3 sky(ivec2 p, ivec2 size) {
  float t = float(p.y) / float(size.y);
  return mix(vec3(0.55, 0.66, 0.80), vec3(0.85, 0.88, 0.92), t);
}

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  ivec2 size = imageSize(picture);
  if (p.x >= size.x || p.y >= size.y) {
    return;
  }
  ivec2 g = p + ivec2(pc.band);  // where this pixel is in the G-buffer
  bool background = texelFetch(depth, g, 0).x == pc.farDepth;
  bool right = p.x >= pc.split;
  ivec2 d = p >> pc.debugShift;  // where this pixel is in A's debug images
  float ao = right ? imageLoad(aoB, p).x : imageLoad(aoA, p).x;
  vec3 n = texelFetch(normals, g, 0).xyz;
  vec3 c;
  if (pc.view == 0) {  // shaded: grey albedo, a sky light that the AO scales, and a sun
    vec3 sun = normalize(vec3(0.3, 0.8, 0.5));
    float lambert = max(dot(n, sun), 0.0);
    c = background ? sky(p, size) : vec3(0.78) * (0.55 * ao + 0.45 * lambert * (0.5 + 0.5 * ao));
  } else if (pc.view == 1) {
    c = vec3(ao);
  } else if (pc.view == 2) {
    c = vec3(imageLoad(rawAo, d).w);
  } else if (pc.view >= 3 && pc.view <= 6) {
    vec4 t = imageLoad(terms, d);
    float v = pc.view == 3 ? t.x : (pc.view == 4 ? t.y : (pc.view == 5 ? t.z : t.w));
    c = vec3(v);
  } else if (pc.view == 7) {  // the moving bit: red where CSZ is negative
    c = imageLoad(csz, d + ivec2(pc.chainBand)).x < 0.0 ? vec3(0.9, 0.15, 0.1) : vec3(0.15);
  } else if (pc.view == 8) {
    c = vec3(imageLoad(rawAo, d).z / max(pc.mipLevels - 1.0, 1.0));
  } else if (pc.view == 9) {
    c = n * 0.5 + 0.5;
  } else if (pc.view == 10) {
    c = vec3(0.5 + 20.0 * texelFetch(motion, g, 0).xy, 0.5);
  } else if (pc.view == 11) {
    c = texelFetch(mask, g, 0).x != 0u ? vec3(1.0) : vec3(0.0);
  } else {  // the bent normal, unfolded (tsao::decodeBentNormal), coloured as the normals are
    vec2 e = imageLoad(bent, p).xy;
    vec3 b = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    float t = max(-b.z, 0.0);
    b.xy += vec2(b.x >= 0.0 ? -t : t, b.y >= 0.0 ? -t : t);
    c = background ? sky(p, size) : normalize(b) * 0.5 + 0.5;
  }
  if (pc.split < size.x && p.x == pc.split) {
    c = vec3(1.0, 0.85, 0.2);
  }
  imageStore(picture, p, vec4(c, 1.0));
}
