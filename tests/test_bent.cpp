// Bent normals (Settings::bentNormals): the slice moment's closed forms against quadrature (a
// GTAO arc, a bitmask with holes), the open plane whose bent normal is its normal, the
// octahedral encoding, the history's rotation, and the CPU effect's estimate against the
// ray-traced bent normal, which it must beat the surface normal on.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <glm/gtc/matrix_transform.hpp>

#include "harness/metrics/metrics.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/lab_scenes.h"
#include "shared/bent.h"
#include "shared/gtao.h"
#include "test_util.h"
#include "tsao/cpu.h"

namespace tsao {
namespace {

using shader::vec2;
using shader::vec3;
constexpr float kPi = std::numbers::pi_v<float>;

// The slice's moment by the midpoint rule: projectedLength cos(t - gamma) |sin t| w(t) over the
// angles t in [lo, hi] that `visible` keeps.
template <typename Visible>
vec3 quadratureMoment(const shader::TsaoGtaoSlice& s, vec3 viewVec, float lo, float hi, Visible visible) {
  const vec3 o = shader::tsao_gtaoSliceAxis(s, viewVec);
  const int n = 20000;
  vec3 m(0.0f);
  const float dt = (hi - lo) / n;
  for (int i = 0; i < n; ++i) {
    const float t = lo + (static_cast<float>(i) + 0.5f) * dt;
    if (visible(t)) {
      m += std::cos(t - s.gamma) * std::abs(std::sin(t)) * (std::cos(t) * viewVec + std::sin(t) * o) * dt;
    }
  }
  return s.projectedLength * m;
}

void expectNear(vec3 a, vec3 b, float tol, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

const vec3 kNormals[] = {vec3(0.0f, 0.0f, 1.0f), vec3(0.6f, 0.0f, 0.8f), vec3(0.3f, -0.5f, std::sqrt(0.66f))};

// GTAO's arc between two horizons, for tilted normals and slices at several angles: the closed
// form (tsao_gtaoSliceBent) is the integral it stands for.
TEST(BentNormal, TheGtaoSliceMomentIsItsIntegral) {
  const vec3 viewVec(0.0f, 0.0f, 1.0f);
  for (vec3 n : kNormals) {
    for (float angle : {0.0f, 0.9f, 2.2f}) {
      const shader::TsaoGtaoSlice s = shader::tsao_gtaoSlice(angle, viewVec, n);
      for (vec2 arc : {vec2(-1.2f, 0.4f), vec2(0.2f, 1.1f), vec2(-0.5f, -0.1f)}) {
        const float lo = s.gamma + std::max(arc.x, -0.5f * kPi);
        const float hi = s.gamma + std::min(arc.y, 0.5f * kPi);
        const vec3 closed = shader::tsao_gtaoSliceBent(s, viewVec, lo, hi);
        const vec3 numeric = quadratureMoment(s, viewVec, lo, hi, [](float) { return true; });
        expectNear(closed, numeric, 2e-4f, "slice angle " + std::to_string(angle));
      }
    }
  }
}

// With no occluder the slices' moments, each weighed by its share of the turn around the view
// vector (tsao_gtaoSliceDensity), sum to (2/3) n, so the estimator's 3/2 makes an open pixel's
// moment its normal, for GTAO's tangent-plane horizons and an empty bitmask alike, on the axis
// and off it.
TEST(BentNormal, AnOpenPlanesMomentIsItsNormal) {
  for (vec3 viewVec : {vec3(0.0f, 0.0f, 1.0f), glm::normalize(vec3(0.3f, -0.2f, 1.0f))}) {
    for (vec3 n : kNormals) {
      n = glm::normalize(n + 0.5f * (viewVec - vec3(0.0f, 0.0f, 1.0f)));
      vec3 gtao(0.0f), bitmask(0.0f);
      double densityMean = 0.0;
      const int slices = 512;
      for (int i = 0; i < slices; ++i) {
        const float angle = (static_cast<float>(i) + 0.5f) / slices * kPi;
        const shader::TsaoGtaoSlice s = shader::tsao_gtaoSlice(angle, viewVec, n);
        const vec2 h = shader::tsao_gtaoHorizonAngles(s, shader::tsao_gtaoLowHorizons(s));
        const float density = shader::tsao_gtaoSliceDensity(s, viewVec);
        densityMean += density / slices;
        gtao += shader::tsao_gtaoSliceBent(s, viewVec, h.x, h.y) * (1.5f * density / slices);
        bitmask += shader::tsao_bitmaskSliceBent(s, viewVec, 0u) * (1.5f * density / slices);
      }
      EXPECT_NEAR(densityMean, 1.0, 1e-4);
      expectNear(gtao, n, 2e-3f, "gtao");
      expectNear(bitmask, n, 2e-3f, "bitmask");
    }
  }
}

// A wall on one side (GTAO's + horizon raised to elevation e over a normal facing the viewer):
// the closed forms (cos^3 e - 1) / 3 along the slice axis and (2 - sin^3 e) / 3 along the view,
// so the moment leans away from the wall and shortens.
TEST(BentNormal, ARaisedHorizonBendsTheMomentAway) {
  const vec3 viewVec(0.0f, 0.0f, 1.0f);
  const shader::TsaoGtaoSlice s = shader::tsao_gtaoSlice(0.0f, viewVec, viewVec);
  for (float e : {0.3f, 0.8f, 1.3f}) {
    const vec2 h = shader::tsao_gtaoHorizonAngles(s, vec2(std::sin(e), shader::tsao_gtaoLowHorizons(s).y));
    const vec3 m = shader::tsao_gtaoSliceBent(s, viewVec, h.x, h.y);
    const float c = std::cos(e), sn = std::sin(e);
    expectNear(m, vec3((c * c * c - 1.0f) / 3.0f, 0.0f, (2.0f - sn * sn * sn) / 3.0f), 1e-4f,
               "elevation " + std::to_string(e));
    EXPECT_LT(m.x, 0.0f) << "away from the wall on +x";
  }
}

// A bitmask with occluded runs (one sector, a run of five, the last sector): the moment is the
// integral over the sectors left open.
TEST(BentNormal, TheBitmaskMomentIsTheIntegralOverOpenSectors) {
  const vec3 viewVec(0.0f, 0.0f, 1.0f);
  const unsigned mask = (1u << 3) | (0x1Fu << 12) | (1u << 31);
  for (vec3 n : kNormals) {
    const shader::TsaoGtaoSlice s = shader::tsao_gtaoSlice(0.7f, viewVec, n);
    const float t0 = s.gamma - 0.5f * kPi;
    auto open = [&](float t) {
      const int sector = std::min(31, static_cast<int>((t - t0) / (kPi / 32.0f)));
      return ((mask >> sector) & 1u) == 0u;
    };
    const vec3 numeric = quadratureMoment(s, viewVec, t0, t0 + kPi, open);
    expectNear(shader::tsao_bitmaskSliceBent(s, viewVec, mask), numeric, 3e-4f, "bitmask");
    expectNear(shader::tsao_bitmaskSliceBent(s, viewVec, 0xFFFFFFFFu), vec3(0.0f), 1e-5f, "all occluded");
  }
}

// The octahedral encoding (the Vulkan output's RG16_SNORM) round-trips every direction, the
// lower hemisphere's folded corners included, to within what 16-bit storage keeps.
TEST(BentNormal, OctahedralEncodingRoundTrips) {
  for (int i = 0; i < 2000; ++i) {
    const float z = 1.0f - 2.0f * (static_cast<float>(i) + 0.5f) / 2000.0f;
    const float phi = static_cast<float>(i) * 2.39996f;
    const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    const glm::vec3 n(r * std::cos(phi), r * std::sin(phi), z);
    const glm::vec2 e = encodeBentNormal(n);
    ASSERT_LE(std::abs(e.x), 1.0f + 1e-6f);
    ASSERT_LE(std::abs(e.y), 1.0f + 1e-6f);
    // Stored as snorm16, then decoded.
    const glm::vec2 q = glm::round(e * 32767.0f) / 32767.0f;
    const glm::vec3 d = decodeBentNormal(q);
    EXPECT_NEAR(glm::length(d), 1.0f, 1e-5f);
    EXPECT_GT(glm::dot(d, n), std::cos(1e-3f)) << "direction " << i;
  }
}

// The history's moment is stored in the previous frame's view: tsao_bentToCurrentView undoes
// viewToPrevView's rotation (its translation moves no direction).
TEST(BentNormal, TheHistoryIsTurnedIntoThisFramesView) {
  shader::TsaoConstants k{};
  const glm::mat4 r = glm::rotate(glm::mat4(1.0f), 0.4f, glm::normalize(glm::vec3(0.3f, 1.0f, -0.2f)));
  k.viewToPrevView = glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, -1.0f, 2.0f)) * r;
  const vec3 v = glm::normalize(vec3(0.2f, 0.7f, 0.5f));
  const vec3 inPrev = glm::mat3(k.viewToPrevView) * v;
  expectNear(shader::tsao_bentToCurrentView(inPrev, k), v, 1e-5f, "rotation undone");
}

TEST(BentNormal, OnlyTheHorizonEstimatorsEstimateIt) {
  Settings s;
  s.bentNormals = true;
  s.estimator = Estimator::Sao;
  const Status st = s.validate();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("bentNormals"), std::string::npos) << st.message();
  for (Estimator e : {Estimator::Gtao, Estimator::Bitmask}) {
    s.estimator = e;
    EXPECT_TRUE(s.validate().ok());
  }
}

