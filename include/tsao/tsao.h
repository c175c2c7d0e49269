// tsao: Scalable Ambient Obscurance with temporal reprojection.
//
// Input conventions (they hold for every backend):
//   - Images are stored row by row; texel (0, 0) is the first one. Its UV is (0.5, 0.5) / size,
//     and NDC = 2 * uv - 1 (the Vulkan convention: NDC y = -1 is the first row).
//   - Depth is hardware depth in [0, 1] as the caller's projection matrix writes it: standard
//     or reversed Z, finite or infinite far plane. `depthRange` says whether NDC z spans
//     [0, 1] (Vulkan, D3D) or [-1, 1] (OpenGL). Background pixels hold exactly the far value
//     (1 for standard Z, 0 for reversed Z) and get AO 1.
//   - View space is right-handed: the camera looks down -Z, +Y is up in the view matrix.
//   - Projection matrices are perspective (m[2][3] == -1, m[3][3] == 0, glm column-major),
//     and include any jitter and the y flip the renderer uses.
//   - Motion vectors are in UV units with uv_prev = uv + mv: where this pixel's surface was
//     in the previous frame.
//   - Distances (radius, bias) are in scene units, metres by default.
//   - The frame index grows by exactly one per frame; set resetHistory on a camera cut.
#ifndef TSAO_TSAO_H
#define TSAO_TSAO_H

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace tsao {

// What kind of error a Status reports. Callers (and tests) branch on the code; the message is
// for people and names the input and the problem.
enum class ErrorCode : int {
  None = 0,         // not an error
  InvalidSetting,   // a Settings field, or a setting's name or value text, is out of range
  InvalidInput,     // a frame's images or matrices: missing, mismatched sizes, NaN, not perspective
  InvalidArgument,  // a request to the library or harness: a null handle, an unknown name, a value
                    // out of range, options that cannot be combined, a call made out of order
  Io,               // a file or folder cannot be found, opened, read, written or created
  MalformedData,    // bytes that do not parse or break their format's rules (glTF, EXR, JSON,
                    // captures, shots)
  Unsupported,      // well-formed, but outside what tsao (or this build of it) handles
  Device,           // Vulkan, Embree or the window system failed, or lacks what tsao needs
};

// The code's name in kebab case ("invalid-setting"), as summaries and the command print it.
const char* errorCodeName(ErrorCode code);

// The outcome of anything that depends on input: ok, or a code and a readable reason.
class Status {
 public:
  Status() = default;
  static Status error(ErrorCode code, std::string message) { return Status(code, std::move(message)); }
  bool ok() const { return code_ == ErrorCode::None; }
  explicit operator bool() const { return ok(); }
  ErrorCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // The same error, its message prefixed with where it happened ("context: message").
  Status within(std::string_view context) const {
    return ok() ? *this : Status(code_, std::string(context) + ": " + message_);
  }

 private:
  Status(ErrorCode code, std::string message)
      : message_(std::move(message)), code_(code == ErrorCode::None ? ErrorCode::InvalidArgument : code) {}
  std::string message_;
  ErrorCode code_ = ErrorCode::None;
};

// How the depth mips carry the moving bit down the chain.
enum class MovingBitMips : int {
  Sampled = 0,  // the rotated-grid texel's own bit, as SAO's minification copies it
  Or = 1,       // set when any of the four children is moving (conservative)
};

// Dangerous-samples smoothing: keep min(smoothed, current) as printed in the article, or max.
enum class SamplesSmoothing : int { Min = 0, Max = 1 };

// Similarity combination: the article's printed form, or the normalized one (docs/ALGORITHM.md).
enum class SimilarityCombine : int { Printed = 0, Normalized = 1 };

// The per-pixel estimator: SAO's obscurance over a spiral, or GTAO's horizon-based visibility.
enum class Estimator : int {
  Sao = 0,      // McGuire et al. 2012, the article's
  Gtao = 1,     // Jimenez et al. 2016: slices, horizons on both sides, cosine-weighted visibility
  Bitmask = 2,  // Therrien et al. 2023: GTAO's slices, each with 32 sectors that every depth
                // sample marks between its front and its back pushed away by a thickness (so
                // thin occluders hide only what they cover); cosine-weighted visibility
};

// Whether the estimator is horizon based (GTAO's slices: gtaoSlices, gtaoPower, gtaoFalloff
// apply, and it estimates visibility rather than obscurance).
inline bool slicedEstimator(Estimator e) { return e != Estimator::Sao; }

// How taps are spread over pixels and frames (shaders/shared/noise.h, docs/log/DECISIONS.md).
enum class SampleSequence : int {
  HaltonBayer = 0,  // the article's: base-3 Halton rotation, SAO's pixel spin, 4x4 Bayer radius dither
  Ign = 1,          // interleaved gradient noise, moved along the diagonal each frame
  R2Blue = 2,       // R2 from frame to frame over a per-pixel blue-noise offset
  Stbn = 3,         // spatiotemporal blue noise (32x32x16, generated at build time)
  HilbertR2 = 4,    // R2 along a 64x64 Hilbert curve (XeGTAO's)
};

// Disocclusion ratio: prev/current as printed, or min/max of the two (symmetric).
enum class DepthRatio : int { Printed = 0, Symmetric = 1 };

// The temporal filter (shaders/shared/temporal.h, docs/ALGORITHM.md, "The accumulating filter").
enum class TemporalFilter : int {
  Article = 0,     // the article's similarity function: an exponential average whose weight
                   // the depth, velocity and dangerous-samples terms lower
  Accumulate = 1,  // a running mean over up to historyFrames frames: history rejected by its
                   // depth footprint, clamped to the current AO's local statistics, shortened by
                   // anti-lag and the dangerous-samples term; the blur steps back as it grows
};

// The resolution the AO and its temporal filter run at (shaders/shared/resolution.h). The
// inputs and the output stay the caller's full-resolution images.
enum class Resolution : int {
  Full = 0,
  Half = 1,  // ceil(w / 2) x ceil(h / 2): one depth of each 2x2 block kept (downsampleDepth),
             // the AO upsampled to the output by a bilateral filter on depth
};

// Which depth of each 2x2 block the half-resolution pass keeps (with its motion, normal and mask).
enum class DownsampleDepth : int {
  Nearest = 0,       // the block's nearest surface: thin foreground objects survive
  Farthest = 1,      // the farthest
  Checkerboard = 2,  // nearest and farthest in a checkerboard of blocks (as some engines do,
                     // with each texel's own position; tsao's passes reconstruct positions at
                     // texel centres, so on slopes it fails: kept for the measurement)
};

// Every setting of the effect. Each field: meaning; unit; range; default. Settings are
// validated on every frame (validate()); `tsao run --set NAME=VALUE` uses the same names.
// (The members' comments sit in hand-aligned columns that clang-format would reflow.)
// clang-format off
struct Settings {
  // --- The estimator ---
  // The defaults are the quality level `high` (qualitySettings): the bitmask at 6 taps, the
  // second layer's taps where one is given, SAO's article filter. Until 2026-12-24 they were
  // SAO with gtaoPower 1 and no layer (the harness's `default-2026-12`); docs/log/DECISIONS.md,
  // "2026-12-24 (later): the quality levels", has both on the nine scenes.
  Estimator estimator = Estimator::Bitmask;
  int gtaoSlices = 1;              // GTAO slices per pixel per frame; tapCount / (2 * slices)
                                   // steps on each side of a slice; [1, 16]
  float gtaoPower = 1.25f;         // GTAO and the bitmask: visibility^power (1: the estimate as
                                   // is); [0.1, 10]. 1.25: the corner scene's best converged
                                   // value, below the hall's temporal 1.5; tuned on those two
                                   // only (docs/log/DECISIONS.md, "GTAO")
  float gtaoFalloff = 0.05f;       // GTAO: share of the radius over which an occluder fades out
                                   // toward the radius; [0.01, 1]. Near the ray-traced truth's
                                   // hard cut-off: XeGTAO's 0.615 misses it by 2.5x on the
                                   // corner scene (docs/log/DECISIONS.md, "GTAO")
  float bitmaskThickness = 0.5f;   // bitmask: how far behind each depth sample its occluder
                                   // reaches (m); [0.001, 100]. 0.5: best of a sweep on `thin`
                                   // at 6 taps; `tsao tune` on five training scenes moved it to
                                   // 1 m, which the held-out Cornell box refused, so it stays
                                   // (docs/TUNING.md, runs 6 and 7)
  float bitmaskDepthThickness = 0.0f;  // bitmask: thickness added per metre of the pixel's
                                   // distance (Filament's growing thickness); [0, 1]. 0.1 with
                                   // a 0.25 m thickness lowers the error on nine scenes but
                                   // ghosts 6% more on a held-out one (TUNING.md, run 7)
  // --- The second depth layer (an optional input: CpuFrameInputs::secondDepth,
  // vk::FrameImages::secondDepth; docs/ALGORITHM.md, "8. Second depth layer"). Each use is a
  // setting of its own, so that its effect can be measured alone; without a layer neither does
  // anything, and the output is the one-layer output.
  bool layerTaps = true;           // every estimator: each tap also reads the surface behind the
                                   // visible one at its pixel, and whichever occludes more counts
                                   // (SAO: the larger contribution; GTAO: the higher horizon; the
                                   // bitmask: both spans' sectors). On by default: 0.76-0.89x the
                                   // bitmask's error on six scenes, 1.02x on the Cornell box
                                   // (docs/log/DECISIONS.md, "2026-12-24"); nothing without a layer
  bool layerThickness = false;     // bitmask: a sample's occluder reaches back to the layer's
                                   // surface behind it (the back faces' depth gives the object's
                                   // own thickness) instead of bitmaskThickness; where nothing
                                   // is behind, bitmaskThickness still
  bool bentNormals = false;        // also estimate the bent normal (the cosine-weighted mean
                                   // unoccluded direction, view space) from the slices, through
                                   // the temporal filter: gtao and bitmask only. CPU:
                                   // CpuFrameResult::bentNormals; Vulkan: FrameImages::bentNormals
                                   // (docs/ALGORITHM.md, "3d. Bent normals")

  // --- Resolution ---
  Resolution resolution = Resolution::Full;
  DownsampleDepth downsampleDepth = DownsampleDepth::Nearest;  // nearest: closest to the
                                   // ray-traced truth on 7 of 8 scenes; checkerboard fails (3-12x
                                   // the error): docs/log/DECISIONS.md, "2026-12-18 (later)"

  // --- Obscurance (SAO) ---
  float radius = 1.0f;             // world-space sample radius; scene units; (0, 100]
  float intensity = 0.36f;         // darkening strength; [0, 10]. From `tsao tune` (0.358):
                                   // closer to the ray-traced obscurance than 0.4 on all eight
                                   // scenes measured, most on the glTF ones (docs/TUNING.md)
  float bias = 0.01f;              // surface offset against self-occlusion; scene units; [0, 1]
  int tapCount = 6;                // depth taps per pixel per frame (article: 6); [1, 64]
  int spiralTurns = 5;             // spiral turns, best coprime with tapCount; [1, 64]
  int mipLevels = 6;               // depth mip levels including level 0 (SAO: 6); [1, 8]
  bool haltonRotation = true;      // per-frame spiral rotation from base-3 Halton (8 terms)
  bool pixelSpin = true;           // per-pixel spiral rotation (SAO's hash)
  bool radiusDither = true;        // 4x4 Bayer offset of the tap radius
  SampleSequence sampleSequence = SampleSequence::Ign;  // what turns and offsets the taps
                                   // per pixel and frame; any but halton-bayer replaces the
                                   // three switches above
  MovingBitMips movingBitMips = MovingBitMips::Sampled;  // measured: docs/log/DECISIONS.md

  // --- Temporal reprojection (the article's similarity function) ---
  bool temporal = true;            // accumulate through time; false: each frame stands alone
  bool linearAccumulation = true;  // accumulate 1 - obscurance before SAO's clamp at 0 and clamp
                                   // the output, so the average converges to the many-tap value
  bool depthTerm = true;           // disocclusion term
  bool velocityTerm = true;        // velocity term
  bool samplesTerm = true;         // dangerous-samples term
  float depthMinSimilarity = 0.0f;       // DEPTH_MIN_SIMILARITY; [0, 1]
  DepthRatio depthRatio = DepthRatio::Symmetric;
  // The similarity constants were set by hand on the hall; `tsao tune` found no change that
  // improves every held-out scene (LOW 0.98 and smoothing 0.825 help the training scenes and
  // ghost more on the Cornell box), so they stay (docs/TUNING.md).
  float velocityScalar = 0.05f;          // VELOCITY_SCALAR; per pixel/frame; [0, 10]
  float lowVelocitySimilarity = 0.9f;    // LOW_VELOCITY_SIMILARITY: history weight when still; [0, 0.99]
  float highVelocitySimilarity = 0.3f;   // HIGH_VELOCITY_SIMILARITY; [0, lowVelocitySimilarity]
  float movingSamplesScalar = 0.5f;      // MOVING_SAMPLES_SCALAR, per moving tap; [0, 10]
  float movingSamplesMinSimilarity = 0.1f;  // MOVING_SAMPLES_MIN_SIMILARITY; [0, lowVelocitySimilarity]
  float samplesSmoothing = 0.9f;         // lerp factor toward the previous samples term; [0, 1]
  bool movingSamplesInRange = false;     // count only moving taps within the radius of the pixel
                                         // (those that can occlude it), not every tap that
                                         // lands on a mover's pixels: docs/ALGORITHM.md, decision 9
  bool samplesHistoryDisocclusion = false;  // the stored samples term is history too: weight it
                                            // by the disocclusion term, so a surface uncovered
                                            // by a mover does not inherit the mover's term
                                            // (docs/ALGORITHM.md, decision 10)
  bool historyConfidence = true;   // count the frames each pixel's history holds and cap its
                                   // weight at n / (n + 1): a running mean after a cut or a
                                   // disocclusion, the exponential average after 1 / (1 - LOW)
                                   // frames (docs/ALGORITHM.md, decision 11)
  bool cubicHistory = false;       // fetch the history with a Catmull-Rom filter (16 texels,
                                   // clamped to the 4 nearest) instead of bilinear, which blurs
                                   // the history a little more every frame the view moves
  SamplesSmoothing samplesSmoothingMode = SamplesSmoothing::Max;
  SimilarityCombine combine = SimilarityCombine::Normalized;
  float motionMovingThreshold = 0.25f;   // pixels of non-camera motion that mark a pixel moving
                                         // when no moving mask is given; [0, 100]

  // --- The accumulating filter (temporalFilter = accumulate) ---
  // It replaces the depth, velocity and combination terms above; the dangerous-samples
  // settings, cubicHistory and the blur settings still apply. Each default below says what it was
  // measured on (docs/log/DECISIONS.md, "2026-12-18: the accumulating filter"); the eight scenes'
  // tables there are for these values.
  TemporalFilter temporalFilter = TemporalFilter::Article;
  int historyFrames = 16;            // most frames the running mean holds: the history weight's
                                     // ceiling is (n - 1) / n; [2, 255]. 16: 32 is as good on the
                                     // still lab scenes and worse on every moving one (the eight
                                     // scenes; 10 and 24 tried on the hall)
  float footprintTolerance = 0.01f;  // a history texel is the same surface when its camera
                                     // distance is within this share of the expected one, plus
                                     // the local depth slope; [0.001, 1]. NRD's 1%, not tuned
  float historyClampSigma = 1.5f;    // clamp the history to mean +- this many standard deviations
                                     // of this frame's AO around the pixel; 0: no clamp; [0, 10].
                                     // 1.5 (NRD: 1.1-2): 0.3-3 tried on the hall and the Cornell
                                     // box, within 0.001 of it on the hall's error
  int historyClampRadius = 1;        // the window of that mean: (2r + 1)^2 pixels; [1, 2]
  float antiLag = 1.0f;              // shorten the history by the share of the clamp's half-width
                                     // the clamp moved it, times this; 0: off; [0, 10]. 1, not
                                     // tuned: 0 measured the same on the hall (0.0234 / 0.0233)
  float viewChangeScale = 0.0f;      // the frames the history may hold fall as
                                     // historyFrames / (1 + this * view change), the view change
                                     // in degrees a frame (the angle between the current and the
                                     // previous camera's rays to the point, plus the relative
                                     // change of its distance as 1% = 0.57 degree), so that the
                                     // history follows the screen-space reference as it moves with
                                     // the view; 0: off (the default); [0, 100]. 8 (1-20 tried on
                                     // the Cornell box and 2-8 on the hall) was the default until
                                     // 2026-12-24: against the truth and by stability, 0 is better
                                     // on the eight scenes (docs/log/DECISIONS.md, 2026-12-24)
  float blurHistoryScale = 0.0f;     // blur strength 1 / sqrt(1 + frames * this) of the history's
                                     // frame count (its off-centre weights); 0: the full blur at
                                     // every age (the default: the article's filter keeps it);
                                     // the accumulate preset uses 1 (0.25-2 tried on the hall
                                     // and close-pass); [0, 10]
  float blurMinStrength = 0.25f;     // the least blur strength that scale leaves; [0, 1]. 0.25:
                                     // 0 to 0.5 tried on the hall and close-pass (0.5: closer to
                                     // the truth by 2%, further from the reference by 12%)
  float historyFixStride = 0.0f;     // the history fix: while a pixel's history is short its blur
                                     // taps lie this many pixels apart at a history of 0 frames,
                                     // this / (1 + n) at n frames (never closer than blurStride),
                                     // and favour neighbours with a longer history (NRD's
                                     // history fix, RELAX's radius law: docs/ALGORITHM.md, 4c);
                                     // needs temporal; 0: off; [0, 8]
  int youngEvaluations = 0;          // more taps where the history is short: an 8x8 tile in which
                                     // some pixel's reprojected history holds fewer than
                                     // youngFrames frames evaluates every pixel this many times
                                     // more, each with this frame's pattern shifted, and averages
                                     // (the budget: at most 1 + this times the taps, in young
                                     // tiles only; CpuFrameResult::tapsPerPixel reports the mean;
                                     // docs/ALGORITHM.md, 4d); needs temporal; 0: off; [0, 3]
  float youngFrames = 2.0f;          // that history length, the count taken to the nearest
                                     // whole frame; [1, 16]. 2: histories of 0 and 1 frames, the
                                     // ages 0 and 1 of young_error; not tuned

  // --- Bilateral blur (SAO) ---
  bool blur = true;                // separable depth-aware blur of the output
  int blurRadius = 2;              // taps on each side (SAO: 4); [1, 8]
  int blurStride = 1;              // pixels between taps (SAO: 2); [1, 4]. With temporal
                                   // accumulation SAO's wider blur only adds bias: docs/log/DECISIONS.md
  float blurSigma = 2.0f;          // Gaussian sigma, in taps; [0.5, 8]
  float blurSharpness = 1.0f;      // edge sharpness (SAO EDGE_SHARPNESS); [0, 10]
  bool blurHistory = false;        // store the blurred AO as history (else only the output is blurred)

  Status validate() const;
};
// clang-format on

// Quality levels: estimator, resolution, taps, guard band and the second layer's use, chosen by
// their error against the ray-traced visibility on nine scenes, with one depth layer and no band
// (what engines give), and their cost on both backends (docs/log/DECISIONS.md, "2026-12-25
// (later): the levels on what an engine gives"; docs/log/PERFORMANCE.md). Each is the bitmask
// under the article's filter, with layerTaps on (it reads a second depth layer where the caller
// gives one, and costs nothing where it does not). Each differs from the defaults (`high`) only
// in what it names.
enum class Quality : int {
  Low = 0,     // half resolution, 8 taps (4 a side), no band: the cheapest (0.51x the 2026-12
               // default's frame on lavapipe), 0.71-0.95x GTAO's error; the half frame flickers
               // up to 1.16x more and loses the thinnest occluders (each half texel is 4 pixels)
  Medium = 1,  // half resolution, 12 taps (6 a side), gtaoPower 1.1, no band: 0.55-0.94x GTAO's
               // error for 0.54x the 2026-12 default's frame, closer to the truth than `high`
               // (on one layer) on eight of nine scenes (not the Cornell box); up to 1.17x its
               // stability measure, half its ghosting
  High = 2,    // the defaults: full resolution, 6 taps, a guard band of 6% of the height
  Ultra = 3,   // full resolution, 12 taps on one slice (6 a side), the band: the closest to the
               // truth on seven of nine scenes (4-7% further than `high` on the Cornell box and
               // `thin`), for 1.6x `high`'s AO pass
};
Settings qualitySettings(Quality level);
// The guard band the level was chosen with, as a share of the output's height on every side (0:
// none), and in pixels for an output `outputHeight` high (rounded up). The caller renders its
// inputs that much wider (guardBandRect, inputProjection); without the band the level still
// runs, a little further from the truth where occluders leave the screen.
float qualityBandShare(Quality level);
int qualityGuardBand(Quality level, int outputHeight);
// The level's name ("low", "medium", "high", "ultra").
std::string_view qualityName(Quality level);

// One entry of the settings table: what `--set`, reports and --help use.
struct SettingInfo {
  std::string_view name;
  std::string_view help;                  // one line: meaning, unit, range
  std::vector<std::string_view> choices;  // enum names, empty for numbers and booleans
  bool isBool = false;
  bool isInt = false;
};

// All settings, in declaration order.
const std::vector<SettingInfo>& settingsTable();
// Sets one setting by name from text ("6", "0.9", "true", "or"). Range is checked by validate().
Status setSetting(Settings& settings, std::string_view name, std::string_view value);
// The setting's current value as text (numbers, true/false, enum names).
std::string getSetting(const Settings& settings, std::string_view name);

enum class DepthRange : int {
  ZeroToOne = 0,      // NDC z in [0, 1]: Vulkan, D3D
  MinusOneToOne = 1,  // NDC z in [-1, 1]: OpenGL
};

// The per-frame camera and bookkeeping, for every backend.
struct FrameCamera {
  glm::mat4 view{1.0f};
  glm::mat4 projection{1.0f};
  glm::mat4 prevView{1.0f};
  glm::mat4 prevProjection{1.0f};
  std::uint64_t frameIndex = 0;  // grows by one per frame
  bool resetHistory = false;     // true on a cut: history is not used this frame
  DepthRange depthRange = DepthRange::ZeroToOne;
};

// The guard band: inputs larger than the output, so that taps near the output's edges read
// depth that lies off its screen (G3D renders a depth band for SAO the same way). The output is
// this rectangle of the inputs, in input pixels: x, y its first pixel, width x height its size
// (the output image's and the history's size). All zero (the default): the whole input, as
// without a band. With a band the caller renders the inputs (depth, motion, normals, mask) with
// a projection that covers the whole input image, and hands tsao that projection (FrameCamera's
// projection and prevProjection are the inputs') and motion in the inputs' UV units; the taps
// read the band, and the output, its history and its blur cover the rectangle only.
// inputProjection() gives the projection to render the inputs with, for a camera that shows the
// output. A band costs its pixels in the two depth passes only (docs/log/PERFORMANCE.md).
struct OutputRect {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;

  bool whole() const { return x == 0 && y == 0 && width == 0 && height == 0; }
  bool operator==(const OutputRect&) const = default;
};

// The output rect of inputs with `band` pixels on every side of a width x height output
// (inputs (width + 2 band) x (height + 2 band)).
inline OutputRect guardBandRect(int width, int height, int band) { return OutputRect{band, band, width, height}; }

// Checks `rect` against inputs of inputWidth x inputHeight and resolves the default (all zero)
// to the whole input. The message names the rect and the inputs' size.
Status resolveOutputRect(const OutputRect& rect, int inputWidth, int inputHeight, OutputRect& out);

// The projection that renders the inputs of `rect` (inputWidth x inputHeight) so that the
// rect shows exactly what `outputProjection` shows over the output's own size: the same
// camera with a wider view. outputProjection() is its inverse.
glm::mat4 inputProjection(const glm::mat4& outputProjection, const OutputRect& rect, int inputWidth, int inputHeight);

// The sizes a frame of inputWidth x inputHeight with `rect` runs at (for sizing the Vulkan
// backend's debug images, or reading its CSZ image): the output (the rect's size), the
// pipeline's frame (the output's, or at half resolution ceil(w / 2) x ceil(h / 2) of it), and the
// CSZ chain's level 0 (the pipeline's frame and its guard band, which starts chainX, chainY
// texels before the frame's first pixel).
struct FrameExtents {
  int outputWidth = 0;
  int outputHeight = 0;
  int pipelineWidth = 0;
  int pipelineHeight = 0;
  int chainWidth = 0;
  int chainHeight = 0;
  int chainX = 0;
  int chainY = 0;
};
Status frameExtents(int inputWidth, int inputHeight, const OutputRect& rect, Resolution resolution, FrameExtents& out);
glm::mat4 outputProjection(const glm::mat4& inputProjection, const OutputRect& rect, int inputWidth, int inputHeight);

// The checks both backends make of each FrameCamera matrix, for code that reads matrices from
// elsewhere (a capture loader) and wants the same error first: a projection must be a finite
// perspective matrix, a view matrix finite and invertible. `what` names the matrix in the message.
Status checkProjection(const glm::mat4& m, std::string_view what);
Status checkView(const glm::mat4& m, std::string_view what);

// Time of each pass of one frame, milliseconds: wall clock on the CPU backend, GPU
// timestamps on the Vulkan backend.
struct PassTimes {
  double validate = 0;  // input checks (CPU backend; 0 on the GPU)
  double csz = 0;
  double mips = 0;
  double ao = 0;
  double temporal = 0;
  double blur = 0;
  double resample = 0;  // half resolution: the downsample and the upsample (0 at full)
  double total = 0;

  PassTimes& operator+=(const PassTimes& o) {
    validate += o.validate;
    csz += o.csz;
    mips += o.mips;
    ao += o.ao;
    temporal += o.temporal;
    blur += o.blur;
    resample += o.resample;
    total += o.total;
    return *this;
  }
  // The mean of `n` accumulated frames.
  PassTimes operator/(double n) const {
    return {validate / n, csz / n, mips / n, ao / n, temporal / n, blur / n, resample / n, total / n};
  }
};

// The bent normal's encoding in the Vulkan backend's output (FrameImages::bentNormals,
// R16G16_SNORM): octahedral, a unit vector folded onto [-1, 1]^2 (shaders/shared/bent.h).
// decodeBentNormal returns a unit vector; encodeBentNormal takes one.
glm::vec2 encodeBentNormal(glm::vec3 unit);
glm::vec3 decodeBentNormal(glm::vec2 encoded);

// The base-3 Halton rotation of frame `frameIndex` (radians; cycles every 8 frames).
float haltonRotation(std::uint64_t frameIndex);
// The i-th term (i >= 1) of the base-3 radical inverse.
float radicalInverse3(std::uint32_t i);

}  // namespace tsao

#endif
