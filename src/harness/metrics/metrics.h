// Quality metrics of the harness: error against references, flicker, ghosting, disocclusion
// error, convergence. Definitions (formula, masks, frames): docs/METRICS.md.
#ifndef TSAO_HARNESS_METRICS_H
#define TSAO_HARNESS_METRICS_H

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "tsao/cpu.h"

namespace tsao::harness {

struct GBuffer;

// Root-mean-square difference over pixels where mask is non-zero (all pixels when mask is
// empty). Returns 0 when no pixel is selected.
double rmse(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask = {});

// The same, but "no value" when no pixel is selected.
std::optional<double> maskedRmse(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask);
// The mean angle in degrees between unit vectors a[i] and b[i] where mask[i] != 0 (the bent-normal
// metrics: the surface normal, or an estimate, against the ray-traced bent normal); none
// without such pixels or when the sizes differ.
std::optional<double> meanAngleDegrees(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b,
                                       const std::vector<std::uint8_t>& mask);

// Mean of 1 - ao over the pixels where mask is non-zero: how much an AO image darkens. Flicker
// and ghosting scale with it, so comparisons across intensities divide by it. No value when no
// pixel is selected.
std::optional<double> meanDarkening(const Image& ao, const std::vector<std::uint8_t>& mask);

// The mask of pixels that hold geometry (hardware depth differs from the far value).
std::vector<std::uint8_t> geometryMask(const std::vector<float>& depth, float farDepth);

// Pixels where an object just passed, for a fixed camera: the reference changed by more than
// `threshold` against any of the previous `window` references (oldest first in `history`, the
// current one last), excluding pixels on moving objects and background. MetricHistory's ghost
// mask is the general form (any camera, exact motion).
std::vector<std::uint8_t> trailMask(const std::vector<Image>& history, const std::vector<std::uint8_t>& moving,
                                    const std::vector<std::uint8_t>& geometry, int window = 8, float threshold = 0.05f);

// One frame as the metrics see it: where each pixel's surface is in the world, which object it
// belongs to, and the converged reference. Built from the G-buffer: with exact scene motion
// when the source has a scene, else (a capture) from its motion vectors and moving mask.
struct MetricFrame {
  int width = 0;
  int height = 0;
  bool reset = false;  // first frame or a cut: earlier frames are not followed
  glm::mat4 view{1.0f};
  glm::mat4 viewProjection{1.0f};
  std::vector<float> viewDepth;            // camera distance; 0 for background
  std::vector<glm::vec3> position;         // world-space surface point
  std::vector<std::uint16_t> object;       // 0: static; i + 1: mover i
  std::vector<glm::mat4> moverTransforms;  // object to world, per mover
  std::vector<glm::vec4> moverSpheres;     // world bounding sphere (centre, radius), per mover
  Image reference;                         // converged reference AO
  bool exactMotion = true;                 // false: follow `motion` (a capture)
  std::vector<glm::vec2> motion;           // uv_prev - uv (motion mode only)
  std::vector<std::uint8_t> moving;        // moving mask (motion mode only)
};

// `exactMotion`: the G-buffer comes from a scene (positions, object ids, mover transforms).
MetricFrame metricFrameOf(const GBuffer& gb, const Image& reference, bool exactMotion = true);

// Follows the surface points of frame `now` back to frame `past`.
class Reprojector {
 public:
  Reprojector(const MetricFrame& now, const MetricFrame& past);
  // The pixel of `past` that showed the surface at `pixel` of `now`: -1 when that point was
  // outside the view, or hidden (the nearest pixel's camera distance differs by more than 2%
  // or shows another object), or `pixel` is background.
  std::int32_t locate(std::size_t pixel) const;
  // The same by `now`'s motion vectors, for frames without exact motion (`past` must be the
  // frame just before `now`): a static pixel must land where `past` saw its world point at
  // the expected distance (2%), a moving one on a moving pixel within 5% of its distance.
  std::int32_t locateByMotion(std::size_t pixel) const;
  // The four pixels of `past` around the exact point where it saw the surface at `pixel` of
  // `now`, with their bilinear weights (pixel centres at +0.5): false unless all four show
  // the same object at the expected camera distance (2%), so that resampling them stays on
  // the surface. Exact motion only.
  bool footprint(std::size_t pixel, std::int32_t (&q)[4], float (&w)[4]) const;

