// The harness's G-buffer source: Embree primary rays through pixel centres give what an engine
// would hand tsao (hardware depth, view-space normals, exact motion vectors, a moving mask).
#ifndef TSAO_HARNESS_GBUFFER_H
#define TSAO_HARNESS_GBUFFER_H

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "harness/scene/scene.h"
#include "tsao/cpu.h"

namespace tsao::harness {

enum class DepthConvention { Standard, Reversed, ReversedInfinite };

// Parses "standard", "reversed", "reversed-infinite".
bool parseDepthConvention(std::string_view text, DepthConvention& out);
std::string depthConventionName(DepthConvention c);

// The view-space direction (z = -1, so its parameter is the camera distance) through `ndc`
// under perspective projection `proj`.
glm::vec3 viewDirection(glm::vec2 ndc, const glm::mat4& proj);

// A Vulkan-style projection (NDC z in [0, 1], y flipped so NDC y = -1 is the first row).
glm::mat4 makeProjection(float fovYDegrees, float aspect, float nearPlane, float farPlane, DepthConvention c);

// What a frame of a scene shows, for any renderer of it: the camera of this frame and the
// previous one (the same at frame 0 and at cuts, with resetHistory set), and each mover's
// object-to-world transform now and at the previous frame.
struct FrameState {
  FrameCamera camera;
  std::vector<glm::mat4> movers;
  std::vector<glm::mat4> prevMovers;
};
FrameState frameState(const Scene& scene, int frame, int width, int height, DepthConvention convention);
// The same for any camera (a person flying it): this and the previous pose, the movers at times
// t and tPrev (seconds); frameIndex 0 and no reset, for the caller to set.
FrameState poseState(const Scene& scene, const CameraPose& now, const CameraPose& before, double t, double tPrev,
                     int width, int height, DepthConvention convention);

struct GBuffer {
  int width = 0;
  int height = 0;
  FrameCamera camera;                // matrices of this frame and the previous one
  std::vector<float> depth;          // hardware depth
  std::vector<glm::vec2> motion;     // uv_prev - uv
  std::vector<std::uint8_t> moving;  // 1 on moving objects
  std::vector<glm::vec3> normals;    // view space, facing the camera
  std::vector<float> viewDepth;      // camera distance (metres); 0 for background
  // What the quality metrics need to follow surface points through time (docs/METRICS.md).
  std::vector<glm::vec3> position;         // world-space surface point; 0 for background
  std::vector<std::uint16_t> object;       // 0: static scene or background; i + 1: mover i
  std::vector<glm::mat4> moverTransforms;  // object to world of each mover at this frame
  std::vector<glm::vec4> moverSpheres;     // world bounding sphere (centre, radius) of each mover
  // A capture may come without normals or a moving mask; scenes always have both.
  bool hasNormals = true;
  bool hasMovingMask = true;
  // The second depth layer (hardware depth of the nearest surface at least a separation behind
  // the visible one along the pixel's ray; the far value where none), when rendered.
  std::vector<float> secondDepth;

  // The guard band (tsao.h, OutputRect), when the frame has one: the effect's inputs over a
  // wider view of the same camera, the fields above being its inner rect (the output's
  // G-buffer, which the references, the truth and the metrics use). width 0: no band.
  struct Band {
    int width = 0;  // the inputs' size
    int height = 0;
    OutputRect rect;     // the output in them
    FrameCamera camera;  // the inputs' projections (inputProjection), the same views
    std::vector<float> depth;
    std::vector<glm::vec2> motion;
    std::vector<std::uint8_t> moving;
    std::vector<glm::vec3> normals;
    std::vector<float> secondDepth;  // when the frame has a second layer
  } band;

