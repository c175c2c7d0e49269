#include "harness/metrics/metrics.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "harness/scene/gbuffer.h"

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

std::optional<double> meanDarkening(const Image& ao, const std::vector<std::uint8_t>& mask) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < ao.pixels.size() && i < mask.size(); ++i) {
    if (mask[i] != 0) {
      sum += 1.0 - static_cast<double>(ao.pixels[i]);
      ++count;
    }
  }
  return count == 0 ? std::nullopt : std::optional<double>(sum / static_cast<double>(count));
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

std::optional<double> meanAngleDegrees(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b,
                                       const std::vector<std::uint8_t>& mask) {
  if (a.size() != b.size() || a.size() != mask.size()) {
    return std::nullopt;
  }
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (mask[i] != 0) {
      const double c = std::clamp(static_cast<double>(glm::dot(glm::normalize(a[i]), glm::normalize(b[i]))), -1.0, 1.0);
      sum += std::acos(c) * (180.0 / 3.14159265358979);
      ++n;
    }
  }
  return n == 0 ? std::nullopt : std::optional<double>(sum / static_cast<double>(n));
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

bool Reprojector::seenInPast(std::size_t pixel, Seen& out) const {
  if (now_.viewDepth[pixel] <= 0.0f) {
    return false;
  }
  const std::uint16_t object = now_.object[pixel];
  if (object >= pastFromNow_.size()) {
    return false;
  }
  const glm::vec4 p = pastFromNow_[object] * glm::vec4(now_.position[pixel], 1.0f);
  const glm::vec4 clip = past_.viewProjection * p;
  if (clip.w <= 0.0f) {
    return false;
  }
  out.u = (clip.x / clip.w * 0.5f + 0.5f) * static_cast<float>(past_.width);
  out.v = (clip.y / clip.w * 0.5f + 0.5f) * static_cast<float>(past_.height);
  out.expected = -(past_.view * p).z;
  return true;
}

bool Reprojector::sameSurface(std::size_t q, std::uint16_t object, float expected) const {
  const float seen = past_.viewDepth[q];
  return seen > 0.0f && past_.object[q] == object && std::abs(seen - expected) <= 0.02f * expected;
}

std::int32_t Reprojector::locate(std::size_t pixel) const {
  Seen s;
  if (!seenInPast(pixel, s)) {
    return -1;
  }
  if (!(s.u >= 0.0f && s.v >= 0.0f && s.u < static_cast<float>(past_.width) &&
        s.v < static_cast<float>(past_.height))) {
    return -1;
  }
  const auto q = static_cast<std::size_t>(static_cast<int>(s.v)) * static_cast<std::size_t>(past_.width) +
                 static_cast<std::size_t>(static_cast<int>(s.u));
  return sameSurface(q, now_.object[pixel], s.expected) ? static_cast<std::int32_t>(q) : -1;
}

