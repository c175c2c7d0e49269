#include "harness/sources/shot_scene.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include "harness/scene/gbuffer.h"
#include "harness/sources/gltf_scene.h"

namespace tsao::harness {
namespace {

using nlohmann::json;

json vec(glm::vec3 v) { return json::array({v.x, v.y, v.z}); }

// `count` directions spread evenly over the sphere (Fibonacci lattice).
std::vector<glm::vec3> sphereDirections(int count) {
  std::vector<glm::vec3> d;
  const float golden = 2.39996323f;
  for (int i = 0; i < count; ++i) {
    const float y = 1.0f - 2.0f * (static_cast<float>(i) + 0.5f) / static_cast<float>(count);
    const float r = std::sqrt(std::max(0.0f, 1.0f - y * y));
    d.emplace_back(r * std::cos(golden * static_cast<float>(i)), y, r * std::sin(golden * static_cast<float>(i)));
  }
  return d;
}

// What rays from a point see: the share that hit, and the share of hits that see a back face.
struct Surroundings {
  float hitShare = 0.0f;
  float backShare = 0.0f;
  float farthest = 0.0f;
};

Surroundings surroundings(const GBufferSource& probe, glm::vec3 p, float maxDistance) {
  const std::vector<glm::vec3> dirs = sphereDirections(64);
  int hits = 0;
  int back = 0;
  Surroundings s;
  for (const glm::vec3& d : dirs) {
    if (auto h = probe.castRay(p, d, maxDistance)) {
      ++hits;
      back += glm::dot(h->normal, d) > 0.0f ? 1 : 0;
      s.farthest = std::max(s.farthest, h->distance);
    }
  }
  s.hitShare = static_cast<float>(hits) / static_cast<float>(dirs.size());
  s.backShare = hits == 0 ? 0.0f : static_cast<float>(back) / static_cast<float>(hits);
  return s;
}

// A scene with the static triangles only, for the default shot's ray probes.
Scene staticOnly(const Scene& scene) {
  Scene s;
  s.name = scene.name;
  s.staticMesh = scene.staticMesh;
  for (const MovingObject& m : scene.movers) {  // movers where they start, as static geometry
    s.staticMesh.append(m.mesh, m.transform(0.0));
  }
  return s;
}

struct Bounds {
  glm::vec3 lo{0.0f};
  glm::vec3 hi{0.0f};
  glm::vec3 centre() const { return 0.5f * (lo + hi); }
  float diagonal() const { return glm::length(hi - lo); }
};

// The default camera: a slow pan at eye height from inside the scene when rays from there see
// walls all around (an interior: a hall, a room, a courtyard), else an orbit around the bounds.
void defaultCamera(const GBufferSource& probe, const Bounds& b, double fps, Scene& scene, json& chosen) {
  const glm::vec3 c = b.centre();
  const glm::vec3 size = b.hi - b.lo;
  const float diag = std::max(b.diagonal(), 1e-3f);
  // Candidate eye points: the centre, then the centres of the four horizontal quarters.
  const glm::vec2 offsets[] = {{0.0f, 0.0f}, {-0.25f, -0.25f}, {0.25f, -0.25f}, {-0.25f, 0.25f}, {0.25f, 0.25f}};
  for (const glm::vec2& off : offsets) {
    const glm::vec3 above(c.x + off.x * size.x, c.y, c.z + off.y * size.z);
    float floorY = b.lo.y;
    if (auto h = probe.castRay(above, {0.0f, -1.0f, 0.0f}, diag); h && std::abs(h->normal.y) > 0.5f) {
      floorY = above.y - h->distance;
    }
    const float eyeY = floorY + std::min(1.6f, 0.45f * (b.hi.y - floorY));
    const glm::vec3 eye(above.x, eyeY, above.z);
    const Surroundings s = surroundings(probe, eye, 2.0f * diag);
    if (s.hitShare >= 0.8f && s.backShare < 0.5f) {
      const float yaw0 = size.x >= size.z ? 0.0f : 1.5707963f;  // look along the longer side first
      scene.camera = [eye, yaw0, fps](int frame) {
        const auto yaw = static_cast<float>(yaw0 + glm::radians(20.0) * frame / fps);  // 20 degrees/s
        CameraPose p;
        p.eye = eye;
        p.target = eye + glm::vec3(std::cos(yaw), -0.15f, std::sin(yaw));
        p.fovYDegrees = 60.0f;
        return p;
      };
      chosen["camera"] = {
          {"kind", "interior pan"},
          {"why", fmt::format("{:.0f}% of rays from the eye hit a wall within the scene", 100.0f * s.hitShare)},
          {"eye", vec(eye)},
          {"degrees_per_second", 20},
          {"fov", 60}};
      return;
    }
  }
  const float radius = 0.5f * diag;
  const float fov = 50.0f;
  const float distance = 1.15f * radius / std::sin(glm::radians(0.5f * fov));
  const float height = c.y + 0.35f * radius;
  scene.camera = [c, distance, height, fov, fps](int frame) {
    const auto a = static_cast<float>(glm::radians(15.0) * frame / fps);  // 15 degrees/s
    CameraPose p;
    p.eye = glm::vec3(c.x + distance * std::cos(a), height, c.z + distance * std::sin(a));
    p.target = c;
    p.fovYDegrees = fov;
    return p;
  };
  chosen["camera"] = {{"kind", "orbit"},
                      {"why", "rays from points inside the bounds do not see walls all around: an object, not a place"},
                      {"center", vec(c)},
                      {"radius", distance},
                      {"height", height},
                      {"degrees_per_second", 15},
                      {"fov", fov}};
}

// One ball rolling across the view on the ground in front of the frame-0 camera, so that every
// metric has moving occlusion to measure.
void defaultProp(const GBufferSource& probe, const Bounds& b, double fps, Scene& scene, json& chosen) {
  const float diag = std::max(b.diagonal(), 1e-3f);
  const CameraPose pose = scene.camera(0);
  const glm::vec3 forward = glm::normalize(pose.target - pose.eye);
  glm::vec3 right = glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f));
  right = glm::length(right) > 1e-3f ? glm::normalize(right) : glm::vec3(1.0f, 0.0f, 0.0f);
  const glm::vec3 up = glm::normalize(glm::cross(right, forward));
  const float tanHalf = std::tan(glm::radians(0.5f * pose.fovYDegrees));
  // Ground candidates: level surfaces seen from above through the lower part of the view (either
  // winding: converted models often wind floors both ways).
  const float ideal = std::clamp(0.25f * diag, 1.0f, 8.0f);
  std::optional<glm::vec3> ground;
  float bestScore = 1e30f;
  for (int iy = 0; iy < 8; ++iy) {
    for (int ix = 0; ix < 9; ++ix) {
      const float sx = (static_cast<float>(ix) / 8.0f - 0.5f) * 1.2f;
      const float sy = -0.1f - 0.8f * static_cast<float>(iy) / 7.0f;
      const glm::vec3 d = forward + right * (sx * tanHalf * 1.6f) + up * (sy * tanHalf);
      if (auto h = probe.castRay(pose.eye, d, 2.0f * diag); h && d.y < 0.0f && std::abs(h->normal.y) > 0.8f) {
        const glm::vec3 p = pose.eye + glm::normalize(d) * h->distance;
        const float score = std::abs(h->distance - ideal) + 2.0f * std::abs(sx) * h->distance;
        if (score < bestScore) {
          bestScore = score;
          ground = p;
        }
      }
    }
  }
  glm::vec3 centre;
  float r;
  std::string placement;
  if (ground) {
    const float distance = glm::length(*ground - pose.eye);
    r = std::clamp(0.04f * diag, 0.1f, 0.5f);
    r = std::min(r, 0.12f * distance);
    centre = *ground + glm::vec3(0.0f, r, 0.0f);
    placement = "rolling on the ground in view";
  } else {
    const auto h = probe.castRay(pose.eye, forward, 2.0f * diag);
    const float distance = h ? 0.5f * h->distance : ideal;
    r = std::clamp(0.05f * distance, 0.05f, 0.5f);
    centre = pose.eye + forward * distance;
    placement = "floating in view (no up-facing ground was found in the first frame)";
  }
  // Travel across the view, shortened so that the ball neither leaves the ground nor enters a wall.
  const float distance = glm::length(centre - pose.eye);
  float half = 0.5f * distance * tanHalf * 1.6f;
  for (const float side : {-1.0f, 1.0f}) {
    if (auto h = probe.castRay(centre, right * side, half + r); h) {
      half = std::max(2.0f * r, std::min(half, h->distance - 1.5f * r));
    }
  }
  if (ground) {
    for (int attempt = 0; attempt < 4; ++attempt) {
      bool supported = true;
      for (const float side : {-1.0f, 1.0f}) {
        const glm::vec3 end = centre + right * (side * half);
        const auto h = probe.castRay(end, {0.0f, -1.0f, 0.0f}, 3.0f * r);
        supported = supported && h && std::abs(h->distance - r) < 0.5f * r;
      }
      if (supported) {
        break;
      }
      half = std::max(2.0f * r, 0.5f * half);
    }
  }
  ShotPath path;
  path.kind = ShotPath::Kind::Line;
  path.from = centre - right * half;
  path.to = centre + right * half;
  path.speed = std::max(0.5f, 4.0f * r);
  MovingObject ball;
  ball.name = "default ball";
  ball.mesh.addSphere(glm::vec3(0.0f), r);
  ball.transform = [path, fps, r](double seconds) { return path.transform(seconds, fps, r); };
  scene.movers.push_back(std::move(ball));
  chosen["props"] = json::array({{{"name", "default ball"},
                                  {"shape", "sphere"},
                                  {"radius", r},
                                  {"placement", placement},
                                  {"from", vec(path.from)},
                                  {"to", vec(path.to)},
                                  {"speed", path.speed}}});
}

