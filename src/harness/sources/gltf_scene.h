// A glTF document as a harness Scene: static triangles, and a moving object for every mesh node
// that moves (animated, under an animated node, or made to move by a shot), in metres.
#ifndef TSAO_HARNESS_GLTF_SCENE_H
#define TSAO_HARNESS_GLTF_SCENE_H

#include <memory>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "harness/formats/gltf_document.h"
#include "harness/formats/shot.h"
#include "harness/scene/scene.h"

namespace tsao::harness {

struct GltfSceneOptions {
  float scale = 1.0f;             // file units to metres
  bool animate = true;            // play the file's animations
  double fps = 30.0;              // for keyed mover paths
  std::vector<ShotMover> movers;  // nodes a shot makes move
};

// Builds the scene's geometry (no camera: the shot or the default shot gives it). `info`
// receives what was built (triangles, moving objects, animation length, notes).
Status buildGltfScene(const std::shared_ptr<const GltfDocument>& doc, const GltfSceneOptions& options, Scene& out,
                      nlohmann::json& info);

// The pose of a camera node of the document at `seconds` (scaled to metres), and its vertical
// field of view.
struct FileCamera {
  int node = -1;
  int camera = -1;
  std::string name;
};
// Perspective camera nodes reachable from the drawn scene's roots, in node order.
std::vector<FileCamera> fileCameras(const GltfDocument& doc);
CameraPose fileCameraPose(const GltfDocument& doc, const FileCamera& cam, double seconds, float scale, bool animate);

// Axis-aligned bounds of the scene's triangles, movers at time 0.
std::pair<glm::vec3, glm::vec3> sceneBounds(const Scene& scene);

}  // namespace tsao::harness

#endif
