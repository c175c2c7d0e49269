#include "harness/scene/gbuffer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <vector>

#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace tsao::harness {
namespace {

// Rays start this far above the surface (metres) so that they do not hit it again: about 50x
// the float rounding of a hit point 20 m from the origin, and 0.1% of the default radius.
constexpr float kRayOffset = 1e-3f;

// An orthonormal basis around unit n (Duff et al., "Building an Orthonormal Basis, Revisited").
void basisAround(glm::vec3 n, glm::vec3& t, glm::vec3& b) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float c = n.x * n.y * a;
  t = glm::vec3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
  b = glm::vec3(c, sign + n.y * n.y * a, -n.y);
}

std::uint32_t hash32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

float unitFloat(std::uint32_t bits) { return static_cast<float>(bits >> 8) * 0x1p-24f; }

float radicalInverse2(std::uint32_t i) {
  i = (i << 16) | (i >> 16);
  i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
  i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
  i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
  i = ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
  return static_cast<float>(i) * 0x1p-32f;
}

// The truth's rays at one point: a Hammersley set mapped to the cosine-weighted hemisphere,
// shifted per point by `seed` (Cranley-Patterson rotation). Ray i lands in lane i % 8 of packet
// i / 8 (the layout rtcIntersect8 reads).
void truthRays(glm::vec3 p, glm::vec3 n, std::uint32_t seed, const TruthOptions& o, RTCRayHit8* packets) {
  glm::vec3 t;
  glm::vec3 b;
  basisAround(n, t, b);
  const float shiftX = unitFloat(hash32(seed));
  const float shiftY = unitFloat(hash32(seed ^ 0x9e3779b9u));
  const glm::vec3 org = p + n * kRayOffset;
  for (int i = 0; i < o.rays; ++i) {
    RTCRayHit8& rh = packets[i / 8];
    const int lane = i % 8;
    float u = (static_cast<float>(i) + 0.5f) / static_cast<float>(o.rays) + shiftX;
    float v = radicalInverse2(static_cast<std::uint32_t>(i)) + shiftY;
    u -= std::floor(u);
    v -= std::floor(v);
    const float radial = std::sqrt(u);
    const float phi = 6.28318530718f * v;
    const glm::vec3 d =
        t * (radial * std::cos(phi)) + b * (radial * std::sin(phi)) + n * std::sqrt(std::max(0.0f, 1.0f - u));
    rh.ray.org_x[lane] = org.x;
    rh.ray.org_y[lane] = org.y;
    rh.ray.org_z[lane] = org.z;
    rh.ray.dir_x[lane] = d.x;
    rh.ray.dir_y[lane] = d.y;
    rh.ray.dir_z[lane] = d.z;
    rh.ray.tnear[lane] = 0.0f;
    rh.ray.tfar[lane] = o.radius;
    rh.ray.time[lane] = 0.0f;
    rh.ray.mask[lane] = 0xFFFFFFFFu;
    rh.ray.id[lane] = static_cast<unsigned>(i);
    rh.ray.flags[lane] = 0;
    rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
  }
}

// Traces `count` packets of eight through Embree by the chosen path.
void traceRays(RTCScene scene, TracePath path, RTCRayHit8* packets, int count) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  if (path == TracePath::Stream) {
    // The stream path (rtcIntersectNp would need separate arrays; NM takes the packets as
    // they are), told the rays are incoherent, as a hemisphere's rays are.
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    rtcIntersectNM(scene, &ctx, reinterpret_cast<RTCRayHitN*>(packets), 8, static_cast<unsigned>(count),
                   sizeof(RTCRayHit8));
    return;
  }
  alignas(32) const int valid[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
  for (int i = 0; i < count; ++i) {
    rtcIntersect8(valid, scene, &ctx, &packets[i]);
  }
}

// The ground truth at one point from its traced rays: `values` (visibility, obscurance, their
// standard errors) and `bent`, the mean direction of the rays that hit nothing, which for
// cosine-weighted rays is the cosine-weighted mean unoccluded direction (unit; zero where every
// ray is blocked).
struct PointTruth {
  glm::vec4 values;
  glm::vec3 bent;
};

