#include "cpu/stages.h"

#include <cmath>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "cpu/kernels.h"

namespace tsao::cpu {

using shader::ivec2;
using shader::vec2;
using shader::vec3;

void parallelRows(int height, const std::function<void(int)>& body) {
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y) {
      body(y);
    }
  });
}

namespace {

template <class T>
Status checkSize(const ImageView<T>& v, std::string_view name, int w, int h) {
  if (v.width != w || v.height != h) {
    return Status::error(fmt::format("{} image is {}x{} but the depth image is {}x{}: sizes must match", name,
                                     v.width, v.height, w, h));
  }
  if (v.stride != 0 && v.stride < v.width) {
    return Status::error(fmt::format("{} image: stride {} is smaller than its width {}", name, v.stride, v.width));
  }
  return {};
}

// First pixel where `bad` holds, or (-1, -1).
template <class T, class F>
ivec2 findBad(const ImageView<T>& v, F bad) {
  for (int y = 0; y < v.height; ++y) {
    for (int x = 0; x < v.width; ++x) {
      if (bad(v.at(x, y))) {
        return ivec2(x, y);
      }
    }
  }
  return ivec2(-1, -1);
}

}  // namespace

Status validateInputs(const CpuFrameInputs& in) {
  if (in.depth.empty()) {
    return Status::error("depth image is missing: it is required");
  }
  if (in.motion.empty()) {
    return Status::error("motion image is missing: it is required (use zeros for a static camera and scene)");
  }
  const int w = in.depth.width;
  const int h = in.depth.height;
  if (w <= 0 || h <= 0) {
    return Status::error(fmt::format("depth image is {}x{}: width and height must be positive", w, h));
  }
  if (in.depth.stride != 0 && in.depth.stride < w) {
    return Status::error(fmt::format("depth image: stride {} is smaller than its width {}", in.depth.stride, w));
  }
  if (Status st = checkSize(in.motion, "motion", w, h); !st) {
    return st;
  }
  if (!in.movingMask.empty()) {
    if (Status st = checkSize(in.movingMask, "moving mask", w, h); !st) {
      return st;
    }
  }
  if (!in.normals.empty()) {
    if (Status st = checkSize(in.normals, "normals", w, h); !st) {
      return st;
    }
  }
  ivec2 p = findBad(in.depth, [](float d) { return !(d >= 0.0f && d <= 1.0f); });
  if (p.x >= 0) {
    return Status::error(fmt::format("depth image: pixel ({}, {}) holds {}; hardware depth must be finite and in [0, 1]",
                                     p.x, p.y, in.depth.at(p.x, p.y)));
  }
  p = findBad(in.motion, [](glm::vec2 m) { return !std::isfinite(m.x) || !std::isfinite(m.y); });
  if (p.x >= 0) {
    return Status::error(fmt::format("motion image: pixel ({}, {}) is not finite", p.x, p.y));
  }
  if (!in.normals.empty()) {
    p = findBad(in.normals, [](glm::vec3 n) {
      return !std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z) || !(glm::dot(n, n) > 0.0f);
    });
    if (p.x >= 0) {
      return Status::error(fmt::format("normals image: pixel ({}, {}) is not a finite non-zero vector", p.x, p.y));
    }
  }
  return {};
}

void buildCsz(const CpuFrameInputs& in, const TsaoConstants& k, Image& csz, Image& moving) {
  const bool haveMask = !in.movingMask.empty();
  parallelRows(k.size.y, [&](int y) {
    for (int x = 0; x < k.size.x; ++x) {
      const bool masked = haveMask && in.movingMask.at(x, y) != 0;
      const float v = shader::tsao_cszFromInputs(ivec2(x, y), in.depth.at(x, y), masked, in.motion.at(x, y), k);
      csz.at(x, y) = v;
      moving.at(x, y) = shader::tsao_cszMoving(v) ? 1.0f : 0.0f;
    }
  });
}

void buildMips(const TsaoConstants& k, std::vector<Image>& levels) {
  const bool orMoving = shader::tsao_hasFlag(k.options.x, shader::TSAO_OPT_MOVING_OR);
  for (int l = 1; l < k.size.z; ++l) {
    const Image& src = levels[static_cast<std::size_t>(l - 1)];
    Image& dst = levels[static_cast<std::size_t>(l)];
    const int sx = src.width - 1;
    const int sy = src.height - 1;
    parallelRows(dst.height, [&](int y) {
      for (int x = 0; x < dst.width; ++x) {
        ivec2 s = shader::tsao_mipSourceTexel(ivec2(x, y));
        int x0 = std::min(2 * x, sx);
        int x1 = std::min(2 * x + 1, sx);
        int y0 = std::min(2 * y, sy);
        int y1 = std::min(2 * y + 1, sy);
        dst.at(x, y) = shader::tsao_mipValue(src.at(std::min(s.x, sx), std::min(s.y, sy)), src.at(x0, y0),
                                             src.at(x1, y0), src.at(x0, y1), src.at(x1, y1), orMoving);
      }
    });
  }
}

double computeAo(const CpuFrameInputs& in, const TsaoConstants& k, const std::vector<Image>& levels,
                 const shader::TsaoTapPattern* fixedPattern, const AoImages& out) {
  shader::AoKernel kernel;
  kernel.levels = levels.data();
  kernel.normals = &in.normals;
  std::vector<double> rowTaps(static_cast<std::size_t>(k.size.y), 0.0);
  parallelRows(k.size.y, [&](int y) {
    shader::AoKernel kern = kernel;  // a local copy: its fields stay in registers
    double taps = 0;
    for (int x = 0; x < k.size.x; ++x) {
      const ivec2 p(x, y);
      const shader::TsaoAoResult r =
          kern.tsao_aoAtPixel(p, fixedPattern ? *fixedPattern : shader::tsao_effectPattern(p, k), k);
      out.ao->at(x, y) = r.ao;
      if (out.accumulate != nullptr) {
        out.accumulate->at(x, y) = shader::tsao_accumulationInput(r, k);
      }
      if (out.movingTaps != nullptr) {
        out.movingTaps->at(x, y) = r.movingTaps;
      }
      if (out.mipLevel != nullptr) {
        out.mipLevel->at(x, y) = r.meanMip;
      }
      taps += r.taps;
    }
    rowTaps[static_cast<std::size_t>(y)] = taps;
  });
  double total = 0;
  for (double t : rowTaps) {
    total += t;
  }
  return total;
}

void blurImage(const TsaoConstants& k, const Image& src, const Image& csz, Image& tmp, Image& dst) {
  auto pass = [&](const Image& from, Image& to, ivec2 axis) {
    parallelRows(k.size.y, [&](int y) {
      shader::BlurKernel kernel;
      kernel.ao = &from;
      kernel.csz = &csz;
      for (int x = 0; x < k.size.x; ++x) {
        to.at(x, y) = kernel.tsao_blurAtPixel(ivec2(x, y), axis, static_cast<int>(k.blurParams.w), k);
      }
    });
  };
  pass(src, tmp, ivec2(1, 0));
  pass(tmp, dst, ivec2(0, 1));
}

}  // namespace tsao::cpu