  // Views for CpuEffect: with `band` pixels of guard band around the output (-1: as much as was
  // rendered, none without a band; 0: the fields above; a band narrower than the rendered one:
  // its inner part, with the projection of that view); normals only when `withNormals`, the mask
  // only when `withMask` (and only those the G-buffer has). A band wider than was rendered is a
  // programmer's error (the run renders the widest its configurations ask for).
  // withLayer: the second depth layer too, where the G-buffer has one.
  CpuFrameInputs inputs(bool withNormals, bool withMask = true, int band = -1, bool withLayer = false) const;
  // The guard band rendered: pixels on every side (0: none).
  int bandWidth() const { return band.width == 0 ? 0 : band.rect.x; }
};

// How the truth's rays go through Embree: packets of eight (rtcIntersect8), or Embree's stream
// path (rtcIntersectNM, incoherent). The same rays and the same hits either way; the harness
// traces packets, which measured as fast (docs/log/PERFORMANCE.md).
enum class TracePath { Packet8, Stream };

// Ray-traced ground truth (definitions: docs/METRICS.md).
struct TruthOptions {
  float radius = 1.0f;  // world-space ray length: the effect's radius
  int rays = 256;       // cosine-weighted rays per pixel, a multiple of 8 (the harness uses >= 256)
  TracePath path = TracePath::Packet8;
};

// Rays a second inside Embree alone (not making the rays, not tallying them) by each path, over
// the truth's rays of one frame (GBufferSource::measureTracePaths).
struct TraceRates {
  double rays = 0;     // rays traced by each path
  double packet8 = 0;  // rays a second, packets of eight
  double stream = 0;   // rays a second, the stream path
};

// Ambient occlusion and SAO-style obscurance at surface points, each with the standard error
// of its Monte Carlo estimate (sample standard deviation / sqrt(rays)).
struct TruthImages {
  Image visibility;       // 1 - fraction of rays that hit within the radius
  Image obscurance;       // 1 - mean of SAO's falloff (1 - t^2 / r^2)^3 over the rays
  Image visibilityError;  // standard error of `visibility`
  Image obscuranceError;  // standard error of `obscurance`
  // View space: the cosine-weighted mean of the unoccluded ray directions (the true bent
  // normal, unit); the surface normal where every ray is blocked; zero on background.
  std::vector<glm::vec3> bentNormal;
  // 1 on pixels within the radius of, and behind, an occluder thinner than kThinOccluder
  // (thin.h); filled by the scene sources, empty where there is no scene.
  std::vector<std::uint8_t> behindThin;
};

// The first surface along a ray.
struct RayHit {
  float distance = 0.0f;
  glm::vec3 normal{0.0f};  // unit geometric normal, world space, outward from the front face
                           // (counter-clockwise winding, glTF's convention)
};

class GBufferSource {
 public:
  // Never throws. Where Embree cannot start, status() says so, and every query below answers
  // nothing: render() and traceGroundTruth() leave empty images (which the effect and the run
  // refuse by name), castRay() no hit, traceAtPoints() no values. `embreeConfig`: Embree's device
  // configuration (rtcNewDevice's string, e.g. "threads=2"); empty: its defaults.
  GBufferSource(const Scene& scene, DepthConvention convention, const std::string& embreeConfig = {});
  ~GBufferSource();
  const Status& status() const;
  GBufferSource(const GBufferSource&) = delete;
  GBufferSource& operator=(const GBufferSource&) = delete;

  // Renders frame `frame` (its previous frame is frame - 1, except at frame 0 and cuts, where
  // the previous camera is this one and resetHistory is set). band > 0: also the effect's
  // inputs with that many pixels of guard band on every side (GBuffer::band).
  // layerSeparation > 0: also the second depth layer, the nearest surface at least that far
  // (scene units) behind the first along each pixel's ray (GBuffer::secondDepth).
  void render(int frame, int width, int height, GBuffer& out, int band = 0, float layerSeparation = 0.0f);

  // The ground truth at every pixel of `gb`, which must be this source's latest render();
  // background pixels are 1 with error 0. Deterministic: the same frame gives the same images.
  void traceGroundTruth(const GBuffer& gb, const TruthOptions& options, TruthImages& out);

  // What Embree reaches on the truth's rays of `gb` (this source's latest render()), by each
  // trace path: the hardware's figure that the harness's truth rate is measured against.
  TraceRates measureTracePaths(const GBuffer& gb, const TruthOptions& options);

  // The same estimator at given world points and unit normals, in the scene as of the latest
  // render() (or as built, before any): fills the four values of each point, in the order of
  // TruthImages' fields.
  void traceAtPoints(const std::vector<glm::vec3>& points, const std::vector<glm::vec3>& normals,
                     const TruthOptions& options, std::vector<glm::vec4>& out);

  // The first surface along the ray within `maxDistance`, in the scene as of the latest render()
  // (or as built, before any); empty when it hits nothing. `direction` need not be unit length.
  std::optional<RayHit> castRay(glm::vec3 origin, glm::vec3 direction, float maxDistance) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tsao::harness

#endif
