#include "harness/metrics.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "harness/gbuffer.h"

namespace tsao::harness {

double rmse(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    if (!mask.empty() && mask[i] == 0) {
      continue;
    }
    double d = static_cast<double>(a.pixels[i]) - b.pixels[i];
    sum += d * d;
    ++count;
  }
  return count == 0 ? 0.0 : std::sqrt(sum / static_cast<double>(count));
}

std::vector<std::uint8_t> geometryMask(const std::vector<float>& depth, float farDepth) {
  std::vector<std::uint8_t> m(depth.size());
  for (std::size_t i = 0; i < depth.size(); ++i) {
    m[i] = depth[i] != farDepth ? 1 : 0;
  }
  return m;
}

std::vector<std::uint8_t> trailMask(const std::vector<Image>& history, const std::vector<std::uint8_t>& moving,
                                    const std::vector<std::uint8_t>& geometry, int window, float threshold) {
  const Image& now = history.back();
  std::vector<std::uint8_t> mask(now.pixels.size(), 0);
  const auto count = static_cast<std::ptrdiff_t>(history.size());
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (moving[i] != 0 || geometry[i] == 0) {
      continue;
    }
    for (std::ptrdiff_t back = 1; back <= window && back < count; ++back) {
      if (std::abs(history[static_cast<std::size_t>(count - 1 - back)].pixels[i] - now.pixels[i]) > threshold) {
        mask[i] = 1;
        break;
      }
    }
  }
  return mask;
}

std::optional<double> maskedRmse(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask) {
  for (std::uint8_t m : mask) {
    if (m != 0) {
      return rmse(a, b, mask);
    }
  }
  return std::nullopt;
}

MetricFrame metricFrameOf(const GBuffer& gb, const Image& reference, bool exactMotion) {
  MetricFrame f;
  f.exactMotion = exactMotion;
  if (!exactMotion) {
    f.motion = gb.motion;
    f.moving = gb.moving;
  }
  f.width = gb.width;
  f.height = gb.height;
  f.reset = gb.camera.resetHistory;
  f.view = gb.camera.view;
  f.viewProjection = gb.camera.projection * gb.camera.view;
  f.viewDepth = gb.viewDepth;
  f.position = gb.position;
  f.object = gb.object;
  f.moverTransforms = gb.moverTransforms;
  f.moverSpheres = gb.moverSpheres;
  f.reference = reference;
  return f;
}

Reprojector::Reprojector(const MetricFrame& now, const MetricFrame& past) : now_(now), past_(past) {
  pastFromNow_.assign(now.moverTransforms.size() + 1, glm::mat4(1.0f));
  for (std::size_t i = 0; i < now.moverTransforms.size() && i < past.moverTransforms.size(); ++i) {
    pastFromNow_[i + 1] = past.moverTransforms[i] * glm::inverse(now.moverTransforms[i]);
  }
}

std::int32_t Reprojector::locate(std::size_t pixel) const {
  if (now_.viewDepth[pixel] <= 0.0f) {
    return -1;
  }
  const std::uint16_t object = now_.object[pixel];
  if (object >= pastFromNow_.size()) {
    return -1;
  }
  const glm::vec4 p = pastFromNow_[object] * glm::vec4(now_.position[pixel], 1.0f);
  const glm::vec4 clip = past_.viewProjection * p;
  if (clip.w <= 0.0f) {
    return -1;
  }
  const float u = (clip.x / clip.w * 0.5f + 0.5f) * static_cast<float>(past_.width);
  const float v = (clip.y / clip.w * 0.5f + 0.5f) * static_cast<float>(past_.height);
  if (!(u >= 0.0f && v >= 0.0f && u < static_cast<float>(past_.width) && v < static_cast<float>(past_.height))) {
    return -1;
  }
  const auto q = static_cast<std::size_t>(static_cast<int>(v)) * static_cast<std::size_t>(past_.width) +
                 static_cast<std::size_t>(static_cast<int>(u));
  const float expected = -(past_.view * p).z;
  const float seen = past_.viewDepth[q];
  if (seen <= 0.0f || past_.object[q] != object || std::abs(seen - expected) > 0.02f * expected) {
    return -1;
  }
  return static_cast<std::int32_t>(q);
}

std::int32_t Reprojector::locateByMotion(std::size_t pixel) const {
  if (now_.viewDepth[pixel] <= 0.0f) {
    return -1;
  }
  const auto x = static_cast<int>(pixel % static_cast<std::size_t>(now_.width));
  const auto y = static_cast<int>(pixel / static_cast<std::size_t>(now_.width));
  const glm::vec2 mv = now_.motion[pixel];
  const float u = static_cast<float>(x) + 0.5f + mv.x * static_cast<float>(now_.width);
  const float v = static_cast<float>(y) + 0.5f + mv.y * static_cast<float>(now_.height);
  if (!(u >= 0.0f && v >= 0.0f && u < static_cast<float>(past_.width) && v < static_cast<float>(past_.height))) {
    return -1;
  }
  const auto q = static_cast<std::size_t>(static_cast<int>(v)) * static_cast<std::size_t>(past_.width) +
                 static_cast<std::size_t>(static_cast<int>(u));
  const float seen = past_.viewDepth[q];
  if (seen <= 0.0f) {
    return -1;
  }
  const bool moving = !now_.moving.empty() && now_.moving[pixel] != 0;
  const bool wasMoving = !past_.moving.empty() && past_.moving[q] != 0;
  if (moving != wasMoving) {
    return -1;
  }
  if (moving) {
    const float z = now_.viewDepth[pixel];
    return std::abs(seen - z) <= 0.05f * z ? static_cast<std::int32_t>(q) : -1;
  }
  const float expected = -(past_.view * glm::vec4(now_.position[pixel], 1.0f)).z;
  return std::abs(seen - expected) <= 0.02f * expected ? static_cast<std::int32_t>(q) : -1;
}

