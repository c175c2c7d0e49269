// The quality harness: ray-traced ground truth against closed forms, metrics on synthetic
// sequences with known answers, and the GIF encoder against a decoder.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <stb/stb_image.h>
#include <glm/gtc/matrix_transform.hpp>

#include "harness/io/image_io.h"
#include "harness/io/progress.h"
#include "harness/metrics/metrics.h"
#include "harness/run/run.h"
#include "harness/run/tune.h"
#include "harness/scene/gbuffer.h"
#include "metric_frames.h"

namespace tsao::harness {
namespace {

// A floor (top face at y = 0) meeting a wall (face at x = 0, facing -x), both far larger than
// the ray length.
Scene cornerScene() {
  Scene s;
  s.name = "corner-analytic";
  s.staticMesh.addBox({-50.0f, -1.0f, -50.0f}, {50.0f, 0.0f, 50.0f});
  s.staticMesh.addBox({0.0f, 0.0f, -50.0f}, {1.0f, 50.0f, 50.0f});
  return s;
}

// A floor point at distance d from the wall, rays of length R: a cosine-weighted direction's
// (x, z) is uniform on the unit disk, and it hits the wall within R when x > a = d / R. So the
// occluded fraction is the disk segment's area over pi.
double cornerVisibility(double a) { return 1.0 - (std::acos(a) - a * std::sqrt(1.0 - a * a)) / std::numbers::pi; }

// The obscurance variant: a direction with x > a hits at t = d / x, so t^2 / R^2 = a^2 / x^2;
// integrate the falloff (1 - a^2 / x^2)^3 over the segment (midpoint rule, 20000 strips).
double cornerObscurance(double a) {
  const int n = 20000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = a + (1.0 - a) * (i + 0.5) / n;
    const double f = 1.0 - a * a / (x * x);
    sum += 2.0 * std::sqrt(1.0 - x * x) * f * f * f * (1.0 - a) / n;
  }
  return 1.0 - sum / std::numbers::pi;
}

TEST(GroundTruth, InnerCornerMatchesTheClosedFormWithinItsStatedError) {
  GBufferSource source(cornerScene(), DepthConvention::Standard);
  const float radius = 1.0f;
  std::vector<glm::vec3> points;
  std::vector<glm::vec3> normals;
  const double distances[] = {0.05, 0.2, 0.45, 0.8, 3.0};
  for (double d : distances) {
    points.emplace_back(-static_cast<float>(d), 0.0f, 0.0f);
    normals.emplace_back(0.0f, 1.0f, 0.0f);
  }
  std::vector<glm::vec4> v;
  source.traceAtPoints(points, normals, {radius, 4096}, v);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double a = std::min(1.0, distances[i] / radius);
    const double vis = cornerVisibility(a);
    const double obs = cornerObscurance(a);
    SCOPED_TRACE(testing::Message() << "distance " << distances[i]);
    if (a >= 1.0) {  // the wall is out of reach: nothing is hit, and the estimate knows it is exact
      EXPECT_EQ(v[i].x, 1.0f);
      EXPECT_EQ(v[i].y, 1.0f);
      EXPECT_EQ(v[i].z, 0.0f);
      continue;
    }
    EXPECT_GT(v[i].z, 0.0f);
    EXPECT_NEAR(v[i].x, vis, 3.0 * v[i].z + 1e-4);
    EXPECT_NEAR(v[i].y, obs, 3.0 * v[i].w + 1e-4);
    EXPECT_LT(v[i].y, 1.0f);
    EXPECT_GT(v[i].y, v[i].x);  // the falloff weighs far hits less than full occlusion
  }
}

TEST(GroundTruth, ErrorShrinksWithMoreRaysAndRepeatsExactly) {
  GBufferSource source(cornerScene(), DepthConvention::Standard);
  const std::vector<glm::vec3> p = {{-0.3f, 0.0f, 0.0f}};
  const std::vector<glm::vec3> n = {{0.0f, 1.0f, 0.0f}};
  std::vector<glm::vec4> few, many, again;
  source.traceAtPoints(p, n, {1.0f, 256}, few);
  source.traceAtPoints(p, n, {1.0f, 4096}, many);
  source.traceAtPoints(p, n, {1.0f, 4096}, again);
  EXPECT_NEAR(many[0].z / few[0].z, 0.25, 0.03);  // 1 / sqrt(16)
  EXPECT_EQ(many[0], again[0]);
}