PointTruth tallyTruth(const RTCRayHit8* packets, const TruthOptions& o) {
  const float r2 = o.radius * o.radius;
  double hits = 0.0;
  double obscured = 0.0;
  double obscuredSq = 0.0;
  glm::vec3 open(0.0f);
  for (int i = 0; i < o.rays; ++i) {
    const RTCRayHit8& rh = packets[i / 8];
    const int lane = i % 8;
    if (rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) {
      open += glm::vec3(rh.ray.dir_x[lane], rh.ray.dir_y[lane], rh.ray.dir_z[lane]);
      continue;
    }
    const float dist = rh.ray.tfar[lane];
    const float f = std::max(0.0f, 1.0f - dist * dist / r2);
    const double rho = static_cast<double>(f) * f * f;
    hits += 1.0;
    obscured += rho;
    obscuredSq += rho * rho;
  }
  const double count = o.rays;
  const double hitMean = hits / count;
  const double obsMean = obscured / count;
  // Sample variances (Bessel-corrected), then the standard error of each mean.
  const double hitVar = hitMean * (1.0 - hitMean) * count / (count - 1.0);
  const double obsVar = std::max(0.0, obscuredSq / count - obsMean * obsMean) * count / (count - 1.0);
  const float openLength = glm::length(open);
  return {{static_cast<float>(1.0 - hitMean), static_cast<float>(1.0 - obsMean),
           static_cast<float>(std::sqrt(hitVar / count)), static_cast<float>(std::sqrt(obsVar / count))},
          openLength > 0.0f ? open / openLength : glm::vec3(0.0f)};
}

// Per-thread packet storage for one point's rays.
std::vector<RTCRayHit8>& packetBuffer(const TruthOptions& o) {
  thread_local std::vector<RTCRayHit8> packets;
  packets.resize(static_cast<std::size_t>(o.rays / 8));
  return packets;
}

// The ground truth at one point (rays: truthRays; result: tallyTruth).
PointTruth traceOnePoint(RTCScene scene, glm::vec3 p, glm::vec3 n, std::uint32_t seed, const TruthOptions& o) {
  std::vector<RTCRayHit8>& packets = packetBuffer(o);
  truthRays(p, n, seed, o, packets.data());
  traceRays(scene, o.path, packets.data(), o.rays / 8);
  return tallyTruth(packets.data(), o);
}

