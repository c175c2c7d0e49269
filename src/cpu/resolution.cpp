// The half-resolution passes of the CPU pipeline (shaders/shared/resolution.h): the inputs'
// downsample before the pipeline and the AO's bilateral upsample after it, as row loops shaped
// like stages.cpp's tapsOverRow: out of line, restrict-qualified rows, the shared step in SIMD
// lanes (with clang, -Wpass-failed makes a loop that does not vectorize an error).
#include <algorithm>
#include <cstdint>

#include "cpu/kernels.h"
#include "cpu/stages.h"

namespace tsao::cpu {

using shader::ivec2;
using shader::vec2;

// One half row's kept children: the four depths of each block (rows r0 and r1 of the input,
// columns 2x + first and 2x + first + 1 clamped to the inputs: tsao_blockTexel) and the index of
// the kept one.
__attribute__((noinline)) static void keptChildrenRow(const TsaoConstants& k0, int y, int w, int first, int fullW,
                                                      const float* __restrict row0, const float* __restrict row1,
                                                      int rowStart0, int rowStart1, float* __restrict depth,
                                                      int* __restrict kept) {
  const TsaoConstants k = k0;  // a local copy: its fields stay in registers
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    const int c0 = std::clamp(2 * x + first, 0, fullW - 1);
    const int c1 = std::clamp(2 * x + first + 1, 0, fullW - 1);
    const shader::vec4 d(row0[c0], row0[c1], row1[c0], row1[c1]);
    const int c = shader::tsao_downsampleChild(d, ivec2(x, y), k);
    depth[x] = shader::tsao_childValue(d, c);
    kept[x] = ((c >> 1) != 0 ? rowStart1 : rowStart0) + ((c & 1) != 0 ? c1 : c0);
  }
}

__attribute__((noinline)) static void keptMotionRow(const TsaoConstants& k0, int w, const float* __restrict motion,
                                                    const int* __restrict kept, float* __restrict out) {
  const TsaoConstants k = k0;
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    const vec2 mv = shader::tsao_halfMotion(vec2(motion[2 * kept[x]], motion[2 * kept[x] + 1]), k);
    out[2 * x] = mv.x;
    out[2 * x + 1] = mv.y;
  }
}

__attribute__((noinline)) static void keptMaskRow(int w, const std::uint8_t* __restrict mask,
                                                  const int* __restrict kept, std::uint8_t* __restrict out) {
  TSAO_ROW_LOOP  // g++: scalar (it gathers no bytes); one byte a half pixel
  for (int x = 0; x < w; ++x) {
    out[x] = mask[kept[x]];
  }
}

__attribute__((noinline)) static void keptFloatRow(int w, const float* __restrict from, const int* __restrict kept,
                                                   float* __restrict out) {
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    out[x] = from[kept[x]];
  }
}

__attribute__((noinline)) static void keptNormalsRow(int w, const float* __restrict normals, const int* __restrict kept,
                                                     float* __restrict out) {
  TSAO_ROW_LOOP
  for (int x = 0; x < w; ++x) {
    out[3 * x] = normals[3 * kept[x]];
    out[3 * x + 1] = normals[3 * kept[x] + 1];
    out[3 * x + 2] = normals[3 * kept[x] + 2];
  }
}

CpuFrameInputs HalfInputs::view(const CpuFrameInputs& full, int w, int h) const {
  CpuFrameInputs v = full;
  v.depth = {depth.data(), w, h, 0};
  v.motion = {motion.data(), w, h, 0};
  v.normals = normals.empty() ? ImageView<glm::vec3>{} : ImageView<glm::vec3>{normals.data(), w, h, 0};
  v.movingMask = mask.empty() ? ImageView<std::uint8_t>{} : ImageView<std::uint8_t>{mask.data(), w, h, 0};
  v.secondDepth = second.empty() ? ImageView<float>{} : ImageView<float>{second.data(), w, h, 0};
  return v;
}

