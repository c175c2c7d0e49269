// The bent normal's temporal step (bent.h; docs/ALGORITHM.md, "3d. Bent normals"). Included
// after temporal_taps.h, where its accessors are in scope (see ao.h for the pattern); requires
// bent.h at file scope, and besides temporal_taps.h's accessors:
//   vec3 tsao_loadCurrentBent(ivec2 p)  -- this frame's moment (TsaoAoResult.bent)
//   vec3 tsao_loadHistoryBent(ivec2 p)  -- the previous frame's filtered moment (its view space)
//   ivec2 tsao_bentWindowTexel(ivec2 q, ivec2 last) -- q clamped to [0, last] (where the CPU's
//     row knows q inside, q itself)
// This frame's moment at p, averaged over the (2 TSAO_BENT_RADIUS + 1)^2 pixels around it that
// are the same surface (within the footprint rule's tolerance, widened by the depth slope per
// pixel of offset): one pixel's moment holds one slice (or two), whose angle the pixel hash
// turns at random, so only a neighbourhood's mean covers the half turn of slice angles that an
// open plane's moment needs to point along its normal. The mean, so that it blends with the history's.
TSAO_FN vec3 tsao_bentSpatial(ivec2 p, float z, TSAO_IN(TsaoConstants) k) {
  ivec2 last = ivec2(k.size.x - 1, k.size.y - 1);
  float base = k.accumParams.z * z;
  float slope = tsao_depthSlope(p, z, k);
  vec3 sum = vec3(0.0f);
  float count = 0.0f;
  TSAO_UNROLL
  for (int dy = -TSAO_BENT_RADIUS; dy <= TSAO_BENT_RADIUS; ++dy) {
    TSAO_UNROLL
    for (int dx = -TSAO_BENT_RADIUS; dx <= TSAO_BENT_RADIUS; ++dx) {
      ivec2 q = tsao_bentWindowTexel(p + ivec2(dx, dy), last);
      float tolerance = base + slope * float(max(abs(dx), abs(dy)));
      float same = abs(tsao_loadCurrentZ(q) - z) <= tolerance ? 1.0f : 0.0f;
      sum += tsao_loadCurrentBent(q) * same;  // this frame's moments are finite
      count += same;
    }
  }
  return sum * (1.0f / max(count, 1.0f));
}

// The moment's temporal step at p, given the history weight `similarity` the AO's step chose
// there (TsaoTemporalTerms.similarity: 0 on a reset, off screen, with temporal off and on
// background). The history is fetched bilinearly at the reprojected position from the texels
// that are the same surface (the accumulating filter's footprint rule, for either filter: a
// direction mixed across an edge points nowhere), turned into this frame's view, and blended
// with the AO's weight, so the two histories hold the same frames.
TSAO_FN vec3 tsao_bentTemporalAtPixel(ivec2 p, float similarity, TSAO_IN(TsaoConstants) k) {
  float z = tsao_loadCurrentZ(p);
  vec3 cur = tsao_bentSpatial(p, z, k);
  vec2 size = vec2(float(k.size.x), float(k.size.y));
  vec2 prevPos = tsao_previousPixelPos(p, tsao_loadMotion(p), size);
  vec3 c = tsao_viewPosition(vec2(float(p.x) + 0.5f, float(p.y) + 0.5f), z, k.projInfo);
  float expectedZ = -(k.viewToPrevView[0].z * c.x + k.viewToPrevView[1].z * c.y + k.viewToPrevView[2].z * c.z +
                      k.viewToPrevView[3].z);
  float tolerance = k.accumParams.z * expectedZ + tsao_depthSlope(p, z, k);
  TsaoBilinear b = tsao_bilinearAt(prevPos, k);
  ivec2 q1 = ivec2(b.p1.x, b.p0.y);
  ivec2 q2 = ivec2(b.p0.x, b.p1.y);
  float w0 = (1.0f - b.t.x) * (1.0f - b.t.y) * (abs(tsao_loadPrevZ(b.p0) - expectedZ) <= tolerance ? 1.0f : 0.0f);
  float w1 = b.t.x * (1.0f - b.t.y) * (abs(tsao_loadPrevZ(q1) - expectedZ) <= tolerance ? 1.0f : 0.0f);
  float w2 = (1.0f - b.t.x) * b.t.y * (abs(tsao_loadPrevZ(q2) - expectedZ) <= tolerance ? 1.0f : 0.0f);
  float w3 = b.t.x * b.t.y * (abs(tsao_loadPrevZ(b.p1) - expectedZ) <= tolerance ? 1.0f : 0.0f);
  float sum = w0 + w1 + w2 + w3;
  vec3 h = tsao_loadHistoryBent(b.p0) * w0 + tsao_loadHistoryBent(q1) * w1 + tsao_loadHistoryBent(q2) * w2 +
           tsao_loadHistoryBent(b.p1) * w3;
  h = tsao_bentToCurrentView(h * (1.0f / max(sum, 1e-4f)), k);
  // Selected, not multiplied: a history that is not used may hold anything (NaN included).
  // Component by component: a select of whole vectors keeps the CPU's row out of SIMD lanes.
  bool use = similarity > 0.0f && sum > 1e-4f;
  vec3 held = vec3(use ? h.x : cur.x, use ? h.y : cur.y, use ? h.z : cur.z);
  return cur + (held - cur) * (use ? similarity : 0.0f);
}