// A ray for rtcIntersect1 (no hit yet).
RTCRayHit rayHit(glm::vec3 org, glm::vec3 dir, float tnear, float tfar) {
  RTCRayHit rh{};
  rh.ray.org_x = org.x;
  rh.ray.org_y = org.y;
  rh.ray.org_z = org.z;
  rh.ray.dir_x = dir.x;
  rh.ray.dir_y = dir.y;
  rh.ray.dir_z = dir.z;
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace

struct GBufferSource::Impl {
  Scene scene;  // a copy: the source outlives any temporary it was built from
  DepthConvention convention;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> moverScenes;
  std::vector<RTCGeometry> instances;
  std::vector<unsigned> instanceIds;
  std::vector<glm::vec4> moverBounds;  // object-space bounding sphere of each mover
  std::vector<glm::mat4> moverNow;     // each mover's transform as of the latest render()

  // Where trace() writes a frame's pixels (row by row, width x height); null: not wanted.
  struct TraceTargets {
    float* depth;
    glm::vec2* motion;
    std::uint8_t* moving;
    glm::vec3* normals;
    float* viewDepth;  // with position
    glm::vec3* position;
    std::uint16_t* object;
    float* secondDepth;  // the second depth layer
  };
  // Primary rays through the pixel centres of a width x height frame under `proj` (the movers
  // already committed as `state` places them): the G-buffer an engine would hand tsao.
  // With out.secondDepth, also the nearest surface at least `separation` behind each hit.
  void trace(const FrameState& state, const glm::mat4& proj, const glm::mat4& prevProj, int width, int height,
             const TraceTargets& out, float separation);

  Status status;  // why Embree did not start; then every query answers nothing

  Impl(const Scene& s, DepthConvention c, const std::string& config) : scene(s), convention(c) {
    device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
    if (device == nullptr) {
      status = Status::error(ErrorCode::Device,
                             fmt::format("Embree: rtcNewDevice failed (error {}): no ray tracing for scene {}",
                                         static_cast<int>(rtcGetDeviceError(nullptr)), s.name));
      return;
    }
    top = rtcNewScene(device);
    attach(top, makeTriangles(s.staticMesh));
    for (const MovingObject& m : s.movers) {
      RTCScene sub = rtcNewScene(device);
      attach(sub, makeTriangles(m.mesh));
      rtcCommitScene(sub);
      RTCGeometry inst = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(inst, sub);
      glm::mat4 identity(1.0f);
      rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, glm::value_ptr(identity));
      rtcCommitGeometry(inst);
      instanceIds.push_back(rtcAttachGeometry(top, inst));
      moverScenes.push_back(sub);
      instances.push_back(inst);
      moverBounds.push_back(boundingSphere(m.mesh));
      moverNow.push_back(identity);
    }
    rtcCommitScene(top);
  }

  ~Impl() {
    for (RTCGeometry g : instances) {
      rtcReleaseGeometry(g);
    }
    for (RTCScene sc : moverScenes) {
      rtcReleaseScene(sc);
    }
    if (top != nullptr) {
      rtcReleaseScene(top);
    }
    if (device != nullptr) {
      rtcReleaseDevice(device);
    }
  }

  static glm::vec4 boundingSphere(const Mesh& mesh) {
    glm::vec3 lo(1e30f);
    glm::vec3 hi(-1e30f);
    for (const glm::vec3& p : mesh.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    const glm::vec3 c = 0.5f * (lo + hi);
    float r = 0.0f;
    for (const glm::vec3& p : mesh.positions) {
      r = std::max(r, glm::length(p - c));
    }
    return {c, r};
  }

  // The scene holds its own reference; ours goes.
  static void attach(RTCScene scene, RTCGeometry g) {
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }

  RTCGeometry makeTriangles(const Mesh& mesh) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.positions.size()));
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
      v[3 * i] = mesh.positions[i].x;
      v[3 * i + 1] = mesh.positions[i].y;
      v[3 * i + 2] = mesh.positions[i].z;
    }
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(unsigned), mesh.triangles.size()));
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      idx[3 * i] = mesh.triangles[i].x;
      idx[3 * i + 1] = mesh.triangles[i].y;
      idx[3 * i + 2] = mesh.triangles[i].z;
    }
    rtcCommitGeometry(g);
    return g;
  }
};

GBufferSource::GBufferSource(const Scene& scene, DepthConvention convention, const std::string& embreeConfig)
    : impl_(std::make_unique<Impl>(scene, convention, embreeConfig)) {}
GBufferSource::~GBufferSource() = default;

const Status& GBufferSource::status() const { return impl_->status; }

