// More taps where the history is short (cpu::youngTiles; docs/ALGORITHM.md, "4d").
#include <algorithm>
#include <numeric>
#include <vector>

#include "cpu/kernels.h"
#include "cpu/stages.h"
#include "shared/dispatch.h"

namespace tsao::cpu {

using shader::ivec2;

namespace {

// A pixel's result as the AO pass stored it (storeAo), where the images hold all of it: with
// TSAO_OPT_LINEAR the accumulation input is the unclamped visibility, which the evaluations
// average. Otherwise the evaluation again, in scalar code. Its taps are 0: youngTiles counts
// only the further evaluations' (the merges add them to this count).
shader::TsaoAoResult stored(shader::AoKernel& kern, const TsaoConstants& k, const AoImages& out, int x, int y) {
  if (!shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_LINEAR) || out.accumulate == nullptr ||
      out.movingTaps == nullptr || out.mipLevel == nullptr) {
    shader::TsaoAoResult r = kern.tsao_effectAoAtPixel(ivec2(x, y), k);
    r.taps = 0.0f;
    return r;
  }
  shader::TsaoAoResult r;
  r.ao = out.ao->at(x, y);
  r.linear = out.accumulate->at(x, y);
  r.movingTaps = out.movingTaps->at(x, y);
  r.meanMip = out.mipLevel->at(x, y);
  r.taps = 0.0f;
  r.bent = shader::vec3(0.0f);
  if (out.bent != nullptr) {
    const std::size_t plane = static_cast<std::size_t>(k.size.x) * static_cast<std::size_t>(k.size.y);
    const std::size_t i =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(k.size.x) + static_cast<std::size_t>(x);
    r.bent = shader::vec3((*out.bent)[i], (*out.bent)[plane + i], (*out.bent)[2 * plane + i]);
  }
  return r;
}

// Whether the young tiles' evaluations can run as the AO pass's row loops over spans of tiles,
// through `scratch`: the images must hold each pixel's whole result (stored), and the sliced
// estimators run those loops at one slice a pixel only.
bool spansRun(const TsaoConstants& k, const AoImages& out) {
  const bool sliced = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_GTAO);
  return shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_LINEAR) && out.accumulate != nullptr &&
         out.movingTaps != nullptr && out.mipLevel != nullptr && (!sliced || shader::tsao_gtaoSlices(k) == 1);
}

AoImages scratchImages(const TsaoConstants& k, const AoImages& out, YoungScratch& scratch) {
  for (Image* im : {&scratch.ao, &scratch.accumulate, &scratch.movingTaps, &scratch.mipLevel}) {
    if (im->width != k.size.x || im->height != k.size.y) {
      im->resize(k.size.x, k.size.y);
    }
  }
  if (out.bent != nullptr) {
    scratch.bent.resize(out.bent->size());
  } else {
    scratch.bent = {};
  }
  return {&scratch.ao, &scratch.accumulate, &scratch.movingTaps, &scratch.mipLevel,
          out.bent != nullptr ? &scratch.bent : nullptr};
}

}  // namespace

double youngTiles(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<Image>& levels,
                  const shader::TemporalImages& history, const AoImages& out, std::vector<float>& flat,
                  LayerChain layer, YoungScratch& scratch) {
  const shader::AoKernel kernel = flatKernel(in, levels, flat, layer, true);
  const int g = shader::TSAO_GROUP_SIZE;
  const int w = k.size.x;
  const int h = k.size.y;
  const int tilesX = (w + g - 1) / g;
  const int tilesY = (h + g - 1) / g;
  const bool spans = spansRun(k, out);
  const AoImages tmp = spans ? scratchImages(k, out, scratch) : AoImages{};
  const bool sliced = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_GTAO);
  const int more = static_cast<int>(k.aoStep.z);
  std::vector<double> added(static_cast<std::size_t>(tilesY), 0.0);
  // A row of tiles a task: the tiles of the Vulkan backend's workgroups, pixel for pixel.
  parallelRows(tilesY, [&](int ty) {
    shader::TemporalKernel predict;
    static_cast<shader::TemporalImages&>(predict) = history;
    shader::AoKernel kern = kernel;  // a local copy (the shared code's functions are not const)
    const int y0 = ty * g;
    const int y1 = std::min(h, y0 + g);
    std::vector<bool> young(static_cast<std::size_t>(tilesX), false);
    for (int tx = 0; tx < tilesX; ++tx) {
      for (int y = y0; y < y1 && !young[static_cast<std::size_t>(tx)]; ++y) {
        for (int x = tx * g; x < std::min(w, tx * g + g) && !young[static_cast<std::size_t>(tx)]; ++x) {
          young[static_cast<std::size_t>(tx)] = predict.tsao_youngPixel(ivec2(x, y), k);
        }
      }
    }
    double sum = 0.0;
    for (int t0 = 0; t0 < tilesX; ++t0) {
      if (!young[static_cast<std::size_t>(t0)]) {
        continue;
      }
      int t1 = t0 + 1;  // a run of young tiles: one span of each of their rows
      while (t1 < tilesX && young[static_cast<std::size_t>(t1)]) {
        ++t1;
      }
      const int x0 = t0 * g;
      const int x1 = std::min(w, t1 * g);
      t0 = t1;       // t1 is not young (or the end): the loop's ++ steps past it
      if (!spans) {  // each pixel's evaluations in scalar code (tsao_youngEvaluations)
        for (int y = y0; y < y1; ++y) {
          for (int x = x0; x < x1; ++x) {
            const shader::TsaoAoResult r = kern.tsao_youngEvaluations(stored(kern, k, out, x, y), ivec2(x, y), k);
            storeAo(r, k, out, x, y);
            sum += static_cast<double>(r.taps);
          }
        }
        continue;
      }
      // Each further evaluation over the spans in SIMD lanes, into the scratch images, then
      // merged into the mean so far, in tsao_youngEvaluations' order.
      for (int j = 1; j <= more; ++j) {
        const float shift = static_cast<float>(j) / static_cast<float>(more + 1);
        for (int y = y0; y < y1; ++y) {
          sum += sliced ? oneSliceSpan(kern, k, y, x0, x1 - x0, shift, tmp)
                        : aoSpan(kern, k, y, x0, x1 - x0, shift, nullptr, tmp);
          for (int x = x0; x < x1; ++x) {
            const shader::TsaoAoResult r = shader::tsao_mergeEvaluation(
                stored(kern, k, out, x, y), stored(kern, k, tmp, x, y), static_cast<float>(j), k);
            storeAo(r, k, out, x, y);
          }
        }
      }
    }
    added[static_cast<std::size_t>(ty)] = sum;
  });
  return std::accumulate(added.begin(), added.end(), 0.0);
}

}  // namespace tsao::cpu
