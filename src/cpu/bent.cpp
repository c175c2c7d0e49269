// The bent normal's CPU passes (shaders/shared/bent.h, bent_taps.h): its temporal step after
// the AO's, and the output (the directions, or at half resolution the upsample). Plain row
// loops: a pixel's step is a few dozen operations on vec3s, a small share of the estimator's
// (docs/PERFORMANCE.md, "bent normals").
#include "cpu/kernels.h"
#include "cpu/stages.h"

namespace tsao::cpu {

using shader::ivec2;
using shader::vec2;
using shader::vec3;
using shader::vec4;

void bentTemporal(const shader::TemporalImages& images, const TsaoConstants& k, const TemporalBent& bent,
                  std::vector<glm::vec3>& out) {
  const int w = k.size.x;
  out.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(k.size.y));
  parallelRows(k.size.y, [&](int y) {
    shader::BentKernel kern;
    static_cast<shader::TemporalImages&>(kern) = images;
    kern.currentBent = bent.current->data();
    kern.historyBent = bent.history->data();
    const float* similarity = bent.similarity->pixels.data() + static_cast<std::size_t>(y) * w;
    glm::vec3* row = out.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      row[x] = kern.tsao_bentTemporalAtPixel(ivec2(x, y), bent.historyValid ? similarity[x] : 0.0f, k);
    }
  });
}

void bentOutput(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<glm::vec3>& moments,
                const Image& csz, NormalImage& out) {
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