void GBufferSource::render(int frame, int width, int height, GBuffer& out, int band, float layerSeparation) {
  Impl& m = *impl_;
  if (!m.status) {
    out = GBuffer{};  // empty: the effect refuses it by name ("depth image is missing")
    return;
  }
  const Scene& sc = m.scene;
  const FrameState state = frameState(sc, frame, width, height, m.convention);
  out.camera = state.camera;
  const std::vector<glm::mat4>& cur = state.movers;
  for (std::size_t i = 0; i < sc.movers.size(); ++i) {
    rtcSetGeometryTransform(m.instances[i], 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, glm::value_ptr(cur[i]));
    rtcCommitGeometry(m.instances[i]);
  }
  rtcCommitScene(m.top);
  m.moverNow = cur;
  out.moverTransforms = cur;
  out.moverSpheres.clear();
  for (std::size_t i = 0; i < cur.size(); ++i) {  // the radius grows with the largest axis scale
    const glm::vec4 b = m.moverBounds[i];
    const float scale = std::max(
        {glm::length(glm::vec3(cur[i][0])), glm::length(glm::vec3(cur[i][1])), glm::length(glm::vec3(cur[i][2]))});
    out.moverSpheres.emplace_back(glm::vec3(cur[i] * glm::vec4(glm::vec3(b), 1.0f)), b.w * scale);
  }

  out.width = width;
  out.height = height;
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  out.depth.assign(n, 0.0f);
  out.motion.assign(n, glm::vec2(0.0f));
  out.moving.assign(n, 0);
  out.normals.assign(n, glm::vec3(0.0f, 0.0f, 1.0f));
  out.viewDepth.assign(n, 0.0f);
  out.position.assign(n, glm::vec3(0.0f));
  out.object.assign(n, 0);
  const bool layer = layerSeparation > 0.0f;
  out.secondDepth.assign(layer ? n : 0, 0.0f);
  m.trace(state, state.camera.projection, state.camera.prevProjection, width, height,
          {out.depth.data(), out.motion.data(), out.moving.data(), out.normals.data(), out.viewDepth.data(),
           out.position.data(), out.object.data(), layer ? out.secondDepth.data() : nullptr},
          layerSeparation);

  // The guard band: the same camera over a wider view, traced on its own, so that the output's
  // G-buffer above is the band-less one exactly.
  GBuffer::Band& bd = out.band;
  bd.rect = guardBandRect(width, height, band);
  bd.width = width + 2 * band;
  bd.height = height + 2 * band;
  if (band <= 0) {
    bd = GBuffer::Band{};
    return;
  }
  bd.camera = state.camera;
  bd.camera.projection = inputProjection(state.camera.projection, bd.rect, bd.width, bd.height);
  bd.camera.prevProjection = inputProjection(state.camera.prevProjection, bd.rect, bd.width, bd.height);
  const auto nb = static_cast<std::size_t>(bd.width) * static_cast<std::size_t>(bd.height);
  bd.depth.assign(nb, 0.0f);
  bd.motion.assign(nb, glm::vec2(0.0f));
  bd.moving.assign(nb, 0);
  bd.normals.assign(nb, glm::vec3(0.0f, 0.0f, 1.0f));
  bd.secondDepth.assign(layer ? nb : 0, 0.0f);
  m.trace(state, bd.camera.projection, bd.camera.prevProjection, bd.width, bd.height,
          {bd.depth.data(), bd.motion.data(), bd.moving.data(), bd.normals.data(), nullptr, nullptr, nullptr,
           layer ? bd.secondDepth.data() : nullptr},
          layerSeparation);
}