bool Reprojector::footprint(std::size_t pixel, std::int32_t (&q)[4], float (&w)[4]) const {
  Seen s;
  if (!seenInPast(pixel, s)) {
    return false;
  }
  const float u = s.u - 0.5f;  // bilinear: from pixel centres
  const float v = s.v - 0.5f;
  const float x0 = std::floor(u);
  const float y0 = std::floor(v);
  if (!(x0 >= 0.0f && y0 >= 0.0f && x0 + 1.0f < static_cast<float>(past_.width) &&
        y0 + 1.0f < static_cast<float>(past_.height))) {
    return false;
  }
  const float tx = u - x0;
  const float ty = v - y0;
  const auto base = static_cast<std::size_t>(y0) * static_cast<std::size_t>(past_.width) + static_cast<std::size_t>(x0);
  const std::size_t at[4] = {base, base + 1, base + static_cast<std::size_t>(past_.width),
                             base + static_cast<std::size_t>(past_.width) + 1};
  const float weight[4] = {(1.0f - tx) * (1.0f - ty), tx * (1.0f - ty), (1.0f - tx) * ty, tx * ty};
  for (int k = 0; k < 4; ++k) {
    if (!sameSurface(at[k], now_.object[pixel], s.expected)) {
      return false;
    }
    q[k] = static_cast<std::int32_t>(at[k]);
    w[k] = weight[k];
  }
  return true;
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

bool MetricHistory::nearMover(const glm::vec3& p, const MetricFrame& f, float margin) const {
  for (const glm::vec4& s : f.moverSpheres) {
    if (glm::length(p - glm::vec3(s)) < s.w + margin) {
      return true;
    }
  }
  return false;
}

// The far and stable masks of the newest frame, and every mask's pixel count.
void MetricHistory::markStill(FrameMasks& m) const {
  const MetricFrame& now = frames_.back();
  const std::size_t n = now.viewDepth.size();
  m.farFromMovers.assign(n, 0);
  m.stable.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (m.geometry[i] == 0 || now.object[i] != 0 || m.ghost[i] != 0 || m.disoccluded[i] != 0) {
      continue;
    }
    // Far from every mover in each frame of the window; with no mover now, every such point.
    bool far = true;
    if (!now.moverSpheres.empty()) {
      for (const MetricFrame& f : frames_) {
        far = far && !nearMover(now.position[i], f, 2.0f * effectRadius_);
      }
      m.farFromMovers[i] = far ? 1 : 0;
    }
    m.stable[i] = now.exactMotion && far && m.previousFootprint[i].q[0] >= 0 ? 1 : 0;
  }
  m.ghostPixels = 0;
  m.disoccludedPixels = 0;
  m.farPixels = 0;
  m.stablePixels = 0;
  for (std::size_t i = 0; i < n; ++i) {
    m.ghostPixels += m.ghost[i];
    m.disoccludedPixels += m.disoccluded[i];
    m.farPixels += m.farFromMovers[i];
    m.stablePixels += m.stable[i];
  }
}

const FrameMasks& MetricHistory::push(MetricFrame frame) {
  if (frame.reset) {
    frames_.clear();
    lastAge_.clear();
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
  m.previousFootprint.assign(n, PreviousFootprint{});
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
          PreviousFootprint& fp = m.previousFootprint[i];
          if (now.exactMotion && q >= 0 && !reprojector.footprint(i, fp.q, fp.w)) {
            fp = PreviousFootprint{};
          }
        }
        if (q < 0) {
          m.disoccluded[i] = 1;
          continue;
        }
        if (now.object[i] == 0 && m.ghost[i] == 0 &&
            std::abs(now.reference.pixels[i] - past.reference.pixels[static_cast<std::size_t>(q)]) > threshold_ &&
            (nearMover(now.position[i], now, effectRadius_) || nearMover(now.position[i], past, effectRadius_))) {
          m.ghost[i] = 1;
        }
      }
    });
  }
  markStill(m);
  // Ages follow the previous-frame pixel: the previous frame's age there, plus one.
  std::vector<std::uint16_t> age(n, kBackgroundAge);
  for (std::size_t i = 0; i < n; ++i) {
    if (m.geometry[i] == 0) {
      continue;
    }
    const std::int32_t q = m.previous[i];
    const std::uint16_t before = q >= 0 && !lastAge_.empty() ? lastAge_[static_cast<std::size_t>(q)] : kBackgroundAge;
    age[i] = before == kBackgroundAge ? 0 : static_cast<std::uint16_t>(std::min<int>(before + 1, 0xFFFE));
  }
  m.age = age;
  lastAge_ = std::move(age);
  return m;
}

namespace {

// The mean of value(i) over the pixels i where valid(i); no value when there are none.
template <class Valid, class Value>
std::optional<double> meanWhere(std::size_t n, Valid valid, Value value) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (valid(i)) {
      sum += value(i);
      ++count;
    }
  }
  return count == 0 ? std::nullopt : std::optional<double>(sum / static_cast<double>(count));
}

double resampled(const Image& im, const PreviousFootprint& fp) {
  return static_cast<double>(fp.w[0]) * im.pixels[static_cast<std::size_t>(fp.q[0])] +
         static_cast<double>(fp.w[1]) * im.pixels[static_cast<std::size_t>(fp.q[1])] +
         static_cast<double>(fp.w[2]) * im.pixels[static_cast<std::size_t>(fp.q[2])] +
         static_cast<double>(fp.w[3]) * im.pixels[static_cast<std::size_t>(fp.q[3])];
}

}  // namespace

std::optional<double> referenceChange(const Image& ref, const Image& prevRef,
                                      const std::vector<std::int32_t>& previous) {
  return meanWhere(
      previous.size(), [&](std::size_t i) { return previous[i] >= 0; },
      [&](std::size_t i) {
        return std::abs(static_cast<double>(ref.pixels[i]) - prevRef.pixels[static_cast<std::size_t>(previous[i])]);
      });
}

