#include "core/frame_constants.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include "shared/noise.h"

namespace tsao {
namespace {

bool finite(const glm::mat4& m) {
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      if (!std::isfinite(m[c][r])) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

Status checkProjection(const glm::mat4& m, std::string_view what) {
  if (!finite(m)) {
    return Status::error(ErrorCode::InvalidInput, fmt::format("{}: the matrix has a NaN or infinite element", what));
  }
  if (m[2][3] != -1.0f || m[3][3] != 0.0f || m[0][0] == 0.0f || m[1][1] == 0.0f || m[3][2] == 0.0f) {
    return Status::error(ErrorCode::InvalidInput,
                         fmt::format("{}: not a right-handed perspective projection (need m[2][3] == -1, m[3][3] == 0, "
                                     "non-zero m[0][0], m[1][1], m[3][2]; glm column-major)",
                                     what));
  }
  return {};
}

Status checkView(const glm::mat4& m, std::string_view what) {
  if (!finite(m)) {
    return Status::error(ErrorCode::InvalidInput, fmt::format("{}: the matrix has a NaN or infinite element", what));
  }
  float det = glm::determinant(m);
  if (!std::isfinite(det) || std::abs(det) < 1e-12f) {
    return Status::error(ErrorCode::InvalidInput, fmt::format("{}: the matrix is not invertible", what));
  }
  return {};
}

glm::ivec2 atlasLayout(int width, int height, glm::ivec2* origins) {
  origins[0] = glm::ivec2(0, 0);
  int y = 0;
  for (int l = 1; l < shader::TSAO_MAX_MIP_LEVELS; ++l) {
    origins[l] = glm::ivec2(width, y);
    y += mipExtent(height, l);
  }
  return glm::ivec2(width + mipExtent(width, 1), std::max(height, y));
}

FrameCamera halfResolutionCamera(const FrameCamera& camera, int fullWidth, int fullHeight) {
  // The half frame's UV is the full frame's divided by s = 2 ceil(w/2) / w, so its NDC x is
  // (x + 1) / s - 1: clip x' = x / s + (1 / s - 1) w_clip, for every column of the matrix.
  const float sx = 2.0f * static_cast<float>(halfExtent(fullWidth)) / static_cast<float>(fullWidth);
  const float sy = 2.0f * static_cast<float>(halfExtent(fullHeight)) / static_cast<float>(fullHeight);
  auto scaled = [&](glm::mat4 p) {
    for (int c = 0; c < 4; ++c) {
      p[c][0] = p[c][0] / sx + (1.0f / sx - 1.0f) * p[c][3];
      p[c][1] = p[c][1] / sy + (1.0f / sy - 1.0f) * p[c][3];
    }
    return p;
  };
  FrameCamera half = camera;
  half.projection = scaled(camera.projection);
  half.prevProjection = scaled(camera.prevProjection);
  return half;
}

Status resolveOutputRect(const OutputRect& rect, int inputWidth, int inputHeight, OutputRect& out) {
  if (rect.whole()) {
    out = OutputRect{0, 0, inputWidth, inputHeight};
    return {};
  }
  if (rect.width <= 0 || rect.height <= 0 || rect.x < 0 || rect.y < 0 || rect.x > inputWidth - rect.width ||
      rect.y > inputHeight - rect.height) {
    return Status::error(
        ErrorCode::InvalidInput,
        fmt::format("output rect {}x{} at ({}, {}) does not lie inside the {}x{} inputs: it needs a "
                    "positive size, x + width <= {} and y + height <= {}",
                    rect.width, rect.height, rect.x, rect.y, inputWidth, inputHeight, inputWidth, inputHeight));
  }
  out = rect;
  return {};
}

namespace {

// NDC of the output rect from the inputs' NDC, per axis: ndc_out = s ndc_in + t, s = inputs /
// output, t = (inputs - 2 origin - output) / output (pixel p of the output is p + origin of the
// inputs; both NDC run from -1 at the first pixel's edge to 1 at the last's).
struct AxisMap {
  double s;
  double t;
};
AxisMap axisMap(int origin, int size, int inputs) {
  return {static_cast<double>(inputs) / size, static_cast<double>(inputs - 2 * origin - size) / size};
}

}  // namespace

namespace {

// Clip x and y of every column mapped from the inputs' NDC to the output's (x' = s x + t w),
// or back (`toInputs`); z and w are untouched.
glm::mat4 mapProjection(const glm::mat4& m, const OutputRect& rect, int inputWidth, int inputHeight, bool toInputs) {
  if (rect.whole()) {
    return m;
  }
  const AxisMap axes[2] = {axisMap(rect.x, rect.width, inputWidth), axisMap(rect.y, rect.height, inputHeight)};
  glm::mat4 r = m;
  for (int c = 0; c < 4; ++c) {
    for (int a = 0; a < 2; ++a) {
      const AxisMap& ax = axes[a];
      r[c][a] = static_cast<float>(toInputs ? (m[c][a] - ax.t * m[c][3]) / ax.s : ax.s * m[c][a] + ax.t * m[c][3]);
    }
  }
  return r;
}

}  // namespace

glm::mat4 outputProjection(const glm::mat4& in, const OutputRect& rect, int inputWidth, int inputHeight) {
  return mapProjection(in, rect, inputWidth, inputHeight, false);
}

glm::mat4 inputProjection(const glm::mat4& out, const OutputRect& rect, int inputWidth, int inputHeight) {
  return mapProjection(out, rect, inputWidth, inputHeight, true);
}

Status frameLayout(int inputWidth, int inputHeight, const OutputRect& rect, Resolution resolution, FrameLayout& out) {
  if (inputWidth <= 0 || inputHeight <= 0) {
    return Status::error(ErrorCode::InvalidInput, fmt::format("the inputs are {}x{}: width and height must be positive",
                                                              inputWidth, inputHeight));
  }
  FrameLayout l;
  l.inputWidth = inputWidth;
  l.inputHeight = inputHeight;
  if (Status st = resolveOutputRect(rect, inputWidth, inputHeight, l.rect); !st) {
    return st;
  }
  const OutputRect& r = l.rect;
  const glm::ivec4 full(r.x, r.y, inputWidth - r.x - r.width, inputHeight - r.y - r.height);
  l.half = resolution == Resolution::Half;
  if (l.half) {
    // The half frame's blocks start at the output's first pixel; the band's blocks around them
    // reach past the inputs' edge where a band is odd (tsao_blockTexel clamps).
    l.width = halfExtent(r.width);
    l.height = halfExtent(r.height);
    l.band = glm::ivec4(halfExtent(full.x), halfExtent(full.y), halfExtent(full.z), halfExtent(full.w));
  } else {
    l.width = r.width;
    l.height = r.height;
    l.band = full;
  }
  out = l;
  return {};
}

Status frameExtents(int inputWidth, int inputHeight, const OutputRect& rect, Resolution resolution, FrameExtents& out) {
  FrameLayout l;
  if (Status st = frameLayout(inputWidth, inputHeight, rect, resolution, l); !st) {
    return st;
  }
  out = {l.rect.width, l.rect.height, l.width, l.height, l.chainWidth(), l.chainHeight(), l.band.x, l.band.y};
  return {};
}

void FrameLayout::fill(FrameShape& shape) const {
  shape.width = width;
  shape.height = height;
  shape.band = band;
  shape.fullWidth = half ? rect.width : 0;
  shape.fullHeight = half ? rect.height : 0;
  shape.inputBand =
      half ? glm::ivec4(rect.x, rect.y, inputWidth - rect.x - rect.width, inputHeight - rect.y - rect.height)
           : glm::ivec4(0);
  // Inputs' UV to the output's; the half frame's downsample applies it (tsao_halfMotion).
  const glm::vec2 scale(static_cast<float>(inputWidth) / static_cast<float>(rect.width),
                        static_cast<float>(inputHeight) / static_cast<float>(rect.height));
  shape.motionScale = half ? glm::vec4(1.0f, 1.0f, scale) : glm::vec4(scale, 1.0f, 1.0f);
}

FrameCamera FrameLayout::pipelineCamera(const FrameCamera& inputs) const {
  FrameCamera cam = inputs;
  const OutputRect whole{0, 0, inputWidth, inputHeight};
  if (!(rect == whole)) {
    cam.projection = outputProjection(inputs.projection, rect, inputWidth, inputHeight);
    cam.prevProjection = outputProjection(inputs.prevProjection, rect, inputWidth, inputHeight);
  }
  return half ? halfResolutionCamera(cam, rect.width, rect.height) : cam;
}

namespace {

// The frame's size and matrices, checked (the settings are validated by the caller).
Status checkFrame(const FrameCamera& cam, const FrameShape& shape) {
  if (shape.width <= 0 || shape.height <= 0) {
    return Status::error(ErrorCode::InvalidInput,
                         fmt::format("frame size {}x{}: width and height must be positive", shape.width, shape.height));
  }
  for (auto [m, name] : {std::pair{&cam.projection, "projection"}, {&cam.prevProjection, "previous projection"}}) {
    if (Status st = checkProjection(*m, name); !st) {
      return st;
    }
  }
  for (auto [m, name] : {std::pair{&cam.view, "view matrix"}, {&cam.prevView, "previous view matrix"}}) {
    if (Status st = checkView(*m, name); !st) {
      return st;
    }
  }
  return {};
}

// The camera's constants: view-space reconstruction, CSZ's depth conversion, the AO's radius,
// intensity and spiral (with this frame's rotation).
void cameraConstants(const Settings& s, const FrameCamera& cam, const FrameShape& shape, TsaoConstants& k) {
  const glm::mat4& p = cam.projection;
  const auto w = static_cast<float>(shape.width);
  const auto h = static_cast<float>(shape.height);

  k.projInfo =
      glm::vec4(2.0f / (w * p[0][0]), 2.0f / (h * p[1][1]), (p[2][0] - 1.0f) / p[0][0], (p[2][1] - 1.0f) / p[1][1]);

  // z = P32 / (ndc + P22), ndc = d (ZeroToOne) or 2d - 1 (MinusOneToOne).
  const bool gl = cam.depthRange == DepthRange::MinusOneToOne;
  const double c0 = p[3][2];
  const double c1 = gl ? 2.0 : 1.0;
  const double c2 = static_cast<double>(p[2][2]) + (gl ? -1.0 : 0.0);
  auto distanceAt = [&](double d) {
    double den = c1 * d + c2;
    double z = den == 0.0 ? std::numeric_limits<double>::infinity() : c0 / den;
    return z > 0.0 ? z : std::numeric_limits<double>::infinity();
  };
  const float farDepth = distanceAt(1.0) >= distanceAt(0.0) ? 1.0f : 0.0f;
  k.cszInfo = glm::vec4(static_cast<float>(c0), static_cast<float>(c1), static_cast<float>(c2), farDepth);

  const float r = s.radius;
  const float r2 = r * r;
  k.aoParams = glm::vec4(r, r2, s.bias, s.intensity / (r2 * r2 * r2) * 5.0f);
  const float projScale = std::abs(p[1][1]) * h * 0.5f;
  const float frameRotation = s.haltonRotation ? haltonRotation(cam.frameIndex) : 0.0f;
  k.aoPattern = glm::vec4(projScale, static_cast<float>(s.tapCount), static_cast<float>(s.spiralTurns), frameRotation);
  const float angleStep = k.aoPattern.z * 2.0f * shader::TSAO_PI / k.aoPattern.y;
  // More evaluations in young tiles (TSAO_OPT_YOUNG_TAPS): the count and the history length
  // below which a pixel is young.
  k.aoStep = glm::vec4(std::cos(angleStep), std::sin(angleStep), static_cast<float>(s.youngEvaluations), s.youngFrames);
}

// The temporal filters' and the blur's constants, the blur's Gaussian weights included.
void filterConstants(const Settings& s, TsaoConstants& k) {
  k.temporalParams =
      glm::vec4(s.depthMinSimilarity, s.velocityScalar, s.lowVelocitySimilarity, s.highVelocitySimilarity);
  k.samplesParams =
      glm::vec4(s.movingSamplesScalar, s.movingSamplesMinSimilarity, s.samplesSmoothing, s.motionMovingThreshold);

  k.accumParams = glm::vec4(static_cast<float>(s.historyFrames), s.historyClampSigma, s.footprintTolerance, s.antiLag);
  k.accumBlur =
      glm::vec4(s.blurHistoryScale, s.blurMinStrength, static_cast<float>(s.historyClampRadius), s.viewChangeScale);

  // The history fix needs a history's frame count: off without temporal filtering.
  const float fix = s.temporal ? s.historyFixStride : 0.0f;
  k.blurParams = glm::vec4(s.blurSharpness, fix, static_cast<float>(s.blurStride), static_cast<float>(s.blurRadius));
  float gauss[3 * 4] = {};  // TsaoConstants.blurGauss: r = 0..TSAO_MAX_BLUR_RADIUS
  static_assert(3 * 4 > shader::TSAO_MAX_BLUR_RADIUS);
  float sum = 0.0f;
  for (int t = -s.blurRadius; t <= s.blurRadius; ++t) {
    sum += std::exp(-static_cast<float>(t * t) / (2.0f * s.blurSigma * s.blurSigma));
  }
  for (int t = 0; t <= s.blurRadius; ++t) {
    gauss[t] = std::exp(-static_cast<float>(t * t) / (2.0f * s.blurSigma * s.blurSigma)) / sum;
  }
  for (int i = 0; i < 3; ++i) {
    k.blurGauss[i] = glm::vec4(gauss[4 * i], gauss[4 * i + 1], gauss[4 * i + 2], gauss[4 * i + 3]);
  }
}

// The CSZ mip chain: its levels and each level's origin in the atlas.
void mipConstants(const Settings& s, const FrameShape& shape, TsaoConstants& k) {
  // The chain covers the frame and its guard band. Never more levels than halvings of its
  // smaller side allow.
  const int chainWidth = shape.width + shape.band.x + shape.band.z;
  const int chainHeight = shape.height + shape.band.y + shape.band.w;
  int levels = 1;
  while (levels < s.mipLevels && (std::min(chainWidth, chainHeight) >> levels) >= 1) {
    ++levels;
  }
  k.size = glm::ivec4(shape.width, shape.height, levels, 0);
  glm::ivec2 origins[shader::TSAO_MAX_MIP_LEVELS] = {};
  atlasLayout(chainWidth, chainHeight, origins);
  for (int i = 0; i < 4; ++i) {
    k.mipOrigin[i] = glm::ivec4(origins[2 * i], origins[2 * i + 1]);
  }
}

// The TSAO_OPT_* bits (shaders/shared/constants.h) of the settings and this frame's inputs.
int optionBits(const Settings& s, const FrameShape& shape) {
  int o = 0;
  o |= s.pixelSpin ? shader::TSAO_OPT_PIXEL_SPIN : 0;
  o |= s.radiusDither ? shader::TSAO_OPT_RADIUS_DITHER : 0;
  o |= s.movingBitMips == MovingBitMips::Or ? shader::TSAO_OPT_MOVING_OR : 0;
  o |= s.depthTerm ? shader::TSAO_OPT_DEPTH_TERM : 0;
  o |= s.velocityTerm ? shader::TSAO_OPT_VELOCITY_TERM : 0;
  o |= s.samplesTerm ? shader::TSAO_OPT_SAMPLES_TERM : 0;
  o |= s.samplesSmoothingMode == SamplesSmoothing::Max ? shader::TSAO_OPT_SAMPLES_MAX : 0;
  o |= s.combine == SimilarityCombine::Printed ? shader::TSAO_OPT_COMBINE_PRINTED : 0;
  o |= s.depthRatio == DepthRatio::Printed ? shader::TSAO_OPT_DEPTH_RATIO_PRINTED : 0;
  o |= (shape.historyValid && s.temporal) ? shader::TSAO_OPT_USE_HISTORY : 0;
  o |= shape.normalsGiven ? shader::TSAO_OPT_NORMALS_INPUT : 0;
  o |= (s.linearAccumulation && s.temporal) ? shader::TSAO_OPT_LINEAR : 0;
  o |= shape.maskGiven ? shader::TSAO_OPT_MASK_INPUT : 0;
  o |= s.temporal ? shader::TSAO_OPT_TEMPORAL : 0;
  o |= slicedEstimator(s.estimator) ? shader::TSAO_OPT_GTAO : 0;
  o |= s.estimator == Estimator::Bitmask ? shader::TSAO_OPT_BITMASK : 0;
  o |= s.bentNormals && slicedEstimator(s.estimator) ? shader::TSAO_OPT_BENT_NORMALS : 0;
  o |= shape.layerGiven ? shader::TSAO_OPT_LAYER_INPUT : 0;
  o |= s.layerTaps ? shader::TSAO_OPT_LAYER_TAPS : 0;
  o |= s.layerThickness && s.estimator == Estimator::Bitmask ? shader::TSAO_OPT_LAYER_THICKNESS : 0;
  o |= s.movingSamplesInRange ? shader::TSAO_OPT_MOVING_IN_RANGE : 0;
  o |= s.samplesHistoryDisocclusion ? shader::TSAO_OPT_SAMPLES_DISOCCLUSION : 0;
  o |= s.historyConfidence ? shader::TSAO_OPT_CONFIDENCE : 0;
  o |= s.cubicHistory ? shader::TSAO_OPT_CUBIC_HISTORY : 0;
  o |= s.temporalFilter == TemporalFilter::Accumulate ? shader::TSAO_OPT_ACCUMULATE : 0;
  // Young tiles need a history's frame count: off without temporal filtering.
  o |= s.temporal && s.youngEvaluations > 0 ? shader::TSAO_OPT_YOUNG_TAPS : 0;
  return o;
}

// GTAO's falloff and counts, and the bitmask's thickness.
void gtaoConstants(const Settings& s, TsaoConstants& k) {
  const float r = s.radius;
  // GTAO's falloff: full weight up to (1 - gtaoFalloff) r, none at r.
  const float falloffRange = s.gtaoFalloff * r;
  const float falloffFrom = r - falloffRange;
  k.gtaoParams = glm::vec4(-1.0f / falloffRange, falloffFrom / falloffRange + 1.0f, s.gtaoPower, 1.3f);
  k.gtaoCounts = glm::ivec4(s.gtaoSlices, std::max(1, s.tapCount / (2 * s.gtaoSlices)), 0, 0);
  k.bitmaskParams = glm::vec4(s.bitmaskThickness, s.bitmaskDepthThickness, 0.0f, 0.0f);
}

// The sample sequence's per-frame parts (shaders/shared/noise.h), as exact integers.
void sequenceConstants(const Settings& s, std::uint64_t frameIndex, TsaoConstants& k) {
  const std::uint64_t f = frameIndex;
  k.sequence = glm::ivec4(static_cast<int>(s.sampleSequence),
                          static_cast<int>(f % static_cast<std::uint64_t>(shader::TSAO_BLUE_NOISE_SLICES)),
                          static_cast<int>(288u * static_cast<std::uint32_t>(f % 64)), 0);
  // IGN's phase: 5.588238 pixels a frame along both axes, frames modulo 64 (Jimenez et al.):
  // 5.588238 * (0.06711056 + 0.00583715) of the inner fraction, as a 2^32 fraction.
  const double ignPhase = 5.588238 * static_cast<double>(f % 64) * (0.06711056 + 0.00583715);
  const auto fraction = [](double x) {
    return static_cast<int>(static_cast<std::uint32_t>(std::llround((x - std::floor(x)) * 4294967296.0) & 0xFFFFFFFFu));
  };
  // R2's frame offsets n * (0.7548776662, 0.5698402910), exact in 32-bit wrap-around.
  const auto n = static_cast<std::uint32_t>(f);
  k.sequenceOffsets = glm::ivec4(fraction(ignPhase), static_cast<int>(n * shader::TSAO_R2_A),
                                 static_cast<int>(n * shader::TSAO_R2_B), 0);
}

}  // namespace

Status deriveConstants(const Settings& s, const FrameCamera& cam, const FrameShape& shape, TsaoConstants& k) {
  if (Status st = s.validate(); !st) {
    return st;
  }
  if (Status st = checkFrame(cam, shape); !st) {
    return st;
  }
  cameraConstants(s, cam, shape, k);
  filterConstants(s, k);
  mipConstants(s, shape, k);
  k.options = glm::ivec4(optionBits(s, shape), static_cast<int>(s.downsampleDepth), shape.fullWidth, shape.fullHeight);
  k.band = shape.band;
  k.inputBand = shape.inputBand;
  k.motionScale = shape.motionScale;
  gtaoConstants(s, k);
  sequenceConstants(s, cam.frameIndex, k);
  const glm::mat4 toPrev = cam.prevView * glm::inverse(cam.view);
  k.viewToPrevView = toPrev;
  k.prevEye = glm::inverse(toPrev) * glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
  k.viewToPrevClip = cam.prevProjection * toPrev;
  return {};
}

FoldedCode foldedCode(const TsaoConstants& k) {
  FoldedCode c;
  c.options = k.options.x & ~shader::TSAO_OPT_PER_FRAME;
  c.taps = static_cast<std::int32_t>(k.aoPattern.y);
  c.sequence = k.sequence.x;
  c.gtaoSlices = k.gtaoCounts.x;
  c.gtaoSteps = k.gtaoCounts.y;
  c.clampRadius = static_cast<std::int32_t>(k.accumBlur.z);
  return c;
}

Status foldedCodeFor(const Settings& settings, FoldedCode& out) {
  // Any valid camera and size: the folded values depend on the settings alone.
  FrameCamera camera;
  camera.projection = camera.prevProjection = glm::perspective(1.0f, 1.0f, 0.1f, 100.0f);
  FrameShape shape;
  shape.width = shape.height = 16;
  TsaoConstants k{};
  if (Status st = deriveConstants(settings, camera, shape, k); !st) {
    return st;
  }
  out = foldedCode(k);
  return {};
}

}  // namespace tsao