void downsampleInputs(const CpuFrameInputs& in, const TsaoConstants& k, HalfInputs& out) {
  const ivec2 chain = shader::tsao_chainSize(k);  // the half frame and its guard band
  const int w = chain.x;
  const int h = chain.y;
  const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  out.depth.resize(n);
  out.motion.resize(n);
  out.kept.resize(n);
  out.normals.resize(in.normals.empty() ? 0 : n);
  out.mask.resize(in.movingMask.empty() ? 0 : n);
  out.second.resize(in.secondDepth.empty() ? 0 : n);
  const int fullW = in.depth.width;
  const int fullH = in.depth.height;
  const int depthStride = in.depth.stride ? in.depth.stride : fullW;
  // The motion is indexed as the depth is: a copy when the strides differ (never in the harness).
  const int motionStride = in.motion.stride ? in.motion.stride : in.motion.width;
  const float* motion = reinterpret_cast<const float*>(in.motion.data);
  const int maskStride = in.movingMask.stride ? in.movingMask.stride : in.movingMask.width;
  const int normalsStride = in.normals.stride ? in.normals.stride : in.normals.width;
  const int secondStride = in.secondDepth.stride ? in.secondDepth.stride : in.secondDepth.width;
  // Half texel (x, y) of the chain covers input columns 2x + firstColumn and the one after
  // (tsao_blockTexel), and rows likewise.
  const int firstColumn = k.inputBand.x - 2 * k.band.x;
  const int firstRow = k.inputBand.y - 2 * k.band.y;
  parallelRows(h, [&](int y) {
    const int r0 = std::clamp(2 * y + firstRow, 0, fullH - 1);
    const int r1 = std::clamp(2 * y + firstRow + 1, 0, fullH - 1);
    const std::size_t first = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    int* kept = out.kept.data() + first;
    keptChildrenRow(k, y, w, firstColumn, fullW, in.depth.data + static_cast<std::size_t>(r0) * depthStride,
                    in.depth.data + static_cast<std::size_t>(r1) * depthStride, r0 * motionStride, r1 * motionStride,
                    out.depth.data() + first, kept);
    keptMotionRow(k, w, motion, kept, reinterpret_cast<float*>(out.motion.data() + first));
    // The optional inputs, by the same child: in SIMD lanes when laid out as the motion is,
    // else pixel by pixel.
    if (!out.mask.empty()) {
      if (maskStride == motionStride) {
        keptMaskRow(w, in.movingMask.data, kept, out.mask.data() + first);
      } else {
        for (int x = 0; x < w; ++x) {
          const int py = kept[x] >= r1 * motionStride ? r1 : r0;
          out.mask[first + x] = in.movingMask.at(kept[x] - py * motionStride, py);
        }
      }
    }
    if (!out.second.empty()) {  // the kept child's second depth layer
      if (secondStride == motionStride) {
        keptFloatRow(w, in.secondDepth.data, kept, out.second.data() + first);
      } else {
        for (int x = 0; x < w; ++x) {
          const int py = kept[x] >= r1 * motionStride ? r1 : r0;
          out.second[first + x] = in.secondDepth.at(kept[x] - py * motionStride, py);
        }
      }
    }
    if (!out.normals.empty()) {
      if (normalsStride == motionStride) {
        keptNormalsRow(w, reinterpret_cast<const float*>(in.normals.data), kept,
                       reinterpret_cast<float*>(out.normals.data() + first));
      } else {
        for (int x = 0; x < w; ++x) {
          const int py = kept[x] >= r1 * motionStride ? r1 : r0;
          out.normals[first + x] = in.normals.at(kept[x] - py * motionStride, py);
        }
      }
    }
  });
}

// One output row's pixels [x0, x1): its two half rows (q0, q1: clamped), then per pixel the
// footprint's columns from tsao_upsampleTap. The row's ends; upsamplePairsRow does the rest.
__attribute__((noinline)) static void upsampleRow(const TsaoConstants& k0, int y, int x0, int x1,
                                                  const float* __restrict depth, const float* __restrict ao0,
                                                  const float* __restrict ao1, const float* __restrict csz0,
                                                  const float* __restrict csz1, float* __restrict out) {
  const TsaoConstants k = k0;
  for (int x = x0; x < x1; ++x) {
    const shader::TsaoUpsampleTap tap = shader::tsao_upsampleTap(ivec2(x, y));
    const int i0 = shader::tsao_upsampleTexel(tap, 0, k).x;
    const int i1 = shader::tsao_upsampleTexel(tap, 1, k).x;
    const shader::vec4 z(shader::tsao_cszDistance(csz0[i0]), shader::tsao_cszDistance(csz0[i1]),
                         shader::tsao_cszDistance(csz1[i0]), shader::tsao_cszDistance(csz1[i1]));
    const shader::vec4 a(ao0[i0], ao0[i1], ao1[i0], ao1[i1]);
    const float zFull = shader::tsao_cameraDistance(depth[x], k.cszInfo);
    out[x] = shader::tsao_upsampleAo(zFull, z, a, tap.f);
  }
}

