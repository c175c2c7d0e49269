// The bent normal's CPU passes (shaders/shared/bent.h, bent_taps.h): its temporal step after
// the AO's, and the output (the directions, or at half resolution the upsample). The temporal
// step's row runs in SIMD lanes (its 3x3 window and bilinear history are most of the cost);
// the output's is a plain loop (docs/log/PERFORMANCE.md, 2026-12-23, "bent normals").
#include "cpu/kernels.h"
#include "cpu/stages.h"

namespace tsao::cpu {

using shader::ivec2;
using shader::vec2;
using shader::vec3;
using shader::vec4;

// Pixels [x0, x1) of one row of the temporal step, in SIMD lanes (local copies and restrict
// pointers, as the AO's temporal row: the vectorizer then knows the output aliases no input);
// kInside: every one of them has its window inside the image (shader::BentKernelT).
template <bool kInside>
__attribute__((noinline)) static void bentTemporalRow(const shader::BentKernel& kern0, const TsaoConstants& k0, int y,
                                                      int x0, int x1, const float* __restrict similarity, float valid,
                                                      float* __restrict out) {
  shader::BentKernelT<kInside> kern;
  static_cast<shader::TemporalImages&>(kern) = kern0;
  kern.currentBent = kern0.currentBent;
  kern.plane = kern0.plane;
  kern.historyBent = kern0.historyBent;
  const TsaoConstants k = k0;
  TSAO_ROW_LOOP
  for (int x = x0; x < x1; ++x) {
    const vec3 m = kern.tsao_bentTemporalAtPixel(ivec2(x, y), similarity[x] * valid, k);
    out[3 * x] = m.x;
    out[3 * x + 1] = m.y;
    out[3 * x + 2] = m.z;
  }
}

void bentTemporal(const shader::TemporalImages& images, const TsaoConstants& k, const TemporalBent& bent,
                  std::vector<glm::vec3>& out) {
  const int w = k.size.x;
  const int h = k.size.y;
  out.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  shader::BentKernel kern;
  static_cast<shader::TemporalImages&>(kern) = images;
  kern.currentBent = bent.current->data();
  kern.plane = w * h;
  kern.historyBent = &bent.history->data()->x;
  const float valid = bent.historyValid ? 1.0f : 0.0f;
  parallelRows(h, [&](int y) {
    const std::size_t row = static_cast<std::size_t>(y) * w;
    const float* similarity = bent.similarity->pixels.data() + row;
    float* to = &out[row].x;
    const int r = TSAO_BENT_RADIUS;
    if (y < r || y >= h - r || w <= 2 * r) {  // the window leaves the image at every pixel
      bentTemporalRow<false>(kern, k, y, 0, w, similarity, valid, to);
      return;
    }
    bentTemporalRow<false>(kern, k, y, 0, r, similarity, valid, to);
    bentTemporalRow<true>(kern, k, y, r, w - r, similarity, valid, to);
    bentTemporalRow<false>(kern, k, y, w - r, w, similarity, valid, to);
  });
}

void bentOutput(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<glm::vec3>& moments, CszView csz,
                NormalImage& out) {
  const int fw = in.depth.width;
  if (out.width != fw || out.height != in.depth.height) {
    out.resize(fw, in.depth.height);
  }
  const bool half = k.options.z != 0;
  const int hw = k.size.x;
  auto moment = [&](ivec2 q) { return moments[static_cast<std::size_t>(q.y) * hw + q.x]; };
  auto z = [&](ivec2 q) { return shader::tsao_cszDistance(csz.at(q.x, q.y)); };
  parallelRows(out.height, [&](int y) {
    glm::vec3* row = out.pixels.data() + static_cast<std::size_t>(y) * fw;
    for (int x = 0; x < fw; ++x) {
      const float zFull = shader::tsao_cameraDistance(in.depth.at(x, y), k.cszInfo);
      if (!half) {
        row[x] = shader::tsao_isBackground(zFull) ? vec3(0.0f, 0.0f, 1.0f) : shader::tsao_bentDirection(moment({x, y}));
        continue;
      }
      const shader::TsaoUpsampleTap tap = shader::tsao_upsampleTap(ivec2(x, y));
      const ivec2 c0 = shader::tsao_upsampleTexel(tap, 0, k);
      const ivec2 c1 = shader::tsao_upsampleTexel(tap, 1, k);
      const ivec2 c2 = shader::tsao_upsampleTexel(tap, 2, k);
      const ivec2 c3 = shader::tsao_upsampleTexel(tap, 3, k);
      row[x] = shader::tsao_bentUpsample(zFull, vec4(z(c0), z(c1), z(c2), z(c3)), moment(c0), moment(c1), moment(c2),
                                         moment(c3), tap.f);
    }
  });
}

}  // namespace tsao::cpu