 private:
  // Where `past` saw the surface at `pixel` of `now`: its position in pixels (centres at +0.5)
  // and its expected camera distance there. False for background, an unknown object, or a
  // point behind the past camera.
  struct Seen {
    float u = 0.0f;
    float v = 0.0f;
    float expected = 0.0f;
  };
  bool seenInPast(std::size_t pixel, Seen& out) const;
  // Whether pixel q of `past` shows the same object at the expected distance (2%).
  bool sameSurface(std::size_t q, std::uint16_t object, float expected) const;
  const MetricFrame& now_;
  const MetricFrame& past_;
  std::vector<glm::mat4> pastFromNow_;  // per object id: world now -> world then
};

// Where a surface point was in the previous frame, as four pixels and bilinear weights.
struct PreviousFootprint {
  std::int32_t q[4] = {-1, -1, -1, -1};  // q[0] < 0: not resampled (see Reprojector::footprint)
  float w[4] = {0.0f, 0.0f, 0.0f, 0.0f};
};

// The per-frame masks shared by every configuration.
struct FrameMasks {
  std::vector<std::uint8_t> geometry;
  std::vector<std::int32_t> previous;  // pixel in the previous frame, -1 where not valid in both
  // The same point resampled: the previous frame's four pixels around it (exact motion only;
  // q[0] < 0 where they do not all show the surface, and for captures).
  std::vector<PreviousFootprint> previousFootprint;
  std::vector<std::uint8_t> ghost;        // static surface whose reference changed because an object moved
  std::vector<std::uint8_t> disoccluded;  // hidden or outside the view in one of the last frames
  // Frames each pixel's surface has been followed without a break: 0 on the frame it appears
  // (frame 0, a cut, or not visible in the previous frame), +1 each frame it stays visible.
  // kBackgroundAge on background.
  std::vector<std::uint16_t> age;
  // Static surface out of every mover's reach: more than twice the effect radius from each
  // mover's bounding sphere in this frame and in each frame of the window, and neither ghost
  // nor disoccluded. Its history is as good as a still scene's, so history rejected there is
  // rejected for nothing. Empty (no pixel) in frames without movers and in captures, which
  // have no mover spheres.
  std::vector<std::uint8_t> farFromMovers;
  // Static surface whose shading a viewer expects to hold still: static geometry seen in every
  // frame of the window (not disoccluded), neither ghost nor within twice the effect radius of a
  // mover in any of those frames, and resampled in the previous frame (previousFootprint). In
  // frames without movers every such static point counts. Empty for captures (no footprint).
  std::vector<std::uint8_t> stable;
  std::size_t ghostPixels = 0;
  std::size_t disoccludedPixels = 0;
  std::size_t farPixels = 0;
  std::size_t stablePixels = 0;
};

constexpr std::uint16_t kBackgroundAge = 0xFFFF;

// Keeps the last `window` frames (never across a reset) and derives each new frame's masks.
class MetricHistory {
 public:
  // effectRadius: a static point counts as near a mover within this distance of its bounding
  // sphere. window: frames looked back. threshold: reference change that marks a ghost pixel.
  explicit MetricHistory(float effectRadius, int window = 8, float threshold = 0.05f);
  const FrameMasks& push(MetricFrame frame);
  const MetricFrame& current() const { return frames_.back(); }
  // The previous frame, or null after a reset.
  const MetricFrame* previous() const { return frames_.size() >= 2 ? &frames_[frames_.size() - 2] : nullptr; }