// Embree's stream path and its 8-wide packets trace the same rays (TracePath): the truth must
// not depend on which one the harness uses. Hit distances may differ in the last bits between
// the two kernels, so obscurance is compared to 1e-5; a ray's hit or miss can flip only where it
// grazes an edge, which moves a pixel's visibility by 1/256 per ray.
TEST(GroundTruth, StreamAndPacketPathsTraceTheSameTruth) {
  GBufferSource source(builtinScene(), DepthConvention::Standard);
  GBuffer gb;
  source.render(30, 96, 54, gb);
  TruthOptions packets{1.0f, 256};
  TruthOptions stream = packets;
  stream.path = TracePath::Stream;
  TruthImages a, b;
  source.traceGroundTruth(gb, packets, a);
  source.traceGroundTruth(gb, stream, b);
  int occluded = 0;
  int differing = 0;
  double worstObscurance = 0.0;
  for (std::size_t i = 0; i < a.visibility.pixels.size(); ++i) {
    occluded += a.visibility.pixels[i] < 1.0f ? 1 : 0;
    differing += a.visibility.pixels[i] != b.visibility.pixels[i] ? 1 : 0;
    EXPECT_LE(std::abs(a.visibility.pixels[i] - b.visibility.pixels[i]), 2.0f / 256.0f) << "pixel " << i;
    worstObscurance =
        std::max(worstObscurance, static_cast<double>(std::abs(a.obscurance.pixels[i] - b.obscurance.pixels[i])));
  }
  EXPECT_GT(occluded, 1000);  // the frame has occlusion to disagree about
  EXPECT_LE(differing, static_cast<int>(a.visibility.pixels.size() / 100));
  EXPECT_LT(worstObscurance, 2.0 / 256.0);

  const TraceRates rates = source.measureTracePaths(gb, packets);
  int foreground = 0;
  for (float d : gb.viewDepth) {
    foreground += d > 0.0f ? 1 : 0;
  }
  EXPECT_EQ(rates.rays, 256.0 * foreground);
  EXPECT_GT(rates.packet8, 0.0);
  EXPECT_GT(rates.stream, 0.0);
}

// --- Metrics on synthetic frames (metric_frames.h).
using test::filled;
using test::kH;
using test::kW;
using test::wallFrame;

TEST(Metrics, AnUnchangingImageHasZeroFlickerAndAnAlternatingOneItsAmplitude) {
  MetricHistory history(1.0f);
  history.push(wallFrame(true));
  const FrameMasks& m = history.push(wallFrame(false));
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> noise(0.3f, 0.9f);
  Image still = filled(0.0f);
  for (float& v : still.pixels) {
    v = noise(rng);
  }
  const Image ref = history.current().reference;
  const auto same = flicker(still, still, ref, history.previous()->reference, m.previous);
  ASSERT_TRUE(same.has_value());
  EXPECT_EQ(*same, 0.0);
  // Every pixel swings by 0.2 between the frames while the truth stays: flicker 0.2.
  Image up = still;
  Image down = still;
  for (std::size_t i = 0; i < up.pixels.size(); ++i) {
    up.pixels[i] += 0.1f;
    down.pixels[i] -= 0.1f;
  }
  EXPECT_NEAR(*flicker(up, down, ref, ref, m.previous), 0.2, 1e-6);
  // A change the reference makes too is not flicker.
  EXPECT_NEAR(*flicker(up, down, up, down, m.previous), 0.0, 1e-6);
}

TEST(Metrics, AConstantOffsetHasThatRmseAndAnEmptyMaskHasNone) {
  const Image ref = filled(0.6f);
  const Image off = filled(0.7f);
  std::vector<std::uint8_t> all(ref.pixels.size(), 1);
  EXPECT_NEAR(*maskedRmse(off, ref, all), 0.1, 1e-6);
  EXPECT_FALSE(maskedRmse(off, ref, std::vector<std::uint8_t>(ref.pixels.size(), 0)).has_value());
}

