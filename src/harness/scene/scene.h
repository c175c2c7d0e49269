// Scenes the harness renders: static triangles, rigidly moving objects, and a camera path.
#ifndef TSAO_HARNESS_SCENE_H
#define TSAO_HARNESS_SCENE_H

#include <functional>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace tsao::harness {

struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::uvec3> triangles;

  // An axis-aligned box [lo, hi], optionally transformed.
  void addBox(glm::vec3 lo, glm::vec3 hi, const glm::mat4& transform = glm::mat4(1.0f));
  // A UV sphere.
  void addSphere(glm::vec3 centre, float radius, int segments = 24, int rings = 16);
  void append(const Mesh& other, const glm::mat4& transform = glm::mat4(1.0f));
};

// A rigid object whose world transform is a function of time (seconds).
struct MovingObject {
  std::string name;
  Mesh mesh;  // in object space
  std::function<glm::mat4(double seconds)> transform;
};

struct CameraPose {
  glm::vec3 eye{0.0f};
  glm::vec3 target{0.0f, 0.0f, -1.0f};
  float fovYDegrees = 60.0f;
  glm::vec3 up{0.0f, 1.0f, 0.0f};  // need not be exact; only its part across the view direction counts
};

// The view matrix of a pose (right-handed, looking down -Z). When `up` is along the view
// direction another up is taken, so every pose with eye != target has a view.
glm::mat4 viewMatrix(const CameraPose& pose);

struct Scene {
  std::string name;
  Mesh staticMesh;
  std::vector<MovingObject> movers;
  double framesPerSecond = 30.0;
  std::function<CameraPose(int frame)> camera;
  // True when `frame` starts a new shot: the camera jumps and history must not be used.
  std::function<bool(int frame)> isCut;
  float nearPlane = 0.05f;
  float farPlane = 100.0f;
};

// The built-in scene "hall": a pillared hall with arches, ceiling beams, steps and props in
// corners and against walls; a ball rolling along a wall and a crate circling a pillar cast
// moving occlusion on static surfaces. Camera: a slow dolly, a fast pan, a cut, a slow orbit
// (96 frames at 30 fps, repeating with a cut).
Scene builtinScene();

// Names of the built-in scenes, for --help and errors: "hall" and the fixed-camera lab scenes
// "corner", "rolling-ball", "disocclusion", "close-pass", "still-cut" and "thin" (lab_scenes.h).
std::vector<std::string> builtinSceneNames();

// A built-in scene by one of those names (anything else: "hall").
Scene builtinScene(const std::string& name);

}  // namespace tsao::harness

#endif