// The same for the pixel pairs 2m and 2m + 1 of half texels m in [1, hw - 2], whose footprints
// need no clamping: pixel 2m reads texels m - 1 and m (tsao_upsampleTap's fraction 0.75), pixel
// 2m + 1 texels m and m + 1 (fraction 0.25). Each half row comes as three pointers, to texels
// m - 1, m and m + 1 at j = m - 1: loads of consecutive texels instead of the per-pixel gathers
// (both half-resolution passes together: 6.3 -> 4.0 ms at 1080p), and no value carried from one
// m to the next, which would keep the loop out of SIMD lanes.
struct HalfRowTaps {
  const float* __restrict left;
  const float* __restrict mid;
  const float* __restrict right;
};

__attribute__((noinline)) static void upsamplePairsRow(const TsaoConstants& k0, float fy, int pairs,
                                                       const float* __restrict depth, const float* __restrict ao0l,
                                                       const float* __restrict ao0m, const float* __restrict ao0r,
                                                       const float* __restrict ao1l, const float* __restrict ao1m,
                                                       const float* __restrict ao1r, const float* __restrict z0l,
                                                       const float* __restrict z0m, const float* __restrict z0r,
                                                       const float* __restrict z1l, const float* __restrict z1m,
                                                       const float* __restrict z1r, float* __restrict out) {
  const TsaoConstants k = k0;
  TSAO_ROW_LOOP
  for (int j = 0; j < pairs; ++j) {
    const float a = shader::tsao_cszDistance(z0l[j]);
    const float b = shader::tsao_cszDistance(z0m[j]);
    const float c = shader::tsao_cszDistance(z0r[j]);
    const float d = shader::tsao_cszDistance(z1l[j]);
    const float e = shader::tsao_cszDistance(z1m[j]);
    const float f = shader::tsao_cszDistance(z1r[j]);
    const float zEven = shader::tsao_cameraDistance(depth[2 * j], k.cszInfo);
    const float zOdd = shader::tsao_cameraDistance(depth[2 * j + 1], k.cszInfo);
    out[2 * j] = shader::tsao_upsampleAo(zEven, shader::vec4(a, b, d, e),
                                         shader::vec4(ao0l[j], ao0m[j], ao1l[j], ao1m[j]), vec2(0.75f, fy));
    out[2 * j + 1] = shader::tsao_upsampleAo(zOdd, shader::vec4(b, c, e, f),
                                             shader::vec4(ao0m[j], ao0r[j], ao1m[j], ao1r[j]), vec2(0.25f, fy));
  }
}

void upsampleAo(const CpuFrameInputs& in, const TsaoConstants& k, const Image& halfAo, CszView halfCsz, Image& out) {
  const int depthStride = in.depth.stride ? in.depth.stride : in.depth.width;
  const int hw = halfAo.width;
  // Pixels [2, 2 hw - 2) go by pairs; the first two and the last one or two, one by one.
  const int pairsEnd = hw >= 3 ? 2 * hw - 2 : 0;
  parallelRows(out.height, [&](int y) {
    const shader::TsaoUpsampleTap tap = shader::tsao_upsampleTap(ivec2(0, y));
    const int q0 = shader::tsao_upsampleTexel(tap, 0, k).y;
    const int q1 = shader::tsao_upsampleTexel(tap, 2, k).y;
    const auto stride = static_cast<std::size_t>(hw);
    const float* depth = in.depth.data + static_cast<std::size_t>(y) * depthStride;
    const float* ao0 = halfAo.pixels.data() + q0 * stride;
    const float* ao1 = halfAo.pixels.data() + q1 * stride;
    const float* csz0 = halfCsz.data + static_cast<std::ptrdiff_t>(q0) * halfCsz.stride;
    const float* csz1 = halfCsz.data + static_cast<std::ptrdiff_t>(q1) * halfCsz.stride;
    float* row = out.pixels.data() + static_cast<std::size_t>(y) * out.width;
    if (pairsEnd == 0) {
      upsampleRow(k, y, 0, out.width, depth, ao0, ao1, csz0, csz1, row);
      return;
    }
    upsampleRow(k, y, 0, 2, depth, ao0, ao1, csz0, csz1, row);
    // Pixel 2m's footprint starts at texel m - 1: j = m - 1 = 0 is pixel 2.
    upsamplePairsRow(k, tap.f.y, hw - 2, depth + 2, ao0, ao0 + 1, ao0 + 2, ao1, ao1 + 1, ao1 + 2, csz0, csz0 + 1,
                     csz0 + 2, csz1, csz1 + 1, csz1 + 2, row + 2);
    upsampleRow(k, y, pairsEnd, out.width, depth, ao0, ao1, csz0, csz1, row);
  });
}

}  // namespace tsao::cpu