// A dark blob (an occluder's shadow) slides along the wall 2 px a frame; the output lags it.
TEST(Metrics, ATrailingBlobGhostsOnlyWhereItTrails) {
  const int blobRadius = 4;
  auto blobFrame = [&](int t) {
    MetricFrame f = wallFrame(t == 0);
    const int cx = 8 + 2 * t;
    const int cy = 12;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= blobRadius * blobRadius) {
          f.reference.at(x, y) = 0.4f;
        }
      }
    }
    f.moverSpheres = {glm::vec4(f.position[static_cast<std::size_t>(cy * kW + cx)] + glm::vec3(0, 0, 0.5f), 1.0f)};
    return f;
  };
  MetricHistory history(1.0f);
  double ghostWithTrail = 0.0;
  for (int t = 0; t < 14; ++t) {
    const FrameMasks& m = history.push(blobFrame(t));
    const Image& ref = history.current().reference;
    // The output still shows the blob where it was 3 frames ago.
    Image lagging = ref;
    const int lagX = 8 + 2 * std::max(0, t - 3);
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        if ((x - lagX) * (x - lagX) + (y - 12) * (y - 12) <= blobRadius * blobRadius) {
          lagging.at(x, y) = 0.4f;
        }
      }
    }
    // A wrong patch far from the blob's path changes nothing.
    Image laggingPlusFar = lagging;
    for (int y = 28; y < 32; ++y) {
      for (int x = 0; x < 8; ++x) {
        laggingPlusFar.at(x, y) = 1.0f;
      }
    }
    if (t == 0) {
      EXPECT_EQ(m.ghostPixels, 0u);
      continue;
    }
    ASSERT_GT(m.ghostPixels, 0u) << t;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        if (m.ghost[static_cast<std::size_t>(y * kW + x)] != 0) {
          EXPECT_LE(std::abs(y - 12), blobRadius) << "ghost pixel off the blob's path at " << x << "," << y;
        }
      }
    }
    EXPECT_EQ(*maskedRmse(ref, ref, m.ghost), 0.0);
    const double g = *maskedRmse(lagging, ref, m.ghost);
    EXPECT_EQ(g, *maskedRmse(laggingPlusFar, ref, m.ghost));
    if (t >= 3) {
      EXPECT_GT(g, 0.05) << t;
    }
    ghostWithTrail += g;
  }
  EXPECT_GT(ghostWithTrail, 0.0);
}

TEST(Metrics, ANearerBlobThatIsNotNearAMoverIsNotGhosting) {
  MetricHistory history(1.0f);
  history.push(wallFrame(true));
  MetricFrame changed = wallFrame(false);
  std::fill(changed.reference.pixels.begin(), changed.reference.pixels.end(), 0.5f);  // big change, no mover
  const FrameMasks& m = history.push(std::move(changed));
  EXPECT_EQ(m.ghostPixels, 0u);
  EXPECT_EQ(m.disoccludedPixels, 0u);
}

// A panel (object 1, 2 world units in front of the wall) slides right 2 px a frame and
// uncovers the wall behind it.
TEST(Metrics, WallUncoveredWithinEightFramesIsDisoccluded) {
  const int x0 = 4;
  const int panel = 10;
  auto frameAt = [&](int t) {
    MetricFrame f = wallFrame(t == 0);
    const glm::mat4 move = glm::translate(glm::mat4(1.0f), glm::vec3(0.5f * static_cast<float>(t), 0.0f, 0.0f));
    f.moverTransforms = {move};
    for (int y = 0; y < kH; ++y) {
      for (int x = x0 + 2 * t; x < x0 + 2 * t + panel && x < kW; ++x) {
        const auto i = static_cast<std::size_t>(y * kW + x);
        f.viewDepth[i] = 3.0f;
        f.object[i] = 1;
        f.position[i].z = -3.0f;
      }
    }
    return f;
  };
  MetricHistory history(1.0f);
  for (int t = 0; t <= 12; ++t) {
    const FrameMasks& m = history.push(frameAt(t));
    if (t < 10) {
      continue;
    }
    for (int x = 0; x < kW; ++x) {
      const auto i = static_cast<std::size_t>(5 * kW + x);
      const bool onPanel = x >= x0 + 2 * t && x < x0 + 2 * t + panel;
      const bool uncoveredRecently = x >= x0 + 2 * t - 16 && x < x0 + 2 * t;
      EXPECT_EQ(m.disoccluded[i] != 0, !onPanel && uncoveredRecently) << "frame " << t << " column " << x;
      if (!onPanel && !uncoveredRecently) {
        EXPECT_GE(m.previous[i], 0) << "column " << x;
      }
      // Age: frames since the wall there was uncovered (at frame (x - x0) / 2 + 1); since frame
      // 0 on the panel and where it has not been (left of its start, ahead of it).
      const bool neverCovered = x < x0 || x >= x0 + 2 * t + panel;
      const int expectedAge = onPanel || neverCovered ? t : t - ((x - x0) / 2 + 1);
      EXPECT_EQ(m.age[i], expectedAge) << "frame " << t << " column " << x;
    }
  }
}

