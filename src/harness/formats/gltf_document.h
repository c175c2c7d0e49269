// A glTF 2.0 file as the harness needs it: triangle meshes, the node tree with its transforms,
// animations of translation, rotation and scale, and cameras. tinygltf (Debian's libtinygltf)
// parses the file; everything it hands over is checked here before use (every index against
// its array, every accessor against its buffer view and buffer, every value for NaN and
// infinity), so a malformed file ends in one message naming the file, the element and the
// problem, and never in an out-of-bounds read.
//
// Supported: primitive modes TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN (points and lines are
// skipped), every index type, non-indexed primitives, byte strides, sparse accessors,
// normalized and integer positions (KHR_mesh_quantization), node matrices and TRS, instancing
// (several nodes sharing a mesh, and EXT_mesh_gpu_instancing), data URIs, external buffers,
// .glb. Animations: translation, rotation and scale with STEP, LINEAR and CUBICSPLINE; morph
// weights and skins are not applied (the base shape and bind pose are drawn, and the notes
// say so). Units are the file's: glTF's rule is metres; a shot's `scale` converts others.
#ifndef TSAO_HARNESS_GLTF_DOCUMENT_H
#define TSAO_HARNESS_GLTF_DOCUMENT_H

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "harness/scene/scene.h"
#include "tsao/tsao.h"

namespace tsao::harness {

// One animated property of a node (glTF animation sampler, checked).
struct GltfTrack {
  enum class Interpolation { Step, Linear, CubicSpline };
  Interpolation interpolation = Interpolation::Linear;
  std::vector<float> times;       // seconds, non-decreasing, at least one
  std::vector<glm::vec4> values;  // xyz for translation and scale; quaternion xyzw for rotation;
                                  // CUBICSPLINE: (in-tangent, value, out-tangent) per key
  bool rotation = false;

  // The value at `seconds` (clamped to the keys' range).
  glm::vec4 sample(double seconds) const;
};

struct GltfNode {
  std::string name;  // the file's name, or "node N"
  int mesh = -1;
  int camera = -1;
  int parent = -1;
  std::vector<int> children;
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
  glm::vec3 scale{1.0f};
  std::optional<glm::mat4> matrix;  // when the file gives a matrix instead of TRS
  std::optional<GltfTrack> animTranslation, animRotation, animScale;
  std::vector<glm::mat4> instances;  // EXT_mesh_gpu_instancing: per-instance local transforms

  bool animated() const { return animTranslation || animRotation || animScale; }
  // The node's transform relative to its parent at `seconds` (animations applied when `animate`).
  glm::mat4 local(double seconds, bool animate) const;
};

struct GltfCamera {
  std::string name;
  bool perspective = false;
  float yfovRadians = 0.0f;
  float znear = 0.0f;
  float zfar = 0.0f;  // 0: infinite
};

class GltfDocument {
 public:
  // Reads and checks a .gltf or .glb file (external buffers are read beside it).
  static Status load(const std::filesystem::path& file, GltfDocument& out);
  // The same from memory, with `name` in messages; external files are refused (the fuzzer's
  // entry point, and safe for untrusted bytes). `binary`: .glb bytes.
  static Status parse(const std::uint8_t* data, std::size_t size, const std::string& name, bool binary,
                      GltfDocument& out);

  const std::string& name() const { return name_; }
  const std::vector<GltfNode>& nodes() const { return nodes_; }
  const std::vector<Mesh>& meshes() const { return meshes_; }
  const std::vector<GltfCamera>& cameras() const { return cameras_; }
  // Root nodes of the scene that is drawn (the file's default scene, else its first).
  const std::vector<int>& roots() const { return roots_; }
  // Longest animation (seconds); animations loop over it. 0 without animations.
  double animationSeconds() const { return animationSeconds_; }
  std::size_t triangleCount() const;
  // What the loader skipped or could not apply (morph targets, skins, points, lines...).
  const std::vector<std::string>& notes() const { return notes_; }

  // The node's world transform at `seconds` (file units).
  glm::mat4 world(int node, double seconds, bool animate) const;
  // True when the node or one of its ancestors is animated.
  bool animatedFromRoot(int node) const;
  // A node by index ("3") or name; -1 when there is none.
  int findNode(const std::string& nameOrIndex) const;

 private:
  std::string name_;
  std::vector<GltfNode> nodes_;
  std::vector<Mesh> meshes_;
  std::vector<GltfCamera> cameras_;
  std::vector<int> roots_;
  double animationSeconds_ = 0.0;
  std::vector<std::string> notes_;

  friend struct GltfBuilder;
};

}  // namespace tsao::harness

#endif