// The effect's estimate through the temporal filter (a still camera, 8 frames) on the corner,
// against the ray-traced bent normal: closer than the surface normal, and unit length; off,
// the result holds none. At half resolution the upsampled estimate also beats the normal.
TEST(BentNormal, TheEffectsEstimateBeatsTheSurfaceNormal) {
  harness::GBufferSource source(harness::cornerScene(), harness::DepthConvention::Standard);
  const test::TracedFrame traced = test::tracedFrame(source, 0, 160, 90, 512);
  const harness::GBuffer& gb = traced.gb;
  std::vector<std::uint8_t> covered(gb.normals.size(), 0);
  for (std::size_t i = 0; i < covered.size(); ++i) {
    covered[i] = gb.viewDepth[i] > 0.0f ? 1 : 0;
  }
  const auto surface = harness::meanAngleDegrees(gb.normals, traced.truth.bentNormal, covered);
  ASSERT_TRUE(surface);
  for (Estimator e : {Estimator::Gtao, Estimator::Bitmask}) {
    for (bool half : {false, true}) {
      Settings s;
      s.estimator = e;
      s.bentNormals = true;
      s.resolution = half ? Resolution::Half : Resolution::Full;
      CpuEffect effect;
      CpuFrameInputs in = gb.inputs(false);
      for (int f = 0; f < 8; ++f) {
        in.camera.frameIndex = static_cast<std::uint64_t>(f);
        in.camera.resetHistory = f == 0;
        ASSERT_TRUE(effect.render(s, in).ok());
      }
      const NormalImage& bent = effect.result().bentNormals;
      ASSERT_EQ(bent.width, 160);
      ASSERT_EQ(bent.height, 90);
      for (const glm::vec3& b : bent.pixels) {
        ASSERT_NEAR(glm::length(b), 1.0f, 1e-4f);
      }
      const auto err = harness::meanAngleDegrees(bent.pixels, traced.truth.bentNormal, covered);
      ASSERT_TRUE(err);
      const std::string what = std::string(e == Estimator::Gtao ? "gtao" : "bitmask") + (half ? " half" : " full");
      RecordProperty(what + " bent_deg", std::to_string(*err));
      // Measured 0.58-0.59x at full resolution, 0.67-0.71x at half (80x45 here).
      EXPECT_LT(*err, (half ? 0.8 : 0.7) * *surface)
          << what << ": " << *err << " against the surface normal's " << *surface;
      s.bentNormals = false;
      in.camera.frameIndex = 8;
      in.camera.resetHistory = false;
      ASSERT_TRUE(effect.render(s, in).ok());
      EXPECT_EQ(effect.result().bentNormals.width, 0);
    }
  }
}

}  // namespace
}  // namespace tsao
