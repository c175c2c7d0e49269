// Sequences and patterns: Halton rotation, Bayer dither, spiral tap positions.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/frame_constants.h"
#include "shared/ao.h"
#include "shared/noise.h"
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
  float tsao_loadLayer(ivec2, int) { return TSAO_MAX_Z; }  // no second layer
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

// The integer IGN equals the float formula fract(52.9829189 * fract(0.06711056 x + 0.00583715 y))
// to within the float formula's own rounding.
TEST(Sequences, IntegerIgnMatchesTheFloatFormula) {
  double worst = 0.0;
  for (int y = 0; y < 720; y += 7) {
    for (int x = 0; x < 1280; x += 5) {
      const double inner = 0.06711056 * x + 0.00583715 * y;
      const double expected = std::fmod(52.9829189 * (inner - std::floor(inner)), 1.0);
      const double got = tsao_unitFromBits(tsao_ignBits(ivec2(x, y), 0u));
      const double d = std::abs(got - expected);
      worst = std::max(worst, std::min(d, 1.0 - d));  // both ends of [0, 1) are one value
    }
  }
  EXPECT_LT(worst, 1e-5);
}

// The Hilbert index visits every texel of the 64x64 square once, each step to a 4-neighbour.
TEST(Sequences, HilbertIndexIsAContinuousBijection) {
  std::vector<ivec2> at(4096, ivec2(-1));
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const uint d = tsao_hilbertIndex(ivec2(x, y));
      ASSERT_LT(d, 4096u);
      ASSERT_EQ(at[d].x, -1) << "index " << d << " twice";
      at[d] = ivec2(x, y);
    }
  }
  for (std::size_t d = 1; d < at.size(); ++d) {
    EXPECT_EQ(std::abs(at[d].x - at[d - 1].x) + std::abs(at[d].y - at[d - 1].y), 1) << "step " << d;
  }
  EXPECT_EQ(tsao_hilbertIndex(ivec2(64 + 3, 5)), tsao_hilbertIndex(ivec2(3, 5)));  // it tiles
}

// The blue-noise table holds every value equally often, and neighbours differ more than in white
// noise, both across a slice and along a pixel's frames (blue in space and in time); white noise
// gives a mean absolute difference of 256 / 3 = 85.3.
TEST(Sequences, BlueNoiseTableIsBlueInSpaceAndTime) {
  const int n = TSAO_BLUE_NOISE_SIZE;
  const int d = TSAO_BLUE_NOISE_SLICES;
  std::vector<int> histogram(256, 0);
  double spatial = 0.0;
  double temporal = 0.0;
  for (int t = 0; t < d; ++t) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const int v = static_cast<int>(tsao_blueNoiseByte((t * n + y) * n + x));
        histogram[static_cast<std::size_t>(v)]++;
        spatial += std::abs(v - static_cast<int>(tsao_blueNoiseByte((t * n + y) * n + (x + 1) % n)));
        temporal += std::abs(v - static_cast<int>(tsao_blueNoiseByte((((t + 1) % d) * n + y) * n + x)));
      }
    }
  }
  for (int c : histogram) {
    EXPECT_EQ(c, n * n * d / 256);
  }
  const double cells = static_cast<double>(n * n * d);
  EXPECT_GT(spatial / cells, 95.0);
  EXPECT_GT(temporal / cells, 105.0);
}

// Each sequence's numbers are in [0, 1), change from frame to frame, and (but for the
// article's) ignore the three switches it replaces.
TEST(Sequences, EverySequenceTurnsAndOffsetsTheTapsPerPixelAndFrame) {
  for (tsao::SampleSequence seq : {tsao::SampleSequence::Ign, tsao::SampleSequence::R2Blue, tsao::SampleSequence::Stbn,
                                   tsao::SampleSequence::HilbertR2}) {
    tsao::Settings s;
    s.sampleSequence = seq;
    tsao::FrameShape shape{64, 64};
    TsaoConstants k0{};
    TsaoConstants k1{};
    tsao::FrameCamera cam;
    cam.projection = glm::mat4(0.0f);
    cam.projection[0][0] = 1.0f;
    cam.projection[1][1] = -1.0f;
    cam.projection[2][3] = -1.0f;
    cam.projection[3][2] = 0.1f;
    cam.prevProjection = cam.projection;
    const tsao::Status st0 = tsao::deriveConstants(s, cam, shape, k0);
    ASSERT_TRUE(st0) << st0.message();
    cam.frameIndex = 1;
    ASSERT_TRUE(tsao::deriveConstants(s, cam, shape, k1));
    int changed = 0;
    for (int i = 0; i < 64; ++i) {
      const ivec2 p(i * 7 % 64, i * 13 % 64);
      const vec2 a = tsao_sequenceSample(p, k0);
      const vec2 b = tsao_sequenceSample(p, k1);
      EXPECT_GE(a.x, 0.0f);
      EXPECT_LT(a.x, 1.0f);
      EXPECT_GE(a.y, 0.0f);
      EXPECT_LT(a.y, 1.0f);
      changed += a.x != b.x && a.y != b.y ? 1 : 0;
      EXPECT_EQ(tsao_effectPattern(p, k0).radiusOffset, a.y);
    }
    EXPECT_EQ(changed, 64) << "sequence " << static_cast<int>(seq);
    s.pixelSpin = false;
    s.radiusDither = false;
    s.haltonRotation = false;
    TsaoConstants k2{};
    cam.frameIndex = 0;
    ASSERT_TRUE(tsao::deriveConstants(s, cam, shape, k2));
    EXPECT_EQ(tsao_effectPattern(ivec2(5, 9), k2).startAngle, tsao_effectPattern(ivec2(5, 9), k0).startAngle);
  }
}

}  // namespace