void GBufferSource::Impl::trace(const FrameState& state, const glm::mat4& proj, const glm::mat4& prevProj, int width,
                                int height, const TraceTargets& out, float separation) {
  const Scene& sc = scene;
  const glm::mat4 view = state.camera.view;
  const glm::mat4 prevView = state.camera.prevView;
  const std::vector<glm::mat4>& cur = state.movers;
  const std::vector<glm::mat4>& prev = state.prevMovers;
  const glm::mat4 invView = glm::inverse(view);
  const glm::mat4 prevViewProj = prevProj * prevView;
  const glm::vec3 eye(invView[3]);
  const double farDepth = convention == DepthConvention::Standard ? 1.0 : 0.0;
  const float tFar = convention == DepthConvention::ReversedInfinite ? 1e30f : sc.farPlane;

  tbb::parallel_for(tbb::blocked_range2d<int>(0, height, 8, 0, width, 64), [&](const tbb::blocked_range2d<int>& r) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int y = r.rows().begin(); y != r.rows().end(); ++y) {
      for (int x = r.cols().begin(); x != r.cols().end(); ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x;
        const glm::vec2 uv((static_cast<float>(x) + 0.5f) / static_cast<float>(width),
                           (static_cast<float>(y) + 0.5f) / static_cast<float>(height));
        const glm::vec2 ndc = uv * 2.0f - 1.0f;
        // View-space direction with z = -1, so the ray parameter is the camera distance.
        const glm::vec3 dirView = viewDirection(ndc, proj);
        const glm::vec3 dir = glm::mat3(invView) * dirView;
        RTCRayHit rh = rayHit(eye, dir, sc.nearPlane, tFar);
        rtcIntersect1(top, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
          out.depth[i] = static_cast<float>(farDepth);
          if (out.secondDepth != nullptr) {
            out.secondDepth[i] = static_cast<float>(farDepth);
          }
          // Background moves with the camera's rotation only: a point at infinity.
          glm::vec4 clip = prevViewProj * glm::vec4(dir, 0.0f);
          glm::vec2 prevUv = (glm::vec2(clip) / clip.w) * 0.5f + 0.5f;
          out.motion[i] = clip.w > 0.0f ? prevUv - uv : glm::vec2(0.0f);
          continue;
        }
        const float z = rh.ray.tfar;
        const glm::vec3 p = eye + z * dir;
        glm::vec3 ng(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
        glm::vec3 prevP = p;
        if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) {
          std::size_t k = 0;
          while (k < instanceIds.size() && instanceIds[k] != rh.hit.instID[0]) {
            ++k;
          }
          const glm::mat4 inv = glm::inverse(cur[k]);
          prevP = glm::vec3(prev[k] * (inv * glm::vec4(p, 1.0f)));
          ng = glm::transpose(glm::mat3(inv)) * ng;
          out.moving[i] = 1;
          if (out.object != nullptr) {
            out.object[i] = static_cast<std::uint16_t>(k + 1);
          }
        }
        glm::vec3 nView = glm::normalize(glm::mat3(view) * ng);
        if (glm::dot(nView, dirView) > 0.0f) {
          nView = -nView;
        }
        out.normals[i] = nView;
        if (out.viewDepth != nullptr) {
          out.viewDepth[i] = z;
          out.position[i] = p;
        }
        // Hardware depth of view distance z: ndc z = (P22 * -z + P32) / z.
        auto hardwareDepth = [&](float dist) {
          const double d = (-static_cast<double>(proj[2][2]) * dist + proj[3][2]) / dist;
          return static_cast<float>(std::clamp(d, 0.0, 1.0));
        };
        out.depth[i] = hardwareDepth(z);
        if (out.secondDepth != nullptr) {
          // The second layer: the next surface along the same ray, any face, at least
          // `separation` behind (a deep G-buffer's minimum separation).
          RTCRayHit behind = rayHit(eye, dir, z + separation, tFar);
          rtcIntersect1(top, &ctx, &behind);
          out.secondDepth[i] = behind.hit.geomID == RTC_INVALID_GEOMETRY_ID ? static_cast<float>(farDepth)
                                                                            : hardwareDepth(behind.ray.tfar);
        }
        const glm::vec4 clip = prevViewProj * glm::vec4(prevP, 1.0f);
        const glm::vec2 prevUv = (glm::vec2(clip) / clip.w) * 0.5f + 0.5f;
        out.motion[i] = prevUv - uv;
      }
    }
  });
}

std::optional<RayHit> GBufferSource::castRay(glm::vec3 origin, glm::vec3 direction, float maxDistance) const {
  if (!impl_->status) {
    return std::nullopt;
  }
  const Impl& m = *impl_;
  const float length = glm::length(direction);
  if (!(length > 0.0f) || !(maxDistance > 0.0f)) {
    return std::nullopt;
  }
  const glm::vec3 dir = direction / length;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh = rayHit(origin, dir, 0.0f, maxDistance);
  rtcIntersect1(m.top, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
    return std::nullopt;
  }
  glm::vec3 ng(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) {
    for (std::size_t k = 0; k < m.instanceIds.size(); ++k) {
      if (m.instanceIds[k] == rh.hit.instID[0]) {
        ng = glm::transpose(glm::mat3(glm::inverse(m.moverNow[k]))) * ng;
      }
    }
  }
  const float n = glm::length(ng);
  return RayHit{rh.ray.tfar, n > 0.0f ? ng / n : glm::vec3(0.0f, 1.0f, 0.0f)};
}

void GBufferSource::traceAtPoints(const std::vector<glm::vec3>& points, const std::vector<glm::vec3>& normals,
                                  const TruthOptions& options, std::vector<glm::vec4>& out) {
  if (!impl_->status) {
    out.clear();
    return;
  }
  out.assign(points.size(), glm::vec4(1.0f, 1.0f, 0.0f, 0.0f));
  tbb::parallel_for(std::size_t{0}, points.size(), [&](std::size_t i) {
    out[i] =
        traceOnePoint(impl_->top, points[i], glm::normalize(normals[i]), static_cast<std::uint32_t>(i), options).values;
  });
}