std::optional<double> referenceChange(const Image& ref, const Image& prevRef,
                                      const std::vector<PreviousFootprint>& previous) {
  return meanWhere(
      previous.size(), [&](std::size_t i) { return previous[i].q[0] >= 0; },
      [&](std::size_t i) { return std::abs(static_cast<double>(ref.pixels[i]) - resampled(prevRef, previous[i])); });
}

std::optional<double> flickerResampled(const Image& ao, const Image& prevAo, const Image& ref, const Image& prevRef,
                                       const std::vector<PreviousFootprint>& previous) {
  return meanWhere(
      previous.size(), [&](std::size_t i) { return previous[i].q[0] >= 0; },
      [&](std::size_t i) {
        const double change = static_cast<double>(ao.pixels[i]) - resampled(prevAo, previous[i]);
        const double trueChange = static_cast<double>(ref.pixels[i]) - resampled(prevRef, previous[i]);
        return std::abs(change - trueChange);
      });
}

std::optional<double> flicker(const Image& ao, const Image& prevAo, const Image& ref, const Image& prevRef,
                              const std::vector<std::int32_t>& previous) {
  return meanWhere(
      previous.size(), [&](std::size_t i) { return previous[i] >= 0; },
      [&](std::size_t i) {
        const auto q = static_cast<std::size_t>(previous[i]);
        const double change = static_cast<double>(ao.pixels[i]) - prevAo.pixels[q];
        const double trueChange = static_cast<double>(ref.pixels[i]) - prevRef.pixels[q];
        return std::abs(change - trueChange);
      });
}

std::optional<double> stability(const Image& ao, const Image& prevAo, const std::vector<PreviousFootprint>& previous,
                                const std::vector<std::uint8_t>& stable) {
  if (stable.size() != ao.pixels.size() || previous.size() != ao.pixels.size() ||
      prevAo.pixels.size() != ao.pixels.size()) {
    return std::nullopt;
  }
  return meanWhere(
      stable.size(), [&](std::size_t i) { return stable[i] != 0 && previous[i].q[0] >= 0; },
      [&](std::size_t i) { return std::abs(static_cast<double>(ao.pixels[i]) - resampled(prevAo, previous[i])); });
}

std::optional<double> YoungError::rmse(int age) const {
  double sq = 0.0;
  std::size_t n = 0;
  for (int a = 0; a < kAges; ++a) {
    if (age < 0 || a == age) {
      sq += squared[a];
      n += pixels[a];
    }
  }
  if (n == 0) {
    return std::nullopt;
  }
  return std::sqrt(sq / static_cast<double>(n));
}

YoungError& YoungError::operator+=(const YoungError& o) {
  for (int a = 0; a < kAges; ++a) {
    squared[a] += o.squared[a];
    pixels[a] += o.pixels[a];
  }
  return *this;
}

YoungError youngError(const Image& ao, const Image& target, const std::vector<std::uint16_t>& age) {
  YoungError e;
  if (age.size() != ao.pixels.size() || target.pixels.size() != ao.pixels.size()) {
    return e;
  }
  for (std::size_t i = 0; i < age.size(); ++i) {
    if (age[i] < YoungError::kAges) {
      const double d = static_cast<double>(ao.pixels[i]) - target.pixels[i];
      e.squared[age[i]] += d * d;
      ++e.pixels[age[i]];
    }
  }
  return e;
}

void ConvergenceCurve::startShot() {
  shots_.emplace_back();
  tracks_.clear();
}

void ConvergenceCurve::add(const Image& ao, const Image& reference, const FrameMasks& masks, const Image* raw) {
  haveRaw_ = raw != nullptr;
  record(&ao, &reference, masks, raw);
}

void ConvergenceCurve::follow(const FrameMasks& masks) { record(nullptr, nullptr, masks, nullptr); }