MetricHistory::MetricHistory(float effectRadius, int window, float threshold)
    : effectRadius_(effectRadius), window_(window), threshold_(threshold) {}

bool MetricHistory::nearMover(const glm::vec3& p, const MetricFrame& f) const {
  for (const glm::vec4& s : f.moverSpheres) {
    if (glm::length(p - glm::vec3(s)) < s.w + effectRadius_) {
      return true;
    }
  }
  return false;
}

const FrameMasks& MetricHistory::push(MetricFrame frame) {
  if (frame.reset) {
    frames_.clear();
  }
  frames_.push_back(std::move(frame));
  while (static_cast<int>(frames_.size()) > window_ + 1) {
    frames_.pop_front();
  }
  const MetricFrame& now = frames_.back();
  const std::size_t n = now.viewDepth.size();
  FrameMasks& m = masks_;
  m.geometry.assign(n, 0);
  m.previous.assign(n, -1);
  m.ghost.assign(n, 0);
  m.disoccluded.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    m.geometry[i] = now.viewDepth[i] > 0.0f ? 1 : 0;
  }
  const auto count = static_cast<int>(frames_.size());
  // Without exact motion a point is followed one frame at a time along the motion vectors:
  // `chain` holds where each pixel's surface is in the frame reached so far.
  std::vector<std::int32_t> chain;
  if (!now.exactMotion) {
    chain.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      chain[i] = static_cast<std::int32_t>(i);
    }
  }
  for (int back = 1; back < count; ++back) {
    const MetricFrame& past = frames_[static_cast<std::size_t>(count - 1 - back)];
    const MetricFrame& later = frames_[static_cast<std::size_t>(count - back)];
    const Reprojector reprojector(now, past);
    const Reprojector step(later, past);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        if (m.geometry[i] == 0) {
          continue;
        }
        std::int32_t q = -1;
        if (now.exactMotion) {
          q = reprojector.locate(i);
        } else if (chain[i] >= 0) {
          q = chain[i] = step.locateByMotion(static_cast<std::size_t>(chain[i]));
        }
        if (back == 1) {
          m.previous[i] = q;
        }
        if (q < 0) {
          m.disoccluded[i] = 1;
          continue;
        }
        if (now.object[i] == 0 && m.ghost[i] == 0 &&
            std::abs(now.reference.pixels[i] - past.reference.pixels[static_cast<std::size_t>(q)]) > threshold_ &&
            (nearMover(now.position[i], now) || nearMover(now.position[i], past))) {
          m.ghost[i] = 1;
        }
      }
    });
  }
  m.ghostPixels = 0;
  m.disoccludedPixels = 0;
  for (std::size_t i = 0; i < n; ++i) {
    m.ghostPixels += m.ghost[i];
    m.disoccludedPixels += m.disoccluded[i];
  }
  return m;
}

std::optional<double> flicker(const Image& ao, const Image& prevAo, const Image& ref, const Image& prevRef,
                              const std::vector<std::int32_t>& previous) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < previous.size(); ++i) {
    if (previous[i] < 0) {
      continue;
    }
    const auto q = static_cast<std::size_t>(previous[i]);
    const double change = static_cast<double>(ao.pixels[i]) - prevAo.pixels[q];
    const double trueChange = static_cast<double>(ref.pixels[i]) - prevRef.pixels[q];
    sum += std::abs(change - trueChange);
    ++count;
  }
  if (count == 0) {
    return std::nullopt;
  }
  return sum / static_cast<double>(count);
}

std::vector<int> convergenceFrames(const std::vector<std::optional<double>>& error, const std::vector<bool>& reset,
                                   double factor) {
  std::vector<int> result;
  std::size_t start = 0;
  while (start < error.size()) {
    std::size_t end = start + 1;
    while (end < error.size() && !reset[end]) {
      ++end;
    }
    std::vector<std::pair<std::size_t, double>> scored;
    for (std::size_t f = start; f < end; ++f) {
      if (error[f]) {
        scored.emplace_back(f - start, *error[f]);
      }
    }
    if (scored.size() >= 4) {
      const std::size_t half = (end - start) / 2;
      std::vector<double> late;
      for (const auto& [offset, e] : scored) {
        if (offset >= half) {
          late.push_back(e);
        }
      }
      if (!late.empty()) {
        std::sort(late.begin(), late.end());
        const double steady =
            late.size() % 2 == 1 ? late[late.size() / 2] : 0.5 * (late[late.size() / 2 - 1] + late[late.size() / 2]);
        for (const auto& [offset, e] : scored) {
          if (e <= factor * steady) {
            result.push_back(static_cast<int>(offset));
            break;
          }
        }
      }
    }
    start = end;
  }
  return result;
}

}  // namespace tsao::harness