// The camera of a shot's keys: linear between keys, held into a cut.
std::function<CameraPose(int)> keyedCamera(const std::vector<ShotCameraKey>& keys) {
  return [keys](int frame) {
    auto poseOf = [](const ShotCameraKey& k) {
      CameraPose p;
      p.eye = k.eye;
      p.target = k.target;
      p.fovYDegrees = k.fovDegrees;
      return p;
    };
    if (frame <= keys.front().frame) {
      return poseOf(keys.front());
    }
    for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
      const ShotCameraKey& a = keys[i];
      const ShotCameraKey& b = keys[i + 1];
      if (frame >= a.frame && frame < b.frame) {
        if (b.cut) {
          return poseOf(a);
        }
        const float s = static_cast<float>(frame - a.frame) / static_cast<float>(b.frame - a.frame);
        CameraPose p;
        p.eye = glm::mix(a.eye, b.eye, s);
        p.target = glm::mix(a.target, b.target, s);
        p.fovYDegrees = glm::mix(a.fovDegrees, b.fovDegrees, s);
        return p;
      }
    }
    return poseOf(keys.back());
  };
}

Status fileCameraOf(const GltfDocument& doc, const std::string& key, FileCamera& out) {
  const std::vector<FileCamera> cams = fileCameras(doc);
  for (const FileCamera& c : cams) {
    if (std::to_string(c.camera) == key || c.name == key ||
        doc.cameras()[static_cast<std::size_t>(c.camera)].name == key) {
      out = c;
      return {};
    }
  }
  std::vector<std::string> names;
  for (const FileCamera& c : cams) {
    names.push_back(fmt::format("{} ({})", c.camera, c.name));
  }
  return Status::error(ErrorCode::InvalidArgument,
                       fmt::format("camera.file_camera: the scene has no perspective camera '{}' (it has: {})", key,
                                   names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
}

}  // namespace

Status checkCameraOutsideGeometry(const GBufferSource& probe, const CameraPose& pose, int frame, float sceneSize) {
  const Surroundings s = surroundings(probe, pose.eye, sceneSize);
  // Inside a closed object every ray leaves through the back of a surface, and soon. A room
  // modelled with inward-facing walls looks the same from inside but its far wall is far.
  if (s.hitShare >= 0.9f && s.backShare >= 0.9f && s.farthest < 0.5f * sceneSize) {
    return Status::error(
        ErrorCode::InvalidArgument,
        fmt::format(
            "frame {}: the camera at ({:.3g}, {:.3g}, {:.3g}) is inside geometry ({:.0f}% of rays from it see the "
            "back of a surface within {:.3g} m)",
            frame, pose.eye.x, pose.eye.y, pose.eye.z, 100.0f * s.backShare * s.hitShare, s.farthest));
  }
  return {};
}

namespace {

// What the shot's camera is: keys, an orbit, a named file camera or (for a file without a
// shot camera) its first camera. `cameraSet` is false where none of these applies; `keyCuts`
// are the keys' cuts.
Status chooseCamera(const Shot* shot, const std::shared_ptr<const GltfDocument>& doc, float scale, double fps,
                    Scene& scene, json& chosen, std::optional<FileCamera>& fileCamera, bool& cameraSet,
                    std::vector<int>& keyCuts) {
  cameraSet = false;
  if (shot != nullptr && std::holds_alternative<std::vector<ShotCameraKey>>(shot->camera)) {
    const auto& keys = std::get<std::vector<ShotCameraKey>>(shot->camera);
    scene.camera = keyedCamera(keys);
    for (const ShotCameraKey& k : keys) {
      if (k.cut && k.frame > 0) {
        keyCuts.push_back(k.frame);
      }
    }
    chosen["camera"] = {{"kind", "keys"}, {"keys", keys.size()}};
    cameraSet = true;
  } else if (shot != nullptr && std::holds_alternative<ShotOrbit>(shot->camera)) {
    const ShotOrbit o = std::get<ShotOrbit>(shot->camera);
    scene.camera = [o, fps](int frame) {
      const double a = glm::radians(static_cast<double>(o.startDegrees) + o.degreesPerSecond * frame / fps);
      CameraPose p;
      p.eye = glm::vec3(o.center.x + o.radius * static_cast<float>(std::cos(a)), o.height,
                        o.center.z + o.radius * static_cast<float>(std::sin(a)));
      p.target = o.center;
      p.fovYDegrees = o.fovDegrees;
      return p;
    };
    chosen["camera"] = {{"kind", "orbit"}, {"center", vec(o.center)}, {"radius", o.radius}, {"height", o.height}};
    cameraSet = true;
  } else if (shot != nullptr && std::holds_alternative<std::string>(shot->camera)) {
    if (doc == nullptr) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("{}: camera.file_camera: a built-in scene has no file cameras", shot->name));
    }
    FileCamera fc;
    if (Status st = fileCameraOf(*doc, std::get<std::string>(shot->camera), fc); !st) {
      return st.within(shot->name);
    }
    fileCamera = fc;
  } else if (doc != nullptr) {
    const auto cams = fileCameras(*doc);
    if (!cams.empty()) {
      fileCamera = cams.front();
    }
  }
  if (fileCamera) {
    const bool animate = shot == nullptr || shot->animations;
    const std::shared_ptr<const GltfDocument> d = doc;
    const FileCamera fc = *fileCamera;
    scene.camera = [d, fc, fps, scale, animate](int frame) {
      return fileCameraPose(*d, fc, frame / fps, scale, animate);
    };
    const GltfCamera& gc = doc->cameras()[static_cast<std::size_t>(fc.camera)];
    scene.nearPlane = gc.znear * scale;
    if (gc.zfar > 0.0f) {
      scene.farPlane = gc.zfar * scale;
    }
    chosen["camera"] = {{"kind", "file camera"}, {"camera", fc.camera}, {"node", fc.name}};
    cameraSet = true;
  }

  return {};
}

