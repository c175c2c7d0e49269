// Half resolution (shaders/shared/resolution.h): the half frame's geometry at every size, the
// downsample's choice, the upsample's weights, and the whole CPU pipeline at half resolution
// against the full one on a flat wall and at a crease, at even and odd sizes down to 1x1.
#include <gtest/gtest.h>

#include <cmath>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include "core/frame_constants.h"
#include "cpu/stages.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/lab_scenes.h"
#include "shared/resolution.h"
#include "test_util.h"
#include "tsao/cpu.h"

namespace {

using namespace tsao;
using shader::ivec2;
using shader::vec2;
using shader::vec4;

struct Size {
  int w;
  int h;
};
// Even, odd, and the smallest: each axis 1, 2 and 3 pixels, and the large odd sizes.
constexpr Size kSizes[] = {{1, 1}, {2, 1}, {3, 2}, {5, 3}, {64, 36}, {161, 91}, {641, 359}, {1279, 719}};

FrameCamera cameraFor(const Size& s, harness::DepthConvention convention = harness::DepthConvention::Standard) {
  FrameCamera cam;
  cam.projection = cam.prevProjection =
      harness::makeProjection(60.0f, static_cast<float>(s.w) / static_cast<float>(s.h), 0.5f, 100.0f, convention);
  return cam;
}

// Full and half constants of one frame size.
struct Constants {
  TsaoConstants full{};
  TsaoConstants half{};
};

Constants constantsFor(const Size& s, const Settings& settings = Settings{}) {
  Constants c;
  const FrameCamera cam = cameraFor(s);
  FrameShape full{s.w, s.h, false, false};
  EXPECT_TRUE(deriveConstants(settings, cam, full, c.full).ok());
  FrameShape half{halfExtent(s.w), halfExtent(s.h), false, false};
  half.fullWidth = s.w;
  half.fullHeight = s.h;
  EXPECT_TRUE(deriveConstants(settings, halfResolutionCamera(cam, s.w, s.h), half, c.half).ok());
  return c;
}

// Half texel (i, j)'s centre is the full frame's point (2i + 1, 2j + 1), between the block's
// pixels, at every size: positions reconstructed at half resolution are the full frame's. A
// projection merely scaled by 2 would put the last texel of an odd side half a pixel off.
TEST(HalfResolution, HalfTexelCentresAreTheBlocksCentresAtEverySize) {
  for (const Size& s : kSizes) {
    const Constants c = constantsFor(s);
    const int hw = halfExtent(s.w);
    const int hh = halfExtent(s.h);
    EXPECT_EQ(c.half.size.x, hw);
    EXPECT_EQ(c.half.size.y, hh);
    EXPECT_EQ(shader::tsao_fullSize(c.half), ivec2(s.w, s.h));
    for (ivec2 t : {ivec2(0, 0), ivec2(hw - 1, hh - 1), ivec2(hw / 2, hh / 2), ivec2(hw - 1, 0), ivec2(0, hh - 1)}) {
      for (float z : {0.5f, 7.0f}) {
        const glm::vec3 atHalf = shader::tsao_viewPosition(vec2(t) + vec2(0.5f), z, c.half.projInfo);
        const glm::vec3 atFull = shader::tsao_viewPosition(2.0f * vec2(t) + vec2(1.0f), z, c.full.projInfo);
        EXPECT_NEAR(glm::distance(atHalf, atFull), 0.0f, 2e-6f * z)
            << s.w << "x" << s.h << " texel " << t.x << "," << t.y;
      }
    }
    // Every child of every block is inside the frame: an odd side repeats its last pixel.
    const ivec2 last = shader::tsao_blockTexel(ivec2(hw - 1, hh - 1), 3, c.half);
    EXPECT_EQ(last, ivec2(s.w - 1, s.h - 1)) << s.w << "x" << s.h;
  }
}

// Motion in the half frame's UV units is the full frame's divided by 2 ceil(w/2) / w: the same
// displacement in full pixels.
TEST(HalfResolution, MotionKeepsItsLengthInPixels) {
  const Constants c = constantsFor({641, 359});
  const vec2 mv(0.01f, -0.02f);
  const vec2 h = shader::tsao_halfMotion(mv, c.half);
  EXPECT_NEAR(h.x * 2.0f * 321.0f, mv.x * 641.0f, 1e-4f);
  EXPECT_NEAR(h.y * 2.0f * 180.0f, mv.y * 359.0f, 1e-4f);
}

TEST(HalfResolution, DownsampleKeepsTheChosenChildInEitherDepthConvention) {
  Settings s;
  const vec4 standard(0.5f, 0.3f, 0.7f, 0.4f);  // child 1 nearest, child 2 farthest
  for (bool reversed : {false, true}) {
    const FrameCamera cam =
        cameraFor({8, 8}, reversed ? harness::DepthConvention::Reversed : harness::DepthConvention::Standard);
    const vec4 d = reversed ? vec4(1.0f) - standard : standard;  // reversed: nearer is larger
    for (auto [mode, at00, at10] : {std::tuple{DownsampleDepth::Nearest, 1, 1},
                                    {DownsampleDepth::Farthest, 2, 2},
                                    {DownsampleDepth::Checkerboard, 1, 2}}) {
      s.downsampleDepth = mode;
      TsaoConstants k{};
      FrameShape shape{4, 4, false, false};
      shape.fullWidth = shape.fullHeight = 8;
      ASSERT_TRUE(deriveConstants(s, halfResolutionCamera(cam, 8, 8), shape, k).ok());
      const std::string what = fmt::format("mode {} reversed {}", static_cast<int>(mode), reversed);
      EXPECT_EQ(shader::tsao_downsampleChild(d, ivec2(0, 0), k), at00) << what;
      EXPECT_EQ(shader::tsao_downsampleChild(d, ivec2(1, 0), k), at10) << what;
      EXPECT_EQ(shader::tsao_downsampleChild(vec4(0.6f), ivec2(0, 0), k), 0) << what << ": a tie keeps the first";
    }
  }
}

// The upsample: on one surface the bilinear mean; a texel on another surface (twice as far) gets
// almost no weight; the background stays 1; all four on other surfaces still give a value.
TEST(HalfResolution, UpsampleWeightsFollowDepth) {
  const vec2 f(0.25f, 0.75f);
  const vec4 ao(0.2f, 0.4f, 0.6f, 0.8f);
  const float bilinear = 0.75f * 0.25f * 0.2f + 0.25f * 0.25f * 0.4f + 0.75f * 0.75f * 0.6f + 0.25f * 0.75f * 0.8f;
  EXPECT_NEAR(shader::tsao_upsampleAo(5.0f, vec4(5.0f), ao, f), bilinear, 1e-6f);
  // Texel 2 (bilinear weight 0.56) lies on a surface twice as far: the others' mean.
  const float others = (0.75f * 0.25f * 0.2f + 0.25f * 0.25f * 0.4f + 0.25f * 0.75f * 0.8f) / (1.0f - 0.75f * 0.75f);
  EXPECT_NEAR(shader::tsao_upsampleAo(5.0f, vec4(5.0f, 5.0f, 10.0f, 5.0f), ao, f), others, 2e-3f);
  EXPECT_EQ(shader::tsao_upsampleAo(shader::TSAO_MAX_Z, vec4(5.0f), ao, f), 1.0f);
  // Every texel elsewhere (a thin object the downsample dropped): the nearest in depth leads.
  const float v = shader::tsao_upsampleAo(5.0f, vec4(50.0f, 9.0f, 80.0f, 90.0f), ao, f);
  EXPECT_TRUE(std::isfinite(v));
  EXPECT_NEAR(v, 0.4f, 0.02f);
}

// The CPU upsample's fast path (pixel pairs over consecutive texels) gives what the shared
// per-pixel code gives, at even and odd sizes, on random AO and depths with edges.
TEST(HalfResolution, TheCpuUpsampleIsThePerPixelRuleAtEveryPixel) {
  for (const Size& s : kSizes) {
    const Constants c = constantsFor(s);
    const int hw = halfExtent(s.w);
    const int hh = halfExtent(s.h);
    std::uint32_t state = 12345u;
    auto next = [&state] {
      state = state * 1664525u + 1013904223u;
      return static_cast<float>(state >> 8) / 16777216.0f;
    };
    Image ao, csz;
    ao.resize(hw, hh);
    csz.resize(hw, hh);
    for (std::size_t i = 0; i < ao.pixels.size(); ++i) {
      ao.pixels[i] = next();
      csz.pixels[i] = (next() < 0.5f ? 2.0f : 5.0f) * (1.0f + 0.01f * next()) * (next() < 0.2f ? -1.0f : 1.0f);
    }
    std::vector<float> depth(static_cast<std::size_t>(s.w) * s.h);
    for (float& d : depth) {
      d = next() < 0.05f ? 1.0f : 0.9f + 0.09f * next();  // some background
    }
    CpuFrameInputs in;
    in.depth = {depth.data(), s.w, s.h, 0};
    Image out;
    out.resize(s.w, s.h);
    cpu::upsampleAo(in, c.half, ao, cpu::frameCsz(csz, c.half), out);
    for (int y = 0; y < s.h; ++y) {
      for (int x = 0; x < s.w; ++x) {
        const shader::TsaoUpsampleTap tap = shader::tsao_upsampleTap(ivec2(x, y));
        vec4 z, a;
        for (int k = 0; k < 4; ++k) {
          const ivec2 q = shader::tsao_upsampleTexel(tap, k, c.half);
          z[k] = std::abs(csz.at(q.x, q.y));
          a[k] = ao.at(q.x, q.y);
        }
        const float want = shader::tsao_upsampleAo(
            shader::tsao_cameraDistance(depth[static_cast<std::size_t>(y) * s.w + x], c.half.cszInfo), z, a, tap.f);
        ASSERT_NEAR(out.at(x, y), want, 1e-6f) << s.w << "x" << s.h << " pixel " << x << "," << y;
      }
    }
  }
}

// The inputs of a flat wall seen at 20 degrees: hardware depth from the ray-plane
// intersection at every pixel centre, no motion.
struct Wall {
  std::vector<float> depth;
  std::vector<glm::vec2> motion;
  CpuFrameInputs inputs;
};

Wall flatWall(const Size& s) {
  Wall wall;
  const FrameCamera cam = cameraFor(s);
  const glm::mat4 inv = glm::inverse(cam.projection);
  const glm::vec3 n = glm::normalize(glm::vec3(std::sin(glm::radians(20.0f)), 0.0f, std::cos(glm::radians(20.0f))));
  const float planeD = -4.0f * n.z;  // the plane through (0, 0, -4): dot(n, p) = planeD
  wall.depth.resize(static_cast<std::size_t>(s.w) * s.h);
  wall.motion.assign(wall.depth.size(), glm::vec2(0.0f));
  for (int y = 0; y < s.h; ++y) {
    for (int x = 0; x < s.w; ++x) {
      const glm::vec2 ndc(2.0f * (x + 0.5f) / s.w - 1.0f, 2.0f * (y + 0.5f) / s.h - 1.0f);
      glm::vec4 far = inv * glm::vec4(ndc, 1.0f, 1.0f);
      const glm::vec3 dir = glm::normalize(glm::vec3(far) / far.w);
      const glm::vec3 p = dir * (planeD / glm::dot(n, dir));
      const glm::vec4 clip = cam.projection * glm::vec4(p, 1.0f);
      wall.depth[static_cast<std::size_t>(y) * s.w + x] = clip.z / clip.w;
    }
  }
  wall.inputs.camera = cam;
  wall.inputs.depth = {wall.depth.data(), s.w, s.h, 0};
  wall.inputs.motion = {wall.motion.data(), s.w, s.h, 0};
  return wall;
}

// A flat wall is unoccluded at full resolution; at half resolution too, at every size, at the
// last row and column and everywhere else (a seam or a shifted half pixel would darken them).
// One mip level: SAO's coarser levels read depths up to 2^level pixels from the tap, which on a
// slanted wall occludes at either resolution (at full resolution, down to 0.33 at 1279x719).
TEST(HalfResolution, AFlatWallMatchesFullResolutionAtEverySize) {
  for (const Size& s : kSizes) {
    const Wall wall = flatWall(s);
    Settings full = tsao::test::saoSettings();
    full.mipLevels = 1;
    Settings half = full;
    half.resolution = Resolution::Half;
    CpuEffect a;
    CpuEffect b;
    Status st = a.render(full, wall.inputs);
    ASSERT_TRUE(st.ok()) << st.message();
    st = b.render(half, wall.inputs);
    ASSERT_TRUE(st.ok()) << st.message();
    const Image& fa = a.result().ao;
    const Image& hb = b.result().ao;
    ASSERT_EQ(hb.width, s.w);
    ASSERT_EQ(hb.height, s.h);
    EXPECT_EQ(b.result().rawAo.width, halfExtent(s.w));
    double worst = 0.0;
    for (std::size_t i = 0; i < fa.pixels.size(); ++i) {
      worst = std::max(worst, static_cast<double>(std::abs(fa.pixels[i] - hb.pixels[i])));
    }
    const float fullMin = *std::min_element(fa.pixels.begin(), fa.pixels.end());
    EXPECT_GT(fullMin, 0.999f) << s.w << "x" << s.h;
    EXPECT_LT(worst, 1e-3) << s.w << "x" << s.h;
  }
}

// Mean of `im` over one row or column.
double meanOfRow(const Image& im, int y) {
  double s = 0.0;
  for (int x = 0; x < im.width; ++x) s += im.at(x, y);
  return s / im.width;
}
double meanOfColumn(const Image& im, int x) {
  double s = 0.0;
  for (int y = 0; y < im.height; ++y) s += im.at(x, y);
  return s / im.height;
}

// The corner (a wall on a floor: AO falls toward the crease) at odd and even sizes, 48 taps
// without history, so that both resolutions are close to their converged values: half
// resolution's last row, last column and centre lines match full resolution's as closely as its
// interior does (a seam or a half-pixel shift would make the edges differ more).
TEST(HalfResolution, TheCornerMatchesFullResolutionAtTheEdgesAndTheCentre) {
  harness::GBufferSource source(harness::cornerScene(), harness::DepthConvention::Standard);
  Settings full = tsao::test::saoSettings();
  full.tapCount = 48;
  full.spiralTurns = 11;
  full.temporal = false;
  Settings half = full;
  half.resolution = Resolution::Half;
  for (const Size& s : {Size{161, 91}, Size{160, 90}, Size{641, 359}}) {
    harness::GBuffer gb;
    source.render(0, s.w, s.h, gb);
    CpuEffect a;
    CpuEffect b;
    ASSERT_TRUE(a.render(full, gb.inputs(false)).ok());
    ASSERT_TRUE(b.render(half, gb.inputs(false)).ok());
    const Image& fa = a.result().ao;
    const Image& hb = b.result().ao;
    double interior = 0.0;
    int n = 0;
    for (int y = 2; y < s.h - 2; y += 3) {
      for (int x = 2; x < s.w - 2; x += 3) {
        interior += std::abs(fa.at(x, y) - hb.at(x, y));
        ++n;
      }
    }
    interior /= n;
    const std::string what = fmt::format("{}x{}", s.w, s.h);
    EXPECT_LT(interior, 0.03) << what;
    // Line means: the AO's darkening is kept to within 0.02 on each line, the interior's error
    // level plus what one line's average of 6-tap-scale noise leaves.
    for (auto [label, fv, hv] : {std::tuple{"last row", meanOfRow(fa, s.h - 1), meanOfRow(hb, s.h - 1)},
                                 {"last column", meanOfColumn(fa, s.w - 1), meanOfColumn(hb, s.w - 1)},
                                 {"centre row", meanOfRow(fa, s.h / 2), meanOfRow(hb, s.h / 2)},
                                 {"centre column", meanOfColumn(fa, s.w / 2), meanOfColumn(hb, s.w / 2)}}) {
      EXPECT_NEAR(hv, fv, interior + 0.02) << what << " " << label;
    }
  }
}

// History at half resolution: it lives at the half frame's size, survives from frame to frame,
// and starts over when the resolution or the frame's size changes.
TEST(HalfResolution, HistoryStartsOverWhenTheResolutionOrSizeChanges) {
  harness::GBufferSource source(harness::cornerScene(), harness::DepthConvention::Standard);
  harness::GBuffer gb;
  Settings half;
  half.resolution = Resolution::Half;
  CpuEffect e;
  for (int f = 0; f < 3; ++f) {
    source.render(f, 64, 36, gb);
    ASSERT_TRUE(e.render(half, gb.inputs(false)).ok());
    EXPECT_EQ(e.result().historyUsed, f > 0);
  }
  source.render(3, 64, 36, gb);
  ASSERT_TRUE(e.render(Settings{}, gb.inputs(false)).ok());
  EXPECT_FALSE(e.result().historyUsed) << "full after half";
  source.render(4, 63, 35, gb);  // the same half size (32x18), another frame size
  ASSERT_TRUE(e.render(half, gb.inputs(false)).ok());
  source.render(5, 64, 36, gb);
  ASSERT_TRUE(e.render(half, gb.inputs(false)).ok());
  EXPECT_FALSE(e.result().historyUsed) << "64x36 after 63x35";
}

}  // namespace
