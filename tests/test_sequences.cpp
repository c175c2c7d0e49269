// Sequences and patterns: Halton rotation, Bayer dither, spiral tap positions.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "shared/ao.h"
#include "tsao/tsao.h"

namespace {

using namespace tsao::shader;

TEST(Halton, FirstEightBase3Terms) {
  const float expected[8] = {1.0f / 3, 2.0f / 3, 1.0f / 9, 4.0f / 9, 7.0f / 9, 2.0f / 9, 5.0f / 9, 8.0f / 9};
  for (unsigned i = 0; i < 8; ++i) {
    EXPECT_FLOAT_EQ(tsao::radicalInverse3(i + 1), expected[i]) << "term " << i + 1;
  }
}

TEST(Halton, FrameRotationCyclesEveryEightFrames) {
  const float twoPi = 6.2831853f;
  EXPECT_FLOAT_EQ(tsao::haltonRotation(0), twoPi / 3);
  EXPECT_FLOAT_EQ(tsao::haltonRotation(7), twoPi * 8 / 9);
  for (std::uint64_t f = 0; f < 16; ++f) {
    EXPECT_FLOAT_EQ(tsao::haltonRotation(f), tsao::haltonRotation(f + 8));
  }
}

TEST(Bayer, MatchesTheFourByFourMatrix) {
  const int bayer[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      EXPECT_EQ(tsao_bayer4(ivec2(x, y)), bayer[y & 3][x & 3]) << x << "," << y;
    }
  }
}

// Records the texels the spiral reads, on a flat image.
struct RecordingKernel {
  std::vector<ivec2> taps;
  std::vector<int> mips;
  float tsao_loadCsz(ivec2 t, int mip) {
    taps.push_back(t);
    mips.push_back(mip);
    return 5.0f;
  }
  ivec2 tsao_mipSize(int mip) { return ivec2(1024 >> mip, 1024 >> mip); }
  vec3 tsao_loadNormal(ivec2) { return vec3(0.0f, 0.0f, 1.0f); }
#include "shared/ao_taps.h"
};

TEST(Spiral, TapPositionsFollowTheSpiral) {
  TsaoConstants k{};
  k.size = ivec4(1024, 1024, 6, 0);
  k.projInfo = vec4(2.0f / 1024, 2.0f / 1024, -1.0f, -1.0f);
  k.aoParams = vec4(1.0f, 1.0f, 0.01f, 5.0f);
  const int n = 6;
  const float turns = 5.0f;
  const float step = turns * 2.0f * TSAO_PI / n;
  TsaoTapPattern p = tsao_makePattern(n, 0.5f, 0.3f, vec2(std::cos(step), std::sin(step)));
  RecordingKernel rec;
  const ivec2 centre(512, 512);
  const float ssRadius = 200.0f;
  rec.tsao_ambientObscurance(centre, vec3(0, 0, -5), vec3(0, 0, 1), ssRadius, p, k);
  ASSERT_EQ(rec.taps.size(), 6u);
  for (int i = 0; i < n; ++i) {
    const float alpha = (static_cast<float>(i) + 0.5f) / n;
    const float angle = 0.3f + static_cast<float>(i) * step;
    const float ssR = alpha * ssRadius;
    const ivec2 tap(centre.x + static_cast<int>(std::floor(std::cos(angle) * ssR + 0.5f)),
                    centre.y + static_cast<int>(std::floor(std::sin(angle) * ssR + 0.5f)));
    const int mip = std::clamp(static_cast<int>(std::floor(std::log2(ssR))) - 3, 0, 5);
    EXPECT_EQ(rec.mips[static_cast<std::size_t>(i)], mip) << "tap " << i;
    EXPECT_EQ(rec.taps[static_cast<std::size_t>(i)].x, tap.x >> mip) << "tap " << i;
    EXPECT_EQ(rec.taps[static_cast<std::size_t>(i)].y, tap.y >> mip) << "tap " << i;
  }
}

TEST(Spiral, RadiusDitherShiftsEveryTapRadius) {
  TsaoConstants k{};
  k.aoPattern = vec4(500.0f, 6.0f, 5.0f, 0.0f);
  k.aoStep = vec4(std::cos(5.0f * 2.0f * TSAO_PI / 6.0f), std::sin(5.0f * 2.0f * TSAO_PI / 6.0f), 0, 0);
  k.options = ivec4(TSAO_OPT_RADIUS_DITHER, 0, 0, 0);
  // Bayer value 0 at (0,0) and 15 at (0,3): offsets 0.5/16 and 15.5/16.
  EXPECT_FLOAT_EQ(tsao_effectPattern(ivec2(0, 0), k).radiusOffset, 0.5f / 16.0f);
  EXPECT_FLOAT_EQ(tsao_effectPattern(ivec2(0, 3), k).radiusOffset, 15.5f / 16.0f);
  k.options = ivec4(0);
  EXPECT_FLOAT_EQ(tsao_effectPattern(ivec2(0, 3), k).radiusOffset, 0.5f);
  // Without per-pixel spin, the start angle is the frame rotation plus half a step.
  EXPECT_FLOAT_EQ(tsao_effectPattern(ivec2(7, 9), k).startAngle, 0.5f * 5.0f * 2.0f * TSAO_PI / 6.0f);
}

TEST(CosSin, MatchesTheLibraryOverSeveralTurns) {
  for (int i = -4000; i <= 4000; ++i) {
    const float a = static_cast<float>(i) * 0.00471f;  // about -6pi .. 6pi
    const vec2 cs = tsao_cosSin(a);
    EXPECT_NEAR(cs.x, std::cos(static_cast<double>(a)), 2e-6) << a;
    EXPECT_NEAR(cs.y, std::sin(static_cast<double>(a)), 2e-6) << a;
  }
}

TEST(Spiral, PixelSpinIsSpreadOverTheCircle) {
  // A 64x64 block's spins fill all 8 octants roughly evenly.
  int octants[8] = {};
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      float a = tsao_pixelSpin(ivec2(x, y));
      ASSERT_GE(a, 0.0f);
      ASSERT_LT(a, 2.0f * TSAO_PI);
      octants[static_cast<int>(a / (2.0f * TSAO_PI) * 8.0f)]++;
    }
  }
  for (int o : octants) {
    EXPECT_GT(o, 4096 / 8 / 2);
    EXPECT_LT(o, 4096 / 8 * 2);
  }
}

}  // namespace
