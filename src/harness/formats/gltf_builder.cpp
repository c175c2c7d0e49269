// From tinygltf's model to a checked GltfDocument (gltf_builder.h).
#include "harness/formats/gltf_builder.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace tsao::harness {
namespace {

// More triangles than any scene tsao renders in reasonable time on two cores.
constexpr std::size_t kMaxTriangles = std::size_t{1} << 26;

bool finite(const std::vector<float>& v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

// Extensions that change how geometry is stored and that tsao does not decode.
bool geometryExtension(const std::string& name) {
  return name == "KHR_draco_mesh_compression" || name == "EXT_meshopt_compression" || name == "KHR_meshopt_compression";
}

// Extensions tsao handles, or that only concern appearance (materials, textures, lights).
bool extensionHarmless(const std::string& name) {
  return name == "KHR_mesh_quantization" || name == "EXT_mesh_gpu_instancing" || name.rfind("KHR_materials_", 0) == 0 ||
         name.rfind("KHR_texture_", 0) == 0 || name.rfind("EXT_texture_", 0) == 0 || name == "KHR_lights_punctual";
}

}  // namespace

Status unsupportedExtension(const std::vector<std::string>& required) {
  for (const std::string& e : required) {
    if (geometryExtension(e)) {
      return Status::error(
          ErrorCode::Unsupported,
          fmt::format("the file requires extension {} (compressed geometry), which tsao does not decode; export it "
                      "without compression",
                      e));
    }
    if (!extensionHarmless(e)) {
      return Status::error(ErrorCode::Unsupported,
                           fmt::format("the file requires extension {}, which tsao does not support", e));
    }
  }
  return {};
}

// Turns a tinygltf model into a checked GltfDocument.
struct GltfBuilder {
  const tinygltf::Model& model;
  GltfDocument& doc;
  int skippedPrimitives = 0;

  Status build() {
    if (model.asset.version.rfind("2.", 0) != 0) {
      return Status::error(ErrorCode::MalformedData,
                           fmt::format("glTF version '{}' is not 2.x (tsao reads glTF 2.0)", model.asset.version));
    }
    if (Status st = unsupportedExtension(model.extensionsRequired); !st) {
      return st;
    }
    if (model.scenes.empty()) {
      return Status::error(ErrorCode::MalformedData, "the file has no scene to draw (its 'scenes' list is empty)");
    }
    const int sceneIndex = model.defaultScene >= 0 && static_cast<std::size_t>(model.defaultScene) < model.scenes.size()
                               ? model.defaultScene
                               : 0;
    if (Status st = buildMeshes(); !st) {
      return st;
    }
    if (Status st = buildCameras(); !st) {
      return st;
    }
    if (Status st = buildNodes(); !st) {
      return st;
    }
    if (Status st = buildAnimations(); !st) {
      return st;
    }
    const tinygltf::Scene& scene = model.scenes[static_cast<std::size_t>(sceneIndex)];
    std::set<int> seen;
    for (int root : scene.nodes) {
      if (root < 0 || static_cast<std::size_t>(root) >= doc.nodes_.size()) {
        return Status::error(ErrorCode::MalformedData,
                             fmt::format("scene {} names node {}, which does not exist", sceneIndex, root));
      }
      if (doc.nodes_[static_cast<std::size_t>(root)].parent >= 0) {
        return Status::error(ErrorCode::MalformedData,
                             fmt::format("scene {}: node {} is a root of the scene but also a child of node {}",
                                         sceneIndex, root, doc.nodes_[static_cast<std::size_t>(root)].parent));
      }
      if (seen.insert(root).second) {
        doc.roots_.push_back(root);
      }
    }
    if (doc.triangleCount() == 0) {
      return Status::error(
          ErrorCode::MalformedData,
          skippedPrimitives > 0
              ? fmt::format("the file has no triangles to draw ({} primitive(s) of points or lines only)",
                            skippedPrimitives)
              : std::string("the file has no triangles to draw"));
    }
    return {};
  }