void ConvergenceCurve::record(const Image* ao, const Image* reference, const FrameMasks& masks, const Image* raw) {
  if (shots_.empty()) {
    startShot();
  }
  constexpr std::uint8_t kEveryAge = 0x3F;
  constexpr std::uint8_t kLagAges = (1 << 3) | (1 << 5);  // ages 4 and 16
  Bins& shot = shots_.back();
  const bool scored = ao != nullptr && reference != nullptr;
  const std::size_t n = masks.age.size();
  std::vector<Track> now(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t a = masks.age[i];
    if (a == kBackgroundAge || a > kMaxAge) {
      continue;
    }
    const float e = scored ? ao->pixels[i] - reference->pixels[i] : 0.0f;
    const float er = scored && raw != nullptr ? raw->pixels[i] - reference->pixels[i] : 0.0f;
    if (a == 0) {
      now[i].error[0] = e;
      now[i].rawError[0] = er;
      now[i].have = scored ? 1 : 0;
      continue;
    }
    const std::int32_t q = masks.previous[i];
    if (q < 0 || static_cast<std::size_t>(q) >= tracks_.size()) {
      continue;  // cannot happen with a consistent age; nothing to follow
    }
    Track& t = now[i];
    t = tracks_[static_cast<std::size_t>(q)];
    for (int k = 1; k < 6; ++k) {
      if (kAges[k] == a && scored) {
        t.error[k] = e;
        t.rawError[k] = er;
        t.have = static_cast<std::uint8_t>(t.have | (1 << k));
      }
    }
    if (a != kMaxAge) {
      continue;
    }
    if (t.have == kEveryAge) {
      for (Bins* b : {&all_, &shot}) {
        for (int k = 0; k < 6; ++k) {
          b->squared[k] += static_cast<double>(t.error[k]) * t.error[k];
          b->rawSquared[k] += static_cast<double>(t.rawError[k]) * t.rawError[k];
        }
        b->count += 1.0;
      }
    }
    if ((t.have & kLagAges) == kLagAges) {
      lag_.squared4 += static_cast<double>(t.error[3]) * t.error[3];
      lag_.squared16 += static_cast<double>(t.error[5]) * t.error[5];
      lag_.rawSquared4 += static_cast<double>(t.rawError[3]) * t.rawError[3];
      lag_.rawSquared16 += static_cast<double>(t.rawError[5]) * t.rawError[5];
      lag_.count += 1.0;
    }
  }
  tracks_ = std::move(now);
}

std::vector<std::optional<double>> ConvergenceCurve::curve() const {
  std::vector<std::optional<double>> c;
  for (int k = 0; k < 6; ++k) {
    c.push_back(all_.count > 0.0 ? std::optional<double>(std::sqrt(all_.squared[k] / all_.count)) : std::nullopt);
  }
  return c;
}

std::optional<double> ConvergenceCurve::gain() const {
  if (all_.count <= 0.0 || all_.squared[0] <= 0.0) {
    return std::nullopt;
  }
  return 1.0 - std::sqrt(all_.squared[5] / all_.squared[0]);
}

std::optional<double> ConvergenceCurve::halfLifeOf(const Bins& b) {
  if (b.count <= 0.0 || b.squared[0] <= 0.0) {
    return std::nullopt;
  }
  double e[6];
  for (int k = 0; k < 6; ++k) {
    e[k] = std::sqrt(b.squared[k] / b.count);
  }
  if (1.0 - e[5] / e[0] < 0.1) {
    return std::nullopt;
  }
  const double target = 0.5 * (e[0] - e[5]);
  for (int k = 1; k < 6; ++k) {
    const double before = e[k - 1] - e[5];
    const double excess = e[k] - e[5];
    if (excess <= target) {
      const double t = before > excess ? (before - target) / (before - excess) : 1.0;
      return kAges[k - 1] + t * (kAges[k] - kAges[k - 1]);
    }
  }
  return static_cast<double>(kMaxAge);
}

std::optional<double> ConvergenceCurve::halfLife() const { return halfLifeOf(all_); }

std::optional<double> ConvergenceCurve::lag() const {
  const LagBins& b = lag_;
  if (!haveRaw_ || b.count <= 0.0 || b.squared4 <= 0.0 || b.rawSquared4 <= 0.0) {
    return std::nullopt;
  }
  return std::sqrt(b.squared16 / b.squared4) - std::sqrt(b.rawSquared16 / b.rawSquared4);
}

std::vector<std::optional<double>> ConvergenceCurve::halfLifePerShot() const {
  std::vector<std::optional<double>> out;
  for (const Bins& b : shots_) {
    out.push_back(halfLifeOf(b));
  }
  return out;
}

}  // namespace tsao::harness
