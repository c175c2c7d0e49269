// The spiral tap loop. Included where its accessors are in scope (see ao.h): after them in a
// GLSL entry point, inside the kernel struct in C++. No include guard: each kernel includes it
// once. Requires ao.h included at file scope first.

// Visibility at a pixel whose view position is c and normal n, from taps of `pattern`.
// ssRadius is the effect radius projected to pixels at this depth.
TSAO_FN TsaoAoResult tsao_ambientObscurance(ivec2 pixel, vec3 c, vec3 n, float ssRadius, TSAO_IN(TsaoTapPattern) pattern,
                                            TSAO_IN(TsaoConstants) k) {
  TsaoAoResult r;
  float sum = 0.0f;
  float moving = 0.0f;
  float mipSum = 0.0f;
  int mipLevels = k.size.z;
  // Incremental rotation: one cos/sin per pixel, then a complex multiply per tap.
  vec2 dir = vec2(cos(pattern.startAngle), sin(pattern.startAngle));
  vec2 step = pattern.stepRotation;
  float invCount = 1.0f / float(pattern.count);
  for (int i = 0; i < pattern.count; ++i) {
    float ssR = (float(i) + pattern.radiusOffset) * invCount * ssRadius;
    int mip = tsao_tapMip(ssR, mipLevels);
    ivec2 tap = pixel + ivec2(floor(dir.x * ssR + 0.5f), floor(dir.y * ssR + 0.5f));
    tap = clamp(tap, ivec2(0), ivec2(k.size.x - 1, k.size.y - 1));
    ivec2 mipSize = tsao_mipSize(mip);
    ivec2 texel = min(ivec2(tap.x >> mip, tap.y >> mip), mipSize - ivec2(1));
    float csz = tsao_loadCsz(texel, mip);
    vec3 q = tsao_viewPosition(vec2(float(tap.x) + 0.5f, float(tap.y) + 0.5f), tsao_cszDistance(csz), k.projInfo);
    sum += tsao_tapContribution(c, n, q, k.aoParams.y, k.aoParams.z);
    moving += tsao_cszMoving(csz) ? 1.0f : 0.0f;
    mipSum += float(mip);
    dir = vec2(dir.x * step.x - dir.y * step.y, dir.x * step.y + dir.y * step.x);
  }
  r.linear = 1.0f - sum * k.aoParams.w * invCount;
  r.ao = max(0.0f, r.linear);
  r.movingTaps = moving;
  r.meanMip = mipSum * invCount;
  r.taps = float(pattern.count);
  return r;
}
