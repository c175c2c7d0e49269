// A shot file: how a scene is filmed for a run (camera path and cuts, frame count and rate,
// which nodes move and how, props added for moving occlusion, unit scale, effect radius).
// JSON; every key is documented in docs/INPUTS.md, and an unknown key, a wrong type or an
// impossible value is an error naming the file, the key's path and the problem.
#ifndef TSAO_HARNESS_SHOT_H
#define TSAO_HARNESS_SHOT_H

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "tsao/tsao.h"

namespace tsao::harness {

// A rigid motion through time. Positions in metres, in the scaled scene.
struct ShotPath {
  enum class Kind { Line, Circle, Keys };
  Kind kind = Kind::Line;
  // Line: back and forth between `from` and `to` at `speed` m/s.
  glm::vec3 from{0.0f};
  glm::vec3 to{0.0f};
  float speed = 1.0f;
  // Circle: around the vertical axis through `center`, `radius` away (props), at
  // `degreesPerSecond`, starting at `startDegrees`; the object turns with it.
  glm::vec3 center{0.0f};
  float radius = 0.0f;
  float degreesPerSecond = 30.0f;
  float startDegrees = 0.0f;
  // Keys: positions at frames, linear in between, held after the last.
  std::vector<std::pair<int, glm::vec3>> keys;

  // The object-to-world transform at `seconds` (frame rate `fps` for keys). A sphere of
  // `rollRadius` > 0 on a line or keyed path rolls: it turns by the distance travelled.
  glm::mat4 transform(double seconds, double fps, float rollRadius) const;
};

// An object added to the scene so that it has moving occlusion.
struct ShotProp {
  std::string name;
  bool sphere = true;    // else a box
  glm::vec3 size{0.4f};  // sphere: radius in x; box: full extent (metres)
  bool roll = true;      // spheres on lines and keys roll
  ShotPath path;
};

// A node of the scene file made to move: world(t) = path(t) * path(0)^-1 * rest world.
struct ShotMover {
  std::string node;  // name or index
  ShotPath path;
};

struct ShotCameraKey {
  int frame = 0;
  glm::vec3 eye{0.0f};
  glm::vec3 target{0.0f, 0.0f, -1.0f};
  float fovDegrees = 60.0f;
  bool cut = false;  // the camera jumps here: history must not be used
};

struct ShotOrbit {
  glm::vec3 center{0.0f};
  float radius = 5.0f;
  float height = 1.6f;  // eye height (y, metres)
  float degreesPerSecond = 15.0f;
  float startDegrees = 0.0f;
  float fovDegrees = 60.0f;
};

struct Shot {
  std::string name;  // the file, for messages and the report
  std::optional<int> frames;
  std::optional<double> fps;
  std::optional<float> scale;   // scene units to metres
  std::optional<float> radius;  // the effect's radius (metres)
  std::optional<float> nearPlane;
  std::optional<float> farPlane;
  // The camera: keys, an orbit, or one of the file's cameras (index or name); none: default.
  std::variant<std::monostate, std::vector<ShotCameraKey>, ShotOrbit, std::string> camera;
  std::vector<int> cuts;
  bool animations = true;  // play the scene file's own animations
  std::vector<ShotMover> movers;
  std::vector<ShotProp> props;
  bool propsGiven = false;  // "props" present (even empty); absent: a glTF scene gets the default ball
};

// Parses shot JSON; `name` starts every message.
Status parseShot(std::string_view text, const std::string& name, Shot& out);
// Reads and parses a shot file.
Status loadShot(const std::filesystem::path& file, Shot& out);

}  // namespace tsao::harness

#endif