void GBufferSource::traceGroundTruth(const GBuffer& gb, const TruthOptions& options, TruthImages& out) {
  if (!impl_->status) {
    out = TruthImages{};  // empty: a run's size check names it
    return;
  }
  Image* images[] = {&out.visibility, &out.obscurance, &out.visibilityError, &out.obscuranceError};
  for (Image* im : images) {
    im->resize(gb.width, gb.height);
  }
  std::fill(out.visibility.pixels.begin(), out.visibility.pixels.end(), 1.0f);
  std::fill(out.obscurance.pixels.begin(), out.obscurance.pixels.end(), 1.0f);
  std::fill(out.visibilityError.pixels.begin(), out.visibilityError.pixels.end(), 0.0f);
  std::fill(out.obscuranceError.pixels.begin(), out.obscuranceError.pixels.end(), 0.0f);
  out.bentNormal.assign(gb.viewDepth.size(), glm::vec3(0.0f));
  const glm::mat3 viewToWorld = glm::transpose(glm::mat3(gb.camera.view));  // rigid view matrix
  const glm::mat3 worldToView(gb.camera.view);
  tbb::parallel_for(
      tbb::blocked_range2d<int>(0, gb.height, 4, 0, gb.width, 32), [&](const tbb::blocked_range2d<int>& r) {
        for (int y = r.rows().begin(); y != r.rows().end(); ++y) {
          for (int x = r.cols().begin(); x != r.cols().end(); ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(gb.width) + x;
            if (gb.viewDepth[i] <= 0.0f) {
              continue;
            }
            const glm::vec3 n = glm::normalize(viewToWorld * gb.normals[i]);
            const PointTruth t = traceOnePoint(impl_->top, gb.position[i], n, static_cast<std::uint32_t>(i), options);
            const glm::vec4 v = t.values;
            out.visibility.pixels[i] = v.x;
            out.obscurance.pixels[i] = v.y;
            out.visibilityError.pixels[i] = v.z;
            out.obscuranceError.pixels[i] = v.w;
            out.bentNormal[i] = glm::length(t.bent) > 0.0f ? worldToView * t.bent : gb.normals[i];
          }
        }
      });
}

}  // namespace tsao::harness

namespace tsao::harness {

TraceRates GBufferSource::measureTracePaths(const GBuffer& gb, const TruthOptions& options) {
  using Clock = std::chrono::steady_clock;
  TraceRates rates;
  if (!impl_->status) {
    return rates;
  }
  const glm::mat3 viewToWorld = glm::transpose(glm::mat3(gb.camera.view));
  const int packetsPerPoint = options.rays / 8;
  for (TracePath path : {TracePath::Packet8, TracePath::Stream}) {
    // Trace time only: every thread sums the time spent inside Embree, not making the rays.
    tbb::combinable<double> seconds([] { return 0.0; });
    tbb::combinable<double> rays([] { return 0.0; });
    const auto wall0 = Clock::now();
    tbb::parallel_for(tbb::blocked_range<int>(0, gb.height, 4), [&](const tbb::blocked_range<int>& r) {
      std::vector<RTCRayHit8>& packets = packetBuffer(options);
      for (int y = r.begin(); y != r.end(); ++y) {
        for (int x = 0; x < gb.width; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(gb.width) + x;
          if (gb.viewDepth[i] <= 0.0f) {
            continue;
          }
          truthRays(gb.position[i], glm::normalize(viewToWorld * gb.normals[i]), static_cast<std::uint32_t>(i), options,
                    packets.data());
          const auto t0 = Clock::now();
          traceRays(impl_->top, path, packets.data(), packetsPerPoint);
          seconds.local() += std::chrono::duration<double>(Clock::now() - t0).count();
          rays.local() += options.rays;
        }
      }
    });
    const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
    const double traced = rays.combine(std::plus<>());
    const double threadSeconds = seconds.combine(std::plus<>());
    const double concurrency = threadSeconds > 0.0 ? std::max(1.0, threadSeconds / wall) : 1.0;
    // Rays a second of the trace alone, at the concurrency the loop reached.
    const double rate = threadSeconds > 0.0 ? traced * concurrency / threadSeconds : 0.0;
    (path == TracePath::Stream ? rates.stream : rates.packet8) = rate;
    rates.rays = traced;
  }
  return rates;
}

}  // namespace tsao::harness