  Status buildMeshes() {
    std::size_t total = 0;
    for (std::size_t m = 0; m < model.meshes.size(); ++m) {
      Mesh mesh;
      const auto& gm = model.meshes[m];
      for (std::size_t p = 0; p < gm.primitives.size(); ++p) {
        const std::string what = fmt::format("mesh {} primitive {}", m, p);
        if (Status st = appendPrimitive(gm.primitives[p], what, mesh); !st) {
          return st;
        }
        if (!gm.primitives[p].targets.empty()) {
          doc.notes_.push_back(fmt::format("{}: morph targets are not applied (the base shape is drawn)", what));
        }
      }
      total += mesh.triangles.size();
      if (total > kMaxTriangles) {
        return Status::error(ErrorCode::Unsupported,
                             fmt::format("more than {} triangles, more than tsao renders", kMaxTriangles));
      }
      doc.meshes_.push_back(std::move(mesh));
    }
    return {};
  }

  Status appendPrimitive(const tinygltf::Primitive& prim, const std::string& what, Mesh& mesh) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) {
      doc.notes_.push_back(fmt::format("{}: points or lines (mode {}) are not drawn", what, mode));
      ++skippedPrimitives;
      return {};
    }
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      return Status::error(ErrorCode::MalformedData,
                           fmt::format("{}: mode {} is not a glTF primitive mode", what, mode));
    }
    const auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) {
      return Status::error(ErrorCode::MalformedData, fmt::format("{}: no POSITION attribute", what));
    }
    std::vector<float> xyz;
    if (Status st = gltf::readFloats(model, pos->second, 3, what + " POSITION", xyz); !st) {
      return st;
    }
    if (!finite(xyz)) {
      return Status::error(ErrorCode::MalformedData, fmt::format("{} POSITION: a position is NaN or infinite", what));
    }
    const std::size_t vertexCount = xyz.size() / 3;
    std::vector<std::uint32_t> indices;
    if (prim.indices >= 0) {
      if (Status st = gltf::readIndices(model, prim.indices, what + " indices", indices); !st) {
        return st;
      }
      for (std::size_t i = 0; i < indices.size(); ++i) {
        if (indices[i] >= vertexCount) {
          return Status::error(ErrorCode::MalformedData,
                               fmt::format("{} indices: index {} is {}, out of range (the primitive has {} vertices)",
                                           what, i, indices[i], vertexCount));
        }
      }
    } else {
      indices.resize(vertexCount);
      for (std::size_t i = 0; i < vertexCount; ++i) {
        indices[i] = static_cast<std::uint32_t>(i);
      }
    }
    if (mode == TINYGLTF_MODE_TRIANGLES && indices.size() % 3 != 0) {
      return Status::error(ErrorCode::MalformedData,
                           fmt::format("{}: {} {} for TRIANGLES, not a multiple of 3", what, indices.size(),
                                       prim.indices >= 0 ? "indices" : "vertices"));
    }
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    if (mesh.positions.size() + vertexCount > std::numeric_limits<std::uint32_t>::max()) {
      return Status::error(ErrorCode::Unsupported, fmt::format("{}: too many vertices in one mesh", what));
    }
    for (std::size_t v = 0; v < vertexCount; ++v) {
      mesh.positions.emplace_back(xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]);
    }
    auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      if (a != b && b != c && a != c) {
        mesh.triangles.emplace_back(base + a, base + b, base + c);
      }
    };
    const std::size_t n = indices.size();
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      for (std::size_t i = 0; i + 2 < n; i += 3) {
        add(indices[i], indices[i + 1], indices[i + 2]);
      }
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (std::size_t i = 0; i + 2 < n; ++i) {  // every other triangle flips to keep the winding
        if (i % 2 == 0) {
          add(indices[i], indices[i + 1], indices[i + 2]);
        } else {
          add(indices[i + 1], indices[i], indices[i + 2]);
        }
      }
    } else {
      for (std::size_t i = 1; i + 1 < n; ++i) {
        add(indices[0], indices[i], indices[i + 1]);
      }
    }
    return {};
  }

  Status buildCameras() {
    for (std::size_t c = 0; c < model.cameras.size(); ++c) {
      const tinygltf::Camera& gc = model.cameras[c];
      GltfCamera cam;
      cam.name = gc.name.empty() ? fmt::format("camera {}", c) : gc.name;
      if (gc.type == "perspective") {
        const auto& p = gc.perspective;
        if (!std::isfinite(p.yfov) || p.yfov <= 0.0 || p.yfov >= 3.14159 || !std::isfinite(p.znear) || p.znear <= 0.0 ||
            !std::isfinite(p.zfar) || p.zfar < 0.0 || (p.zfar > 0.0 && p.zfar <= p.znear)) {
          return Status::error(ErrorCode::MalformedData,
                               fmt::format("camera {}: yfov {}, znear {}, zfar {} do not make a perspective camera", c,
                                           p.yfov, p.znear, p.zfar));
        }
        cam.perspective = true;
        cam.yfovRadians = static_cast<float>(p.yfov);
        cam.znear = static_cast<float>(p.znear);
        cam.zfar = static_cast<float>(p.zfar);
      }
      doc.cameras_.push_back(cam);
    }
    return {};
  }

  Status vectorOf(const std::vector<double>& v, std::size_t n, const std::string& what, float* out) {
    if (v.empty()) {
      return {};
    }
    if (v.size() != n) {
      return Status::error(ErrorCode::MalformedData, fmt::format("{} has {} numbers, expected {}", what, v.size(), n));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(v[i]) || std::abs(v[i]) > 1e30) {
        return Status::error(ErrorCode::MalformedData, fmt::format("{} has a NaN, infinite or absurd element", what));
      }
      out[i] = static_cast<float>(v[i]);
    }
    return {};
  }

  Status buildNodes() {
    const std::size_t n = model.nodes.size();
    doc.nodes_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const tinygltf::Node& gn = model.nodes[i];
      GltfNode& node = doc.nodes_[i];
      node.name = gn.name.empty() ? fmt::format("node {}", i) : gn.name;
      const std::string what = fmt::format("node {}", i);
      if (gn.mesh >= 0 && static_cast<std::size_t>(gn.mesh) >= doc.meshes_.size()) {
        return Status::error(ErrorCode::MalformedData,
                             fmt::format("{} names mesh {}, which does not exist", what, gn.mesh));
      }
      if (gn.camera >= 0 && static_cast<std::size_t>(gn.camera) >= doc.cameras_.size()) {
        return Status::error(ErrorCode::MalformedData,
                             fmt::format("{} names camera {}, which does not exist", what, gn.camera));
      }
      node.mesh = gn.mesh;
      node.camera = gn.camera;
      if (gn.skin >= 0 && gn.mesh >= 0) {
        doc.notes_.push_back(fmt::format("{}: skinned mesh drawn in its bind pose (tsao does not skin)", what));
      }
      float m[16] = {};
      if (!gn.matrix.empty()) {
        if (Status st = vectorOf(gn.matrix, 16, what + " matrix", m); !st) {
          return st;
        }
        node.matrix = glm::make_mat4(m);
      }
      float t[3] = {0, 0, 0};
      float r[4] = {0, 0, 0, 1};
      float s[3] = {1, 1, 1};
      for (auto [v, count, out, name] :
           {std::tuple{&gn.translation, 3, t, "translation"}, std::tuple{&gn.rotation, 4, r, "rotation"},
            std::tuple{&gn.scale, 3, s, "scale"}}) {
        if (Status st = vectorOf(*v, static_cast<std::size_t>(count), what + " " + name, out); !st) {
          return st;
        }
      }
      node.translation = glm::vec3(t[0], t[1], t[2]);
      node.scale = glm::vec3(s[0], s[1], s[2]);
      const glm::quat q(r[3], r[0], r[1], r[2]);
      if (glm::length(q) < 1e-6f) {
        return Status::error(ErrorCode::MalformedData, fmt::format("{} rotation is a zero quaternion", what));
      }
      node.rotation = glm::normalize(q);
      if (Status st = readInstances(gn, what, node); !st) {
        return st;
      }
      for (int c : gn.children) {
        if (c < 0 || static_cast<std::size_t>(c) >= n) {
          return Status::error(ErrorCode::MalformedData,
                               fmt::format("{} names child {}, which does not exist", what, c));
        }
        if (static_cast<std::size_t>(c) == i) {
          return Status::error(ErrorCode::MalformedData,
                               fmt::format("{} is its own child (a cycle in the node hierarchy)", what));
        }
        node.children.push_back(c);
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (int c : doc.nodes_[i].children) {
        GltfNode& child = doc.nodes_[static_cast<std::size_t>(c)];
        if (child.parent >= 0 && static_cast<std::size_t>(child.parent) != i) {
          return Status::error(ErrorCode::MalformedData,
                               fmt::format("node {} has two parents (nodes {} and {}); glTF node hierarchies are trees",
                                           c, child.parent, i));
        }
        child.parent = static_cast<int>(i);
      }
    }
    // With one parent each, a cycle is a chain of parents that never reaches a root.
    for (std::size_t i = 0; i < n; ++i) {
      int p = doc.nodes_[i].parent;
      std::size_t steps = 0;
      while (p >= 0) {
        if (++steps > n) {
          return Status::error(ErrorCode::MalformedData,
                               fmt::format("node {} is its own ancestor (a cycle in the node hierarchy)", i));
        }
        p = doc.nodes_[static_cast<std::size_t>(p)].parent;
      }
    }
    return {};
  }

  // EXT_mesh_gpu_instancing: TRANSLATION, ROTATION and SCALE accessors, one element per instance.
  Status readInstances(const tinygltf::Node& gn, const std::string& what, GltfNode& node) {
    const auto ext = gn.extensions.find("EXT_mesh_gpu_instancing");
    if (ext == gn.extensions.end()) {
      return {};
    }
    if (!ext->second.IsObject() || !ext->second.Has("attributes") || !ext->second.Get("attributes").IsObject()) {
      return Status::error(ErrorCode::MalformedData,
                           fmt::format("{} EXT_mesh_gpu_instancing: no 'attributes' object", what));
    }
    const tinygltf::Value& attributes = ext->second.Get("attributes");
    std::vector<float> channels[3];
    const char* names[3] = {"TRANSLATION", "ROTATION", "SCALE"};
    const int components[3] = {3, 4, 3};
    std::size_t count = 0;
    bool any = false;
    for (int k = 0; k < 3; ++k) {
      if (!attributes.Has(names[k])) {
        continue;
      }
      const tinygltf::Value& index = attributes.Get(names[k]);
      if (!index.IsNumber()) {
        return Status::error(ErrorCode::MalformedData,
                             fmt::format("{} EXT_mesh_gpu_instancing {}: not an accessor index", what, names[k]));
      }
      const std::string part = fmt::format("{} EXT_mesh_gpu_instancing {}", what, names[k]);
      if (Status st = gltf::readFloats(model, index.GetNumberAsInt(), components[k], part, channels[k]); !st) {
        return st;
      }
      if (!finite(channels[k])) {
        return Status::error(ErrorCode::MalformedData, part + ": a value is NaN or infinite");
      }
      const std::size_t c = channels[k].size() / static_cast<std::size_t>(components[k]);
      if (any && c != count) {
        return Status::error(ErrorCode::MalformedData,
                             fmt::format("{}: {} instances, but another attribute has {}", part, c, count));
      }
      count = c;
      any = true;
    }
    for (std::size_t i = 0; i < count; ++i) {
      glm::vec3 t(0.0f);
      glm::quat r(1.0f, 0.0f, 0.0f, 0.0f);
      glm::vec3 s(1.0f);
      if (!channels[0].empty()) {
        t = glm::vec3(channels[0][3 * i], channels[0][3 * i + 1], channels[0][3 * i + 2]);
      }
      if (!channels[1].empty()) {
        const float* q = &channels[1][4 * i];
        const glm::quat raw(q[3], q[0], q[1], q[2]);
        r = glm::length(raw) > 1e-6f ? glm::normalize(raw) : r;
      }
      if (!channels[2].empty()) {
        s = glm::vec3(channels[2][3 * i], channels[2][3 * i + 1], channels[2][3 * i + 2]);
      }
      node.instances.push_back(glm::translate(glm::mat4(1.0f), t) * glm::mat4_cast(r) * glm::scale(glm::mat4(1.0f), s));
    }
    return {};
  }

  Status buildAnimations() {
    for (std::size_t a = 0; a < model.animations.size(); ++a) {
      const tinygltf::Animation& anim = model.animations[a];
      for (std::size_t c = 0; c < anim.channels.size(); ++c) {
        const tinygltf::AnimationChannel& ch = anim.channels[c];
        const std::string what = fmt::format("animation {} channel {}", a, c);
        if (ch.target_node < 0 || static_cast<std::size_t>(ch.target_node) >= doc.nodes_.size()) {
          if (ch.target_node < 0) {
            continue;  // no target: the spec says to ignore the channel
          }
          return Status::error(ErrorCode::MalformedData,
                               fmt::format("{} targets node {}, which does not exist", what, ch.target_node));
        }
        if (ch.sampler < 0 || static_cast<std::size_t>(ch.sampler) >= anim.samplers.size()) {
          return Status::error(ErrorCode::MalformedData,
                               fmt::format("{} names sampler {}, which does not exist", what, ch.sampler));
        }
        GltfNode& node = doc.nodes_[static_cast<std::size_t>(ch.target_node)];
        std::optional<GltfTrack>* slot = nullptr;
        int components = 3;
        if (ch.target_path == "translation") {
          slot = &node.animTranslation;
        } else if (ch.target_path == "rotation") {
          slot = &node.animRotation;
          components = 4;
        } else if (ch.target_path == "scale") {
          slot = &node.animScale;
        } else if (ch.target_path == "weights") {
          doc.notes_.push_back(fmt::format("{}: morph weights are not animated", what));
          continue;
        } else {
          return Status::error(
              ErrorCode::MalformedData,
              fmt::format("{}: target path '{}' is not translation, rotation, scale or weights", what, ch.target_path));
        }
        GltfTrack track;
        if (Status st = readTrack(anim.samplers[static_cast<std::size_t>(ch.sampler)], components, what, track); !st) {
          return st;
        }
        doc.animationSeconds_ = std::max(doc.animationSeconds_, static_cast<double>(track.times.back()));
        *slot = std::move(track);
      }
    }
    return {};
  }

  Status readTrack(const tinygltf::AnimationSampler& s, int components, const std::string& what, GltfTrack& track) {
    if (s.interpolation == "LINEAR" || s.interpolation.empty()) {
      track.interpolation = GltfTrack::Interpolation::Linear;
    } else if (s.interpolation == "STEP") {
      track.interpolation = GltfTrack::Interpolation::Step;
    } else if (s.interpolation == "CUBICSPLINE") {
      track.interpolation = GltfTrack::Interpolation::CubicSpline;
    } else {
      return Status::error(
          ErrorCode::MalformedData,
          fmt::format("{}: interpolation '{}' is not LINEAR, STEP or CUBICSPLINE", what, s.interpolation));
    }
    if (Status st = gltf::readFloats(model, s.input, 1, what + " input", track.times); !st) {
      return st;
    }
    if (track.times.empty()) {
      return Status::error(ErrorCode::MalformedData, what + " input: no key times");
    }
    for (std::size_t i = 0; i < track.times.size(); ++i) {
      if (!std::isfinite(track.times[i]) || track.times[i] < 0.0f || track.times[i] > 1e6f) {
        return Status::error(ErrorCode::MalformedData,
                             fmt::format("{} input: key time {} is {}", what, i, track.times[i]));
      }
      if (i > 0 && track.times[i] < track.times[i - 1]) {
        return Status::error(ErrorCode::MalformedData, fmt::format("{} input: key times decrease at key {}", what, i));
      }
    }
    std::vector<float> out;
    if (Status st = gltf::readFloats(model, s.output, components, what + " output", out); !st) {
      return st;
    }
    if (!finite(out)) {
      return Status::error(ErrorCode::MalformedData, what + " output: a value is NaN or infinite");
    }
    const std::size_t perKey = track.interpolation == GltfTrack::Interpolation::CubicSpline ? 3 : 1;
    const std::size_t values = out.size() / static_cast<std::size_t>(components);
    if (values != perKey * track.times.size()) {
      return Status::error(ErrorCode::MalformedData,
                           fmt::format("{}: {} output values for {} key times (expected {})", what, values,
                                       track.times.size(), perKey * track.times.size()));
    }
    track.rotation = components == 4;
    for (std::size_t v = 0; v < values; ++v) {
      const float* p = &out[v * static_cast<std::size_t>(components)];
      track.values.emplace_back(p[0], p[1], p[2], components == 4 ? p[3] : 0.0f);
    }
    return {};
  }
};

Status buildGltfDocument(const tinygltf::Model& model, GltfDocument& doc) { return GltfBuilder{model, doc}.build(); }

}  // namespace tsao::harness