// Cuts: the shot's, plus the keys'; a built-in scene keeps its own unless the camera changed.
void chooseCuts(const Shot* shot, bool builtin, bool cameraSet, const std::vector<int>& keyCuts, Scene& scene,
                json& chosen) {
  std::set<int> cuts(keyCuts.begin(), keyCuts.end());
  if (shot != nullptr) {
    cuts.insert(shot->cuts.begin(), shot->cuts.end());
  }
  if (builtin && !cameraSet) {
    const auto own = scene.isCut;
    scene.isCut = [own, cuts](int frame) { return own(frame) || cuts.count(frame) > 0; };
  } else {
    scene.isCut = [cuts](int frame) { return cuts.count(frame) > 0; };
  }
  chosen["cuts"] = std::vector<int>(cuts.begin(), cuts.end());
}

// Clip planes: the shot's, the file camera's, or from the scene's size (diagonal `diag`).
Status chooseClipPlanes(const Shot* shot, bool builtin, bool fileCamera, float diag, Scene& scene, json& chosen) {
  if (!builtin && !fileCamera) {
    scene.nearPlane = std::min(0.05f, 0.002f * diag);
  }
  if (!builtin) {
    scene.farPlane = std::max({scene.farPlane, 100.0f, 4.0f * diag});
  }
  if (shot != nullptr && shot->nearPlane) {
    scene.nearPlane = *shot->nearPlane;
  }
  if (shot != nullptr && shot->farPlane) {
    scene.farPlane = *shot->farPlane;
  }
  if (scene.farPlane <= scene.nearPlane) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("{}: the far plane ({} m) is not beyond the near plane ({} m)",
                                     shot != nullptr ? shot->name : scene.name, scene.farPlane, scene.nearPlane));
  }
  chosen["near"] = scene.nearPlane;
  chosen["far"] = scene.farPlane;

  return {};
}

