#include "harness/sources/gltf_scene.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

namespace tsao::harness {
namespace {

// Object ids are 16-bit in the G-buffer (0 is the static scene).
constexpr std::size_t kMaxMovers = 65000;

// Animation time: the document's animations loop over the longest one.
double loopTime(const GltfDocument& doc, double seconds) {
  const double length = doc.animationSeconds();
  return length > 0.0 ? std::fmod(seconds, length) : seconds;
}

// The mesh of a node in its own space, every EXT_mesh_gpu_instancing instance included.
Mesh nodeMesh(const GltfDocument& doc, const GltfNode& node) {
  const Mesh& mesh = doc.meshes()[static_cast<std::size_t>(node.mesh)];
  if (node.instances.empty()) {
    return mesh;
  }
  Mesh out;
  for (const glm::mat4& m : node.instances) {
    out.append(mesh, m);
  }
  return out;
}

}  // namespace

Status buildGltfScene(const std::shared_ptr<const GltfDocument>& doc, const GltfSceneOptions& o, Scene& out,
                      nlohmann::json& info) {
  const std::vector<GltfNode>& nodes = doc->nodes();
  // The shot's mover path of each node: its own, or the nearest moving ancestor's.
  std::vector<int> moverOf(nodes.size(), -1);
  for (std::size_t k = 0; k < o.movers.size(); ++k) {
    const int n = doc->findNode(o.movers[k].node);
    if (n < 0) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("movers[{}]: the scene has no node '{}' (name or index)", k, o.movers[k].node));
    }
    moverOf[static_cast<std::size_t>(n)] = static_cast<int>(k);
  }
  auto pathOf = [&](int node) {
    for (int n = node; n >= 0; n = nodes[static_cast<std::size_t>(n)].parent) {
      if (moverOf[static_cast<std::size_t>(n)] >= 0) {
        return moverOf[static_cast<std::size_t>(n)];
      }
    }
    return -1;
  };

  const glm::mat4 toMetres = glm::scale(glm::mat4(1.0f), glm::vec3(o.scale));
  out = Scene();
  out.name = doc->name();
  std::size_t staticTriangles = 0;
  std::size_t movingTriangles = 0;
  std::vector<int> stack(doc->roots().rbegin(), doc->roots().rend());
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    const GltfNode& node = nodes[static_cast<std::size_t>(n)];
    stack.insert(stack.end(), node.children.rbegin(), node.children.rend());
    if (node.mesh < 0) {
      continue;
    }
    Mesh mesh = nodeMesh(*doc, node);
    const int path = pathOf(n);
    const bool animated = o.animate && doc->animatedFromRoot(n);
    if (path < 0 && !animated) {
      out.staticMesh.append(mesh, toMetres * doc->world(n, 0.0, false));
      staticTriangles += mesh.triangles.size();
      continue;
    }
    if (out.movers.size() >= kMaxMovers) {
      return Status::error(ErrorCode::Unsupported, fmt::format("more than {} moving mesh nodes", kMaxMovers));
    }
    std::optional<ShotPath> shotPath;
    glm::mat4 pathStart(1.0f);
    if (path >= 0) {
      shotPath = o.movers[static_cast<std::size_t>(path)].path;
      pathStart = glm::inverse(shotPath->transform(0.0, o.fps, 0.0f));
    }
    MovingObject mover;
    mover.name = node.name;
    movingTriangles += mesh.triangles.size();
    mover.mesh = std::move(mesh);
    const double fps = o.fps;
    const bool animate = o.animate;
    mover.transform = [doc, n, toMetres, shotPath, pathStart, fps, animate](double seconds) {
      glm::mat4 m = toMetres * doc->world(n, loopTime(*doc, seconds), animate);
      if (shotPath) {
        m = shotPath->transform(seconds, fps, 0.0f) * pathStart * m;
      }
      return m;
    };
    out.movers.push_back(std::move(mover));
  }
  if (staticTriangles + movingTriangles == 0) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("{}: the drawn scene has no triangles", doc->name()));
  }
  const auto [lo, hi] = sceneBounds(out);
  constexpr float kLargest = 1e7f;  // metres: past this, float positions lose the precision AO needs
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(lo[k]) || !std::isfinite(hi[k]) || std::abs(lo[k]) > kLargest || std::abs(hi[k]) > kLargest) {
      return Status::error(
          ErrorCode::InvalidArgument,
          fmt::format("{}: after scale {}, the scene reaches coordinate {} m (at most +-{} m)", doc->name(), o.scale,
                      std::abs(lo[k]) > std::abs(hi[k]) ? lo[k] : hi[k], kLargest));
    }
  }
  info = {{"triangles", staticTriangles + movingTriangles},
          {"static_triangles", staticTriangles},
          {"moving_objects", out.movers.size()},
          {"animation_seconds", doc->animationSeconds()},
          {"animations_played", o.animate && doc->animationSeconds() > 0.0},
          {"scale", std::stod(fmt::format("{}", o.scale))},  // the float's shortest form: 0.003, not 0.0030000000261
          {"notes", doc->notes()}};
  return {};
}

std::vector<FileCamera> fileCameras(const GltfDocument& doc) {
  std::vector<FileCamera> out;
  std::vector<bool> reachable(doc.nodes().size(), false);
  std::vector<int> stack(doc.roots().begin(), doc.roots().end());
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    reachable[static_cast<std::size_t>(n)] = true;
    const auto& children = doc.nodes()[static_cast<std::size_t>(n)].children;
    stack.insert(stack.end(), children.begin(), children.end());
  }
  for (std::size_t n = 0; n < doc.nodes().size(); ++n) {
    const GltfNode& node = doc.nodes()[n];
    if (reachable[n] && node.camera >= 0 && doc.cameras()[static_cast<std::size_t>(node.camera)].perspective) {
      out.push_back({static_cast<int>(n), node.camera, node.name});
    }
  }
  return out;
}

CameraPose fileCameraPose(const GltfDocument& doc, const FileCamera& cam, double seconds, float scale, bool animate) {
  const glm::mat4 w =
      glm::scale(glm::mat4(1.0f), glm::vec3(scale)) * doc.world(cam.node, loopTime(doc, seconds), animate);
  CameraPose pose;
  pose.eye = glm::vec3(w * glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  glm::vec3 forward = glm::vec3(w * glm::vec4(0.0f, 0.0f, -1.0f, 0.0f));
  forward = glm::length(forward) > 0.0f ? glm::normalize(forward) : glm::vec3(0.0f, 0.0f, -1.0f);
  pose.target = pose.eye + forward;
  pose.up = glm::vec3(w * glm::vec4(0.0f, 1.0f, 0.0f, 0.0f));
  pose.fovYDegrees = glm::degrees(doc.cameras()[static_cast<std::size_t>(cam.camera)].yfovRadians);
  return pose;
}

std::pair<glm::vec3, glm::vec3> sceneBounds(const Scene& scene) {
  glm::vec3 lo(std::numeric_limits<float>::max());
  glm::vec3 hi(-std::numeric_limits<float>::max());
  auto add = [&](const Mesh& mesh, const glm::mat4& t) {  // the vertices triangles use
    for (const glm::uvec3& tri : mesh.triangles) {
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 q(t * glm::vec4(mesh.positions[tri[k]], 1.0f));
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
      }
    }
  };
  add(scene.staticMesh, glm::mat4(1.0f));
  for (const MovingObject& m : scene.movers) {
    add(m.mesh, m.transform(0.0));
  }
  return {lo, hi};
}

}  // namespace tsao::harness
