// Camera-space Z from hardware depth for every projection convention, and the depth mip chain.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "core/frame_constants.h"
#include "cpu/stages.h"
#include "harness/scene/gbuffer.h"
#include "shared/depth.h"

namespace {

using namespace tsao;

// Hardware depth that projection `p` writes for a point at camera distance z.
float hardwareDepth(const glm::mat4& p, float z, DepthRange range) {
  glm::vec4 clip = p * glm::vec4(0.0f, 0.0f, -z, 1.0f);
  float ndc = clip.z / clip.w;
  return range == DepthRange::ZeroToOne ? ndc : ndc * 0.5f + 0.5f;
}

TsaoConstants constantsFor(const glm::mat4& proj, DepthRange range) {
  FrameCamera cam;
  cam.projection = cam.prevProjection = proj;
  cam.depthRange = range;
  FrameShape shape{64, 64, false, false};
  TsaoConstants k{};
  Status st = deriveConstants(Settings{}, cam, shape, k);
  EXPECT_TRUE(st.ok()) << st.message();
  return k;
}

struct Case {
  const char* name;
  glm::mat4 proj;
  DepthRange range;
  float farDepth;
};

TEST(CameraSpaceZ, MatchesAnalyticDistanceForEveryConvention) {
  const float n = 0.1f;
  const float f = 200.0f;
  using harness::DepthConvention;
  const Case cases[] = {
      {"standard [0,1]", harness::makeProjection(60.0f, 1.5f, n, f, DepthConvention::Standard), DepthRange::ZeroToOne,
       1.0f},
      {"reversed [0,1]", harness::makeProjection(60.0f, 1.5f, n, f, DepthConvention::Reversed), DepthRange::ZeroToOne,
       0.0f},
      {"reversed infinite", harness::makeProjection(60.0f, 1.5f, n, f, DepthConvention::ReversedInfinite),
       DepthRange::ZeroToOne, 0.0f},
      {"OpenGL [-1,1]", glm::perspectiveRH_NO(glm::radians(60.0f), 1.5f, n, f), DepthRange::MinusOneToOne, 1.0f},
      {"OpenGL infinite", glm::infinitePerspectiveRH(glm::radians(60.0f), 1.5f, n), DepthRange::MinusOneToOne, 1.0f},
  };
  for (const Case& c : cases) {
    TsaoConstants k = constantsFor(c.proj, c.range);
    EXPECT_EQ(k.cszInfo.w, c.farDepth) << c.name;
    for (float z : {0.1f, 0.5f, 1.0f, 3.7f, 20.0f, 150.0f}) {
      float d = hardwareDepth(c.proj, z, c.range);
      float got = shader::tsao_cameraDistance(d, k.cszInfo);
      // Standard Z at 150 m keeps ~4 significant bits of depth in float: allow 1%.
      EXPECT_NEAR(got, z, z * 0.01f) << c.name << " z=" << z << " d=" << d;
    }
    // The far value is background.
    EXPECT_TRUE(shader::tsao_isBackground(shader::tsao_cameraDistance(c.farDepth, k.cszInfo))) << c.name;
  }
}

TEST(CameraSpaceZ, ReversedZKeepsPrecisionFarAway) {
  const glm::mat4 p = harness::makeProjection(60.0f, 1.0f, 0.1f, 1000.0f, harness::DepthConvention::ReversedInfinite);
  TsaoConstants k = constantsFor(p, DepthRange::ZeroToOne);
  for (float z : {50.0f, 400.0f, 900.0f}) {
    EXPECT_NEAR(shader::tsao_cameraDistance(hardwareDepth(p, z, DepthRange::ZeroToOne), k.cszInfo), z, z * 1e-5f);
  }
}

TEST(CameraSpaceZ, ViewPositionInvertsTheProjection) {
  const glm::mat4 p = harness::makeProjection(50.0f, 2.0f, 0.1f, 100.0f, harness::DepthConvention::Standard);
  FrameCamera cam;
  cam.projection = cam.prevProjection = p;
  TsaoConstants k{};
  ASSERT_TRUE(deriveConstants(Settings{}, cam, FrameShape{200, 100, false, false}, k).ok());
  const glm::vec3 point(1.3f, -0.4f, -6.0f);
  glm::vec4 clip = p * glm::vec4(point, 1.0f);
  glm::vec2 uv = (glm::vec2(clip) / clip.w) * 0.5f + 0.5f;
  glm::vec3 back = shader::tsao_viewPosition(uv * glm::vec2(200.0f, 100.0f), 6.0f, k.projInfo);
  EXPECT_NEAR(back.x, point.x, 1e-4f);
  EXPECT_NEAR(back.y, point.y, 1e-4f);
  EXPECT_NEAR(back.z, point.z, 1e-6f);
}

TEST(MovingBit, IsTheSignOfTheStoredDepth) {
  EXPECT_TRUE(shader::tsao_cszMoving(shader::tsao_encodeCsz(3.0f, true)));
  EXPECT_FALSE(shader::tsao_cszMoving(shader::tsao_encodeCsz(3.0f, false)));
  EXPECT_EQ(shader::tsao_cszDistance(shader::tsao_encodeCsz(3.0f, true)), 3.0f);
}

// Level 0 where texel (x, y) holds 100 * y + x + 1, moving where `moving(x, y)`.
template <class F>
std::vector<Image> chain(int w, int h, int levels, F moving) {
  std::vector<Image> v(static_cast<std::size_t>(levels));
  for (int l = 0; l < levels; ++l) {
    v[static_cast<std::size_t>(l)].resize(mipExtent(w, l), mipExtent(h, l));
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      v[0].at(x, y) = shader::tsao_encodeCsz(static_cast<float>(100 * y + x + 1), moving(x, y));
    }
  }
  return v;
}