// Points followed from the frame they appear: a configuration whose error there halves every
// frame converges with a half-life of one frame; one whose error stays where it started does
// not converge at all.
TEST(Metrics, ConvergenceSeparatesAConfigurationThatConvergesFromOneThatDoesNot) {
  const int n = 64;
  Image ref;
  ref.resize(n, 1);
  FrameMasks masks;
  masks.age.assign(n, 0);
  masks.previous.assign(n, -1);
  ConvergenceCurve converging;
  ConvergenceCurve flat;
  for (int shot = 0; shot < 2; ++shot) {
    converging.startShot();
    flat.startShot();
    for (int a = 0; a <= 20; ++a) {  // a still view: every point stays where it is
      for (int i = 0; i < n; ++i) {
        masks.age[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(a);
        masks.previous[static_cast<std::size_t>(i)] = a == 0 ? -1 : i;
      }
      Image ao = ref;
      Image same = ref;
      for (int i = 0; i < n; ++i) {
        const float sign = i % 2 == 0 ? 1.0f : -1.0f;  // errors of both signs: RMSE as stated
        ao.pixels[static_cast<std::size_t>(i)] += sign * (0.02f + 0.2f * std::pow(0.5f, static_cast<float>(a)));
        same.pixels[static_cast<std::size_t>(i)] += sign * 0.1f;
      }
      converging.add(ao, ref, masks);
      flat.add(same, ref, masks);
    }
  }
  EXPECT_EQ(converging.cohort(), 2.0 * n);  // every point of both shots reached age 16
  // E(0) = 0.22, E(1) = 0.12, E(16) = 0.02 (and 3e-6): the excess halves each frame.
  ASSERT_TRUE(converging.halfLife().has_value());
  EXPECT_NEAR(*converging.halfLife(), 1.0, 0.01);
  EXPECT_NEAR(*converging.gain(), 1.0 - 0.02 / 0.22, 0.002);
  EXPECT_NEAR(*converging.curve()[1], 0.12, 1e-6);
  ASSERT_EQ(converging.halfLifePerShot().size(), 2u);
  EXPECT_NEAR(*converging.halfLifePerShot()[1], 1.0, 0.01);
  EXPECT_FALSE(flat.halfLife().has_value());
  EXPECT_NEAR(*flat.gain(), 0.0, 1e-6);
  // A point that disappears before age 16 is not part of the cohort.
  ConvergenceCurve broken;
  for (int a = 0; a <= 20; ++a) {
    for (int i = 0; i < n; ++i) {
      masks.age[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(a % 10);
      masks.previous[static_cast<std::size_t>(i)] = a % 10 == 0 ? -1 : i;
    }
    broken.add(ref, ref, masks);
  }
  EXPECT_EQ(broken.cohort(), 0.0);
  EXPECT_FALSE(broken.curve()[0].has_value());
}

// Lag and convergence answer different questions, so they must separate three filters on the
// same points under a reference that drifts (as a moving camera's screen-space reference does,
// 0.004 a frame on the hall): a running mean of everything it saw (its error grows with age:
// lag), one that follows the reference while its noise halves every frame (converges, no lag),
// and the single-frame estimate itself (no history: neither).
TEST(Metrics, LagSeparatesAHistoryThatFallsBehindFromOneThatConverges) {
  const int n = 64;
  FrameMasks masks;
  masks.age.assign(n, 0);
  masks.previous.assign(n, -1);
  ConvergenceCurve lagging;
  ConvergenceCurve following;
  ConvergenceCurve single;
  // The running mean scored on every 4th frame (the truth of `--truth-every 4`), and on every
  // 8th, which never scores a point at age 4.
  ConvergenceCurve every4;
  ConvergenceCurve every8;
  Image ref;
  ref.resize(n, 1);
  Image mean = ref;
  for (int a = 0; a <= 20; ++a) {
    Image raw = ref;
    Image follow = ref;
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      masks.age[u] = static_cast<std::uint16_t>(a);
      masks.previous[u] = a == 0 ? -1 : i;
      ref.pixels[u] = 0.5f + 0.01f * static_cast<float>(a);  // the drift
      const float sign = i % 2 == 0 ? 1.0f : -1.0f;
      raw.pixels[u] = ref.pixels[u] + sign * 0.1f;  // one frame's noise, the same at every age
      mean.pixels[u] = (mean.pixels[u] * static_cast<float>(a) + raw.pixels[u]) / static_cast<float>(a + 1);
      follow.pixels[u] = ref.pixels[u] + sign * (0.02f + 0.2f * std::pow(0.5f, static_cast<float>(a)));
    }
    lagging.add(mean, ref, masks, &raw);
    following.add(follow, ref, masks, &raw);
    single.add(raw, ref, masks, &raw);
    for (auto [curve, every] : {std::pair{&every4, 4}, std::pair{&every8, 8}}) {
      if (a % every == 0) {
        curve->add(mean, ref, masks, &raw);
      } else {
        curve->follow(masks);
      }
    }
  }
  ASSERT_TRUE(every4.lag().has_value());
  EXPECT_DOUBLE_EQ(*every4.lag(), *lagging.lag());
  EXPECT_EQ(every4.cohort(), 0.0) << "not scored at ages 1 and 2: no curve";
  EXPECT_FALSE(every4.halfLife().has_value());
  EXPECT_FALSE(every8.lag().has_value());
  // The running mean keeps the noise (0.1) and trails the drift by 0.005 a frame of age:
  // E(a) = sqrt(0.1^2 + (0.005 a)^2), so E(16) / E(4) = 0.12806 / 0.10198.
  ASSERT_TRUE(lagging.lag().has_value());
  EXPECT_NEAR(*lagging.lag(), 0.12806 / 0.10198 - 1.0, 0.002);
  EXPECT_LT(*lagging.gain(), 0.0) << "its error grows: convergence alone calls it 'no value'";
  EXPECT_FALSE(lagging.halfLife().has_value());
  // The follower: E(16) / E(4) = 0.02 / 0.0325, a fall, and a half-life of one frame.
  EXPECT_NEAR(*following.lag(), 0.02 / 0.0325 - 1.0, 0.01);
  EXPECT_NEAR(*following.halfLife(), 1.0, 0.01);
  EXPECT_NEAR(*single.lag(), 0.0, 1e-6);
  EXPECT_FALSE(single.halfLife().has_value());
  ConvergenceCurve noRaw;  // no baseline given: no value
  noRaw.add(ref, ref, masks);
  EXPECT_FALSE(noRaw.lag().has_value());
}

TEST(Metrics, DarkeningIsTheMeanOcclusionOverTheMask) {
  Image ao;
  ao.resize(4, 1);
  ao.pixels = {1.0f, 0.5f, 0.25f, 0.0f};
  EXPECT_DOUBLE_EQ(*meanDarkening(ao, {1, 1, 1, 0}), (0.0 + 0.5 + 0.75) / 3.0);
  EXPECT_FALSE(meanDarkening(ao, {0, 0, 0, 0}).has_value());
}

// Halving every AO difference and the darkening with it (a lighter intensity) is no gain;
// less flicker at the same darkening is.
TEST(Tune, ALighterIntensityDoesNotCountAsLessFlicker) {
  const TuneWeights w{1.0, 0.5, 1.0};
  const TuneScores base{0.05, 0.010, 0.080, 0.20};
  EXPECT_DOUBLE_EQ(tuneObjective(base, base, w), 1.0);
  const TuneScores lighter{0.05, 0.005, 0.040, 0.10};
  EXPECT_NEAR(tuneObjective(lighter, base, w), 1.0, 1e-12);
  const TuneScores steadier{0.05, 0.005, 0.080, 0.20};
  EXPECT_NEAR(tuneObjective(steadier, base, w), (1.0 + 0.25 + 1.0) / 2.5, 1e-12);
  // A scene without movers: ghosting is left out of both sides.
  const TuneScores still{0.04, 0.010, std::nullopt, 0.20};
  const TuneScores stillBase{0.05, 0.010, std::nullopt, 0.20};
  EXPECT_NEAR(tuneObjective(still, stillBase, w), (0.8 + 0.5) / 1.5, 1e-12);
}

// A run whose first frame traces the truth (10 s) and whose others do not (1 s) except every
// 24th: after frame 0 alone there is no honest estimate (no plain frame measured yet); after
// frame 1 each kind is extrapolated on its own, not frame 0's cost times every frame left.
TEST(Progress, TimeLeftMeasuresEachKindOfFrameOnItsOwn) {
  std::vector<int> kinds(96, 0);
  for (int f = 0; f < 96; f += 24) {
    kinds[static_cast<std::size_t>(f)] = 1;
  }
  kinds.back() = 1;
  EXPECT_FALSE(secondsLeft(kinds, {10.0}).has_value());
  // 95 frames left: 4 traced (24, 48, 72, 95), 90 plain after frame 1.
  EXPECT_DOUBLE_EQ(*secondsLeft(kinds, {10.0, 1.0}), 4 * 10.0 + 90 * 1.0);
  std::vector<double> done;
  for (std::size_t f = 0; f < 95; ++f) {
    done.push_back(kinds[f] != 0 ? 10.0 + static_cast<double>(f) / 24.0 : 1.0);  // 10, 11, 12, 13
  }
  EXPECT_DOUBLE_EQ(*secondsLeft(kinds, done), 11.5);  // the last, traced frame: their mean
  done.push_back(9.0);
  EXPECT_DOUBLE_EQ(*secondsLeft(kinds, done), 0.0);
}

TEST(ImageIo, GifDecodesToTheFramesItWasGiven) {
  const int w = 97;
  const int h = 61;
  std::vector<std::vector<std::uint8_t>> frames(3, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h));
  std::mt19937 rng(3);
  for (std::size_t i = 0; i < frames[0].size(); ++i) {
    frames[0][i] = static_cast<std::uint8_t>(i % 251);       // long runs of new strings
    frames[1][i] = static_cast<std::uint8_t>(rng() & 0xff);  // noise: the code table fills and resets
    frames[2][i] = static_cast<std::uint8_t>(i / 400);       // long runs of one value
  }
  const std::string gif = encodeGreyGif(frames, w, h, 4);
  int* delays = nullptr;
  int gw = 0;
  int gh = 0;
  int gn = 0;
  int comp = 0;
  stbi_uc* decoded = stbi_load_gif_from_memory(reinterpret_cast<const stbi_uc*>(gif.data()),
                                               static_cast<int>(gif.size()), &delays, &gw, &gh, &gn, &comp, 1);
  ASSERT_NE(decoded, nullptr) << stbi_failure_reason();
  ASSERT_EQ(gw, w);
  ASSERT_EQ(gh, h);
  ASSERT_EQ(gn, 3);
  EXPECT_EQ(delays[0], 40);  // milliseconds
  for (int f = 0; f < 3; ++f) {
    for (std::size_t i = 0; i < frames[0].size(); ++i) {
      ASSERT_EQ(decoded[static_cast<std::size_t>(f) * frames[0].size() + i], frames[static_cast<std::size_t>(f)][i])
          << "frame " << f << " pixel " << i;
    }
  }
  stbi_image_free(decoded);
  stbi_image_free(delays);
}

