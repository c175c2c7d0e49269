#include "harness/gbuffer.h"

#include <cmath>
#include <stdexcept>

#include <embree3/rtcore.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

namespace tsao::harness {

bool parseDepthConvention(std::string_view text, DepthConvention& out) {
  if (text == "standard") {
    out = DepthConvention::Standard;
  } else if (text == "reversed") {
    out = DepthConvention::Reversed;
  } else if (text == "reversed-infinite") {
    out = DepthConvention::ReversedInfinite;
  } else {
    return false;
  }
  return true;
}

std::string depthConventionName(DepthConvention c) {
  switch (c) {
    case DepthConvention::Standard:
      return "standard";
    case DepthConvention::Reversed:
      return "reversed";
    case DepthConvention::ReversedInfinite:
      return "reversed-infinite";
  }
  return "standard";
}

glm::mat4 makeProjection(float fovYDegrees, float aspect, float n, float f, DepthConvention c) {
  const float fovy = glm::radians(fovYDegrees);
  glm::mat4 p;
  switch (c) {
    case DepthConvention::Standard:
      p = glm::perspectiveRH_ZO(fovy, aspect, n, f);
      break;
    case DepthConvention::Reversed:
      p = glm::perspectiveRH_ZO(fovy, aspect, f, n);
      break;
    case DepthConvention::ReversedInfinite: {
      const float t = 1.0f / std::tan(0.5f * fovy);
      p = glm::mat4(0.0f);
      p[0][0] = t / aspect;
      p[1][1] = t;
      p[2][3] = -1.0f;
      p[3][2] = n;
      break;
    }
  }
  p[1][1] = -p[1][1];  // Vulkan: first row at NDC y = -1
  return p;
}

CpuFrameInputs GBuffer::inputs(bool withNormals, bool withMask) const {
  CpuFrameInputs in;
  in.camera = camera;
  in.depth = {depth.data(), width, height, 0};
  in.motion = {motion.data(), width, height, 0};
  if (withMask) {
    in.movingMask = {moving.data(), width, height, 0};
  }
  if (withNormals) {
    in.normals = {normals.data(), width, height, 0};
  }
  return in;
}

struct GBufferSource::Impl {
  Scene scene;  // a copy: the source outlives any temporary it was built from
  DepthConvention convention;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> moverScenes;
  std::vector<RTCGeometry> instances;
  std::vector<unsigned> instanceIds;

  Impl(const Scene& s, DepthConvention c) : scene(s), convention(c) {
    device = rtcNewDevice(nullptr);
    if (device == nullptr) {
      throw std::runtime_error("Embree: rtcNewDevice failed");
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
    rtcReleaseScene(top);
    rtcReleaseDevice(device);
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

GBufferSource::GBufferSource(const Scene& scene, DepthConvention convention)
    : impl_(std::make_unique<Impl>(scene, convention)) {}
GBufferSource::~GBufferSource() = default;

void GBufferSource::render(int frame, int width, int height, GBuffer& out) {
  Impl& m = *impl_;
  const Scene& sc = m.scene;
  const bool cut = frame == 0 || sc.isCut(frame);
  const int prevFrame = cut ? frame : frame - 1;
  const double t = frame / sc.framesPerSecond;
  const double tPrev = prevFrame / sc.framesPerSecond;
  const float aspect = static_cast<float>(width) / static_cast<float>(height);

  auto viewOf = [&](int f) {
    CameraPose pose = sc.camera(f);
    return std::pair{glm::lookAt(pose.eye, pose.target, glm::vec3(0.0f, 1.0f, 0.0f)),
                     makeProjection(pose.fovYDegrees, aspect, sc.nearPlane, sc.farPlane, m.convention)};
  };
  const auto current = viewOf(frame);
  const auto previous = viewOf(prevFrame);
  const glm::mat4 view = current.first;
  const glm::mat4 proj = current.second;
  const glm::mat4 prevView = previous.first;
  const glm::mat4 prevProj = previous.second;
  out.camera.view = view;
  out.camera.projection = proj;
  out.camera.prevView = prevView;
  out.camera.prevProjection = prevProj;
  out.camera.frameIndex = static_cast<std::uint64_t>(frame);
  out.camera.resetHistory = cut;
  out.camera.depthRange = DepthRange::ZeroToOne;

  std::vector<glm::mat4> cur;
  std::vector<glm::mat4> prev;
  for (std::size_t i = 0; i < sc.movers.size(); ++i) {
    cur.push_back(sc.movers[i].transform(t));
    prev.push_back(sc.movers[i].transform(tPrev));
    rtcSetGeometryTransform(m.instances[i], 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, glm::value_ptr(cur[i]));
    rtcCommitGeometry(m.instances[i]);
  }
  rtcCommitScene(m.top);

  out.width = width;
  out.height = height;
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  out.depth.assign(n, 0.0f);
  out.motion.assign(n, glm::vec2(0.0f));
  out.moving.assign(n, 0);
  out.normals.assign(n, glm::vec3(0.0f, 0.0f, 1.0f));
  out.viewDepth.assign(n, 0.0f);

  const glm::mat4 invView = glm::inverse(view);
  const glm::mat4 prevViewProj = prevProj * prevView;
  const glm::vec3 eye(invView[3]);
  const double farDepth = m.convention == DepthConvention::Standard ? 1.0 : 0.0;
  const float tFar = m.convention == DepthConvention::ReversedInfinite ? 1e30f : sc.farPlane;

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
        const glm::vec3 dirView((ndc.x + proj[2][0]) / proj[0][0], (ndc.y + proj[2][1]) / proj[1][1], -1.0f);
        const glm::vec3 dir = glm::mat3(invView) * dirView;
        RTCRayHit rh{};
        rh.ray.org_x = eye.x;
        rh.ray.org_y = eye.y;
        rh.ray.org_z = eye.z;
        rh.ray.dir_x = dir.x;
        rh.ray.dir_y = dir.y;
        rh.ray.dir_z = dir.z;
        rh.ray.tnear = sc.nearPlane;
        rh.ray.tfar = tFar;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(m.top, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
          out.depth[i] = static_cast<float>(farDepth);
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
          while (k < m.instanceIds.size() && m.instanceIds[k] != rh.hit.instID[0]) {
            ++k;
          }
          const glm::mat4 inv = glm::inverse(cur[k]);
          prevP = glm::vec3(prev[k] * (inv * glm::vec4(p, 1.0f)));
          ng = glm::transpose(glm::mat3(inv)) * ng;
          out.moving[i] = 1;
        }
        glm::vec3 nView = glm::normalize(glm::mat3(view) * ng);
        if (glm::dot(nView, dirView) > 0.0f) {
          nView = -nView;
        }
        out.normals[i] = nView;
        out.viewDepth[i] = z;
        // Hardware depth of view distance z: ndc z = (P22 * -z + P32) / z.
        const double d = (-static_cast<double>(proj[2][2]) * z + proj[3][2]) / z;
        out.depth[i] = static_cast<float>(std::clamp(d, 0.0, 1.0));
        const glm::vec4 clip = prevViewProj * glm::vec4(prevP, 1.0f);
        const glm::vec2 prevUv = (glm::vec2(clip) / clip.w) * 0.5f + 0.5f;
        out.motion[i] = prevUv - uv;
      }
    }
  });
}

}  // namespace tsao::harness