TsaoConstants mipConstants(int w, int h, int levels, bool orMoving) {
  TsaoConstants k{};
  k.size = glm::ivec4(w, h, levels, 0);
  k.options = glm::ivec4(orMoving ? shader::TSAO_OPT_MOVING_OR : 0, 0, 0, 0);
  return k;
}

TEST(DepthMips, PickTheRotatedGridTexel) {
  auto levels = chain(16, 16, 3, [](int, int) { return false; });
  cpu::buildMips(mipConstants(16, 16, 3, false), levels);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      int sx = 2 * x + (y & 1);
      int sy = 2 * y + (x & 1);
      EXPECT_EQ(levels[1].at(x, y), static_cast<float>(100 * sy + sx + 1)) << x << "," << y;
    }
  }
  // Level 2 applies the rule to level 1.
  EXPECT_EQ(levels[2].at(1, 0), levels[1].at(2, 1));
  EXPECT_EQ(levels[2].at(0, 1), levels[1].at(1, 2));
}

TEST(DepthMips, CarryTheMovingBitByTheChosenRule) {
  // Only texel (1, 1) moves. Level-1 texel (0, 0) picks (0, 0) by the rotated grid.
  auto isMoving = [](int x, int y) { return x == 1 && y == 1; };
  auto sampled = chain(8, 8, 2, isMoving);
  cpu::buildMips(mipConstants(8, 8, 2, false), sampled);
  EXPECT_FALSE(shader::tsao_cszMoving(sampled[1].at(0, 0)));
  auto ored = chain(8, 8, 2, isMoving);
  cpu::buildMips(mipConstants(8, 8, 2, true), ored);
  EXPECT_TRUE(shader::tsao_cszMoving(ored[1].at(0, 0)));
  EXPECT_EQ(shader::tsao_cszDistance(ored[1].at(0, 0)), 1.0f);  // depth still from the picked texel
  EXPECT_FALSE(shader::tsao_cszMoving(ored[1].at(1, 0)));
  // Level-1 texel (1, 1) picks level-0 (3, 3): with sampled, (3, 3)'s own bit.
  auto picked = chain(8, 8, 2, [](int x, int y) { return x == 3 && y == 3; });
  cpu::buildMips(mipConstants(8, 8, 2, false), picked);
  EXPECT_TRUE(shader::tsao_cszMoving(picked[1].at(1, 1)));
}

TEST(DepthMips, OddSizesClampToTheLastTexel) {
  auto levels = chain(5, 3, 2, [](int, int) { return false; });
  cpu::buildMips(mipConstants(5, 3, 2, false), levels);
  ASSERT_EQ(levels[1].width, 2);
  ASSERT_EQ(levels[1].height, 1);
  EXPECT_EQ(levels[1].at(1, 0), static_cast<float>(100 * 1 + 2 + 1));  // picks (2, 1)
}

}  // namespace