TEST(Compare, PresetsAreValidDistinctAndEachChangesSomething) {
  const auto& presets = comparePresets();
  ASSERT_GE(presets.size(), 6u);
  EXPECT_EQ(presets.front().name, "default");
  const nlohmann::json defaults = settingsJson(Settings{});
  for (std::size_t i = 0; i < presets.size(); ++i) {
    EXPECT_TRUE(presets[i].settings.validate().ok()) << presets[i].name;
    // The quality level `high` is the defaults by a second name, and so is the measurement's
    // name for what it chose (the bitmask with the band and the layer's taps); every other preset
    // differs in its settings or its guard band.
    auto isDefault = [&](std::size_t k) {
      return presets[k].name == "default" || presets[k].name == "high" || presets[k].name == "bitmask-band-layer-taps";
    };
    auto what = [&](std::size_t k) {
      nlohmann::json j = settingsJson(presets[k].settings);
      j["bandShare"] = presets[k].bandShare;
      return j;
    };
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_NE(presets[i].name, presets[j].name);
      if (!(isDefault(i) && isDefault(j))) {
        EXPECT_NE(what(i), what(j)) << presets[i].name;
      }
    }
    const bool highBand = presets[i].bandShare == qualityBandShare(Quality::High);
    EXPECT_EQ(settingsJson(presets[i].settings) == defaults && highBand, isDefault(i)) << presets[i].name;
  }
  // The defaults until 2026-12-24 stay a preset: SAO, unpowered, no layer, and otherwise the
  // library's defaults (so old and new differ in what the level chose and nothing else).
  NamedConfig old;
  ASSERT_TRUE(findPreset("default-2026-12", old).ok());
  EXPECT_EQ(old.settings.estimator, Estimator::Sao);
  EXPECT_FALSE(old.settings.layerTaps);
  EXPECT_EQ(old.bandShare, 0.0f);
  Settings high = qualitySettings(Quality::High);
  high.estimator = Estimator::Sao;
  high.gtaoPower = 1.0f;
  high.layerTaps = false;
  EXPECT_EQ(settingsJson(old.settings), settingsJson(high));
  NamedConfig sao;
  ASSERT_TRUE(findPreset("sao", sao).ok());
  EXPECT_EQ(sao.settings.tapCount, 11);
  EXPECT_FALSE(sao.settings.temporal);
  EXPECT_FALSE(sao.settings.haltonRotation);
  // seed is the article's configuration whatever the defaults: its sequence and constants.
  NamedConfig seed;
  ASSERT_TRUE(findPreset("seed", seed).ok());
  EXPECT_EQ(seed.settings.sampleSequence, SampleSequence::HaltonBayer);
  EXPECT_FALSE(seed.settings.historyConfidence);
  EXPECT_FLOAT_EQ(seed.settings.lowVelocitySimilarity, 0.9f);
  EXPECT_FLOAT_EQ(seed.settings.highVelocitySimilarity, 0.3f);
  EXPECT_FLOAT_EQ(seed.settings.intensity, 0.4f);
  EXPECT_EQ(seed.settings.estimator, Estimator::Sao);
  EXPECT_FALSE(seed.settings.layerTaps);
  EXPECT_EQ(seed.bandShare, 0.0f);
}