 private:
  bool nearMover(const glm::vec3& p, const MetricFrame& f, float margin) const;
  void markStill(FrameMasks& m) const;
  float effectRadius_;
  int window_;
  float threshold_;
  std::deque<MetricFrame> frames_;
  FrameMasks masks_;
  std::vector<std::uint16_t> lastAge_;  // the previous frame's ages (empty after a reset)
};

// Mean over pixels with previous[i] >= 0 of |ref_t - ref_t-1|, the previous frame's value taken
// at previous[i]: how much the converged reference itself changes at a followed surface point
// from one frame to the next. A history can only be as right as the past frames' references
// are like this one's; no value when no pixel is valid in both frames.
std::optional<double> referenceChange(const Image& ref, const Image& prevRef,
                                      const std::vector<std::int32_t>& previous);
// The same with the previous frame resampled at the exact point (PreviousFootprint).
std::optional<double> referenceChange(const Image& ref, const Image& prevRef,
                                      const std::vector<PreviousFootprint>& previous);

// flicker() with the previous frame's values resampled at the exact point the surface was at
// (bilinear over FrameMasks::previousFootprint) instead of taken at the nearest pixel. The
// nearest pixel is up to half a pixel off, so under a moving camera any output that is not the
// reference itself differs from it there by the reference's own gradient: a floor that no
// filter can pass (docs/METRICS.md, "Flicker under motion").
std::optional<double> flickerResampled(const Image& ao, const Image& prevAo, const Image& ref, const Image& prevRef,
                                       const std::vector<PreviousFootprint>& previous);

// Mean over pixels with previous[i] >= 0 of |(ao_t - ao_t-1) - (ref_t - ref_t-1)|, the previous
// frame's values taken at previous[i]. No value when no pixel is valid in both frames.
std::optional<double> flicker(const Image& ao, const Image& prevAo, const Image& ref, const Image& prevRef,
                              const std::vector<std::int32_t>& previous);

// Stability: mean over FrameMasks::stable of |ao_t - ao_t-1|, the previous output resampled at
// the exact point (bilinear over previousFootprint). The ray-traced truth of a static point does
// not change as the camera moves, so its floor is 0; unlike flicker it does not subtract the
// reference's own change, which the viewer sees as change too (docs/METRICS.md, "Stability").
// No value when no pixel is stable.
std::optional<double> stability(const Image& ao, const Image& prevAo, const std::vector<PreviousFootprint>& previous,
                                const std::vector<std::uint8_t>& stable);

// The squared error of one frame's young pixels, those whose surface has been followed for
// 0, 1 or 2 frames (FrameMasks::age): what a pan or a disocclusion shows before the history
// has filled. Pooled over frames by pixel count (YoungErrorSum).
struct YoungError {
  static constexpr int kAges = 3;
  double squared[kAges] = {};
  std::size_t pixels[kAges] = {};
  // RMSE at one age, or over ages 0..kAges-1 (age < 0); no value without pixels.
  std::optional<double> rmse(int age = -1) const;
  YoungError& operator+=(const YoungError& o);
};
// Against `target` (the converged reference or the ray-traced truth).
YoungError youngError(const Image& ao, const Image& target, const std::vector<std::uint16_t>& age);

// How fast a configuration's error falls once a surface appears (after a cut or a
// disocclusion): each surface point is followed from the frame it appears (age 0,
// FrameMasks::age) for kMaxAge frames, its error against the converged reference kept at
// ages 0, 1, 2, 4, 8 and 16; the points that stay visible that long form the cohort whose RMSE
// at each age is the curve. Following the same points removes what differs between new pixels
// and old ones (silhouettes, screen edges), so a configuration without history gives a flat
// curve (docs/METRICS.md).
class ConvergenceCurve {
 public:
  static constexpr int kMaxAge = 16;
  static constexpr int kAges[6] = {0, 1, 2, 4, 8, 16};
  // Starts a new shot (a reset): later frames also count towards its own curve.
  void startShot();
  // Adds one frame: the output AO, the reference, the masks (ages and previous pixels), and
  // optionally the single-frame (raw) AO, whose error on the same cohort is the no-history
  // baseline of lag().
  void add(const Image& ao, const Image& reference, const FrameMasks& masks, const Image* raw = nullptr);
  // A frame without the target (the ray-traced truth on a frame it is not traced): the points
  // are followed, nothing is recorded at their ages. A point counts in the curve only when it
  // was scored at every age of kAges, and in lag() when it was at ages 4 and 16.
  void follow(const FrameMasks& masks);
  // The cohort's RMSE at each of kAges; no value before any point has reached kMaxAge.
  std::vector<std::optional<double>> curve() const;
  // 1 - E(16) / E(0): the share of a new surface's first-frame error that history removes
  // (about 0 without history).
  std::optional<double> gain() const;
  // The half-life of the excess E(a) - E(16): the age (interpolated between kAges) where it
  // falls to half its value at age 0. No value when the gain is under 0.1 (the error does not
  // fall: nothing converges) or no point reached age 16.
  std::optional<double> halfLife() const;
  std::vector<std::optional<double>> halfLifePerShot() const;
  // Lag: how much more the cohort's error grows from age 4 to age 16 than the single-frame
  // estimate's does on the same points, E(16) / E(4) - E_raw(16) / E_raw(4). A history that
  // keeps up with what it averages stays at or below 0 (its error falls or holds as the points
  // age); one that falls behind a changing reference (a moving camera, a moving shadow) is
  // above 0. The raw ratio removes what the points' own content does as they age (they move
  // toward the screen's edge, say). No value without raw AO or before a point reached age 16.
  std::optional<double> lag() const;
  // Points that completed the 16 frames.
  double cohort() const { return all_.count; }

 private:
  struct Bins {
    double squared[6] = {};
    double rawSquared[6] = {};
    double count = 0;
  };
  struct Track {
    float error[6];
    float rawError[6];
    std::uint8_t have;  // bit k: scored at age kAges[k]
  };
  // The squared errors at ages 4 and 16 of the points scored at both (lag()).
  struct LagBins {
    double squared4 = 0.0;
    double squared16 = 0.0;
    double rawSquared4 = 0.0;
    double rawSquared16 = 0.0;
    double count = 0.0;
  };
  void record(const Image* ao, const Image* reference, const FrameMasks& masks, const Image* raw);
  bool haveRaw_ = false;
  LagBins lag_;
  static std::optional<double> halfLifeOf(const Bins& b);
  Bins all_;
  std::vector<Bins> shots_;
  std::vector<Track> tracks_;  // per pixel of the last frame
};

}  // namespace tsao::harness

#endif