// The shot's props: boxes and spheres moved along their paths (a sphere may roll).
void addProps(const Shot& shot, double fps, Scene& scene, json& chosen) {
  json props = json::array();
  for (const ShotProp& p : shot.props) {
    MovingObject m;
    m.name = p.name;
    if (p.sphere) {
      m.mesh.addSphere(glm::vec3(0.0f), p.size.x);
    } else {
      m.mesh.addBox(-0.5f * p.size, 0.5f * p.size);
    }
    const ShotPath path = p.path;
    const float roll = p.sphere && p.roll ? p.size.x : 0.0f;
    m.transform = [path, fps, roll](double seconds) { return path.transform(seconds, fps, roll); };
    scene.movers.push_back(std::move(m));
    props.push_back({{"name", p.name}, {"shape", p.sphere ? "sphere" : "box"}});
  }
  chosen["props"] = props;
}

}  // namespace

Status filmScene(const Shot* shot, const std::shared_ptr<const GltfDocument>& doc, float scale, Scene& scene,
                 json& chosen) {
  chosen = json::object();
  const auto [lo, hi] = sceneBounds(scene);
  const Bounds b{lo, hi};
  const float diag = std::max(b.diagonal(), 1e-3f);
  chosen["bounds"] = {{"min", vec(lo)}, {"max", vec(hi)}};
  chosen["shot"] = shot != nullptr ? shot->name : "default (no shot file)";
  scene.framesPerSecond = shot != nullptr && shot->fps ? *shot->fps : scene.framesPerSecond;
  const double fps = scene.framesPerSecond;

  std::optional<FileCamera> fileCamera;
  bool cameraSet = false;
  std::vector<int> keyCuts;
  if (Status st = chooseCamera(shot, doc, scale, fps, scene, chosen, fileCamera, cameraSet, keyCuts); !st) {
    return st;
  }

  std::optional<GBufferSource> probe;
  if (!cameraSet && doc != nullptr) {
    probe.emplace(staticOnly(scene), DepthConvention::Standard);
    if (const Status& st = probe->status(); !st) {
      return st;
    }
    defaultCamera(*probe, b, fps, scene, chosen);
  } else if (!cameraSet) {
    chosen["camera"] = {{"kind", "the built-in scene's own"}};
  }

  chooseCuts(shot, doc == nullptr, cameraSet, keyCuts, scene, chosen);
  if (Status st = chooseClipPlanes(shot, doc == nullptr, fileCamera.has_value(), diag, scene, chosen); !st) {
    return st;
  }

  if (shot == nullptr || !shot->propsGiven) {
    if (doc != nullptr) {  // a file without movers of ours gets the default ball
      if (!probe) {
        probe.emplace(staticOnly(scene), DepthConvention::Standard);
      }
      defaultProp(*probe, b, fps, scene, chosen);
    }
    return {};
  }
  addProps(*shot, fps, scene, chosen);
  return {};
}

}  // namespace tsao::harness