TEST(Compare, ConfigurationsMustShareWhatDefinesTheReferences) {
  RunOptions o;
  o.out = "unused";
  Settings wider;
  wider.radius = 2.0f;
  o.configs = {{"seed", Settings{}}, {"wide", wider}};
  const Status st = checkRunOptions(o);
  EXPECT_EQ(st.code(), ErrorCode::InvalidArgument) << st.message();
  EXPECT_NE(st.message().find("configuration 'wide': "), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("radius"), std::string::npos) << st.message();
  // Intensity defines only the converged reference, which each configuration gets its own of.
  Settings darker;
  darker.intensity = 0.8f;
  o.configs = {{"seed", Settings{}}, {"darker", darker}};
  EXPECT_TRUE(checkRunOptions(o).ok()) << checkRunOptions(o).message();
  o.configs = {{"seed", Settings{}}, {"seed", Settings{}}};
  EXPECT_EQ(checkRunOptions(o).code(), ErrorCode::InvalidArgument);
  EXPECT_NE(checkRunOptions(o).message().find("'seed'"), std::string::npos);
  o.configs = {{"seed", Settings{}}, {"other", Settings{}}};
  EXPECT_TRUE(checkRunOptions(o).ok()) << checkRunOptions(o).message();
}

}  // namespace
}  // namespace tsao::harness
