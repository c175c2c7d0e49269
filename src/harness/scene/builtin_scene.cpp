// The built-in scene. Units: metres. Y up; the hall spans x in [-8, 8], z in [-6, 6], y in [0, 5].
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "harness/scene/lab_scenes.h"
#include "harness/scene/scene.h"

namespace tsao::harness {

void Mesh::addBox(glm::vec3 lo, glm::vec3 hi, const glm::mat4& transform) {
  const auto base = static_cast<unsigned>(positions.size());
  for (int i = 0; i < 8; ++i) {
    glm::vec3 p((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
    positions.push_back(glm::vec3(transform * glm::vec4(p, 1.0f)));
  }
  // Two triangles per face, counter-clockwise seen from outside (glTF's and Embree's front face);
  // corner indices by bit (x = 1, y = 2, z = 4).
  static const unsigned faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces) {
    triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
    triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
  }
}

void Mesh::addSphere(glm::vec3 centre, float radius, int segments, int rings) {
  const auto base = static_cast<unsigned>(positions.size());
  for (int r = 0; r <= rings; ++r) {
    float phi = 3.14159265f * static_cast<float>(r) / static_cast<float>(rings);
    for (int s = 0; s <= segments; ++s) {
      float theta = 6.2831853f * static_cast<float>(s) / static_cast<float>(segments);
      positions.push_back(
          centre + radius * glm::vec3(std::sin(phi) * std::cos(theta), std::cos(phi), std::sin(phi) * std::sin(theta)));
    }
  }
  const auto row = static_cast<unsigned>(segments + 1);
  for (unsigned r = 0; r < static_cast<unsigned>(rings); ++r) {
    for (unsigned s = 0; s < static_cast<unsigned>(segments); ++s) {
      unsigned a = base + r * row + s;
      unsigned b = a + row;
      triangles.emplace_back(a, a + 1, b);  // counter-clockwise seen from outside
      triangles.emplace_back(a + 1, b + 1, b);
    }
  }
}

void Mesh::append(const Mesh& other, const glm::mat4& transform) {
  const auto base = static_cast<unsigned>(positions.size());
  for (const glm::vec3& p : other.positions) {
    positions.push_back(glm::vec3(transform * glm::vec4(p, 1.0f)));
  }
  for (const glm::uvec3& t : other.triangles) {
    triangles.push_back(t + glm::uvec3(base));
  }
}

namespace {

constexpr float kHalfX = 8.0f;
constexpr float kHalfZ = 6.0f;
constexpr float kHeight = 5.0f;
constexpr float kPillarX[] = {-4.5f, -1.5f, 1.5f, 4.5f};
constexpr float kPillarZ[] = {-2.5f, 2.5f};

void addShell(Mesh& m) {
  const float t = 0.3f;
  m.addBox({-kHalfX - t, -t, -kHalfZ - t}, {kHalfX + t, 0.0f, kHalfZ + t});              // floor
  m.addBox({-kHalfX - t, kHeight, -kHalfZ - t}, {kHalfX + t, kHeight + t, kHalfZ + t});  // ceiling
  m.addBox({-kHalfX - t, 0.0f, -kHalfZ - t}, {-kHalfX, kHeight, kHalfZ + t});            // left wall
  m.addBox({kHalfX, 0.0f, -kHalfZ - t}, {kHalfX + t, kHeight, kHalfZ + t});              // right wall
  m.addBox({-kHalfX, 0.0f, -kHalfZ - t}, {kHalfX, kHeight, -kHalfZ});                    // back wall
  m.addBox({-kHalfX, 0.0f, kHalfZ}, {kHalfX, kHeight, kHalfZ + t});                      // front wall
  // A skirting board along the back wall and a doorway frame in the left wall.
  m.addBox({-kHalfX, 0.0f, -kHalfZ}, {kHalfX, 0.15f, -kHalfZ + 0.06f});
  m.addBox({-kHalfX, 0.0f, -1.2f}, {-kHalfX + 0.12f, 2.4f, -1.0f});
  m.addBox({-kHalfX, 0.0f, 1.0f}, {-kHalfX + 0.12f, 2.4f, 1.2f});
  m.addBox({-kHalfX, 2.4f, -1.2f}, {-kHalfX + 0.12f, 2.6f, 1.2f});
}

void addPillarsArchesBeams(Mesh& m) {
  for (float z : kPillarZ) {
    for (float x : kPillarX) {
      m.addBox({x - 0.45f, 0.0f, z - 0.45f}, {x + 0.45f, 0.3f, z + 0.45f});   // plinth
      m.addBox({x - 0.3f, 0.3f, z - 0.3f}, {x + 0.3f, 3.6f, z + 0.3f});       // shaft
      m.addBox({x - 0.42f, 3.6f, z - 0.42f}, {x + 0.42f, 3.85f, z + 0.42f});  // capital
    }
    // Arches between neighbouring pillars: voussoirs on a half circle over the gap.
    for (int i = 0; i + 1 < 4; ++i) {
      float cx = 0.5f * (kPillarX[i] + kPillarX[i + 1]);
      float span = 0.5f * (kPillarX[i + 1] - kPillarX[i]) - 0.3f;
      const int pieces = 9;
      for (int k = 0; k < pieces; ++k) {
        float a = 3.14159265f * (static_cast<float>(k) + 0.5f) / static_cast<float>(pieces);
        glm::mat4 t = glm::translate(glm::mat4(1.0f), {cx + span * std::cos(a), 3.85f + span * std::sin(a), z});
        t = glm::rotate(t, a, {0.0f, 0.0f, 1.0f});
        float len = 3.14159265f * span / static_cast<float>(pieces) * 0.55f;
        m.addBox({-0.05f, -len, -0.25f}, {0.35f, len, 0.25f}, t);
      }
      // Spandrel up to the beam level above the arch crown.
      m.addBox({kPillarX[i] + 0.3f, 3.85f + span + 0.3f, z - 0.25f}, {kPillarX[i + 1] - 0.3f, 4.6f, z + 0.25f});
    }
  }
  for (float x : kPillarX) {  // beams across the hall, pillar to pillar and into the walls
    m.addBox({x - 0.2f, 4.6f, -kHalfZ}, {x + 0.2f, kHeight, kHalfZ});
  }
}

void addStepsAndProps(Mesh& m) {
  for (int s = 0; s < 5; ++s) {  // steps against the back wall, right corner
    float h = 0.2f * static_cast<float>(s + 1);
    float z0 = -kHalfZ + 0.35f * static_cast<float>(4 - s);
    m.addBox({5.0f, 0.0f, -kHalfZ}, {kHalfX, h, z0 + 0.35f});
  }
  m.addBox({5.0f, 1.0f, -kHalfZ}, {kHalfX, 1.1f, -kHalfZ + 0.35f});  // landing slab
  // Crates in the back-left corner, one stacked.
  m.addBox({-kHalfX, 0.0f, -kHalfZ}, {-kHalfX + 0.9f, 0.9f, -kHalfZ + 0.9f});
  m.addBox({-kHalfX + 1.0f, 0.0f, -kHalfZ}, {-kHalfX + 1.6f, 0.6f, -kHalfZ + 0.6f});
  m.addBox({-kHalfX + 0.1f, 0.9f, -kHalfZ + 0.1f}, {-kHalfX + 0.7f, 1.5f, -kHalfZ + 0.7f},
           glm::rotate(glm::mat4(1.0f), 0.0f, {0.0f, 1.0f, 0.0f}));
  // A bench against the right wall: seat and two legs.
  m.addBox({kHalfX - 0.5f, 0.45f, 0.5f}, {kHalfX - 0.05f, 0.55f, 3.0f});
  m.addBox({kHalfX - 0.45f, 0.0f, 0.6f}, {kHalfX - 0.1f, 0.45f, 0.75f});
  m.addBox({kHalfX - 0.45f, 0.0f, 2.75f}, {kHalfX - 0.1f, 0.45f, 2.9f});
  // A ball resting in the front-left corner and a low table in the middle.
  m.addSphere({-kHalfX + 0.6f, 0.55f, kHalfZ - 0.6f}, 0.55f);
  m.addBox({-0.8f, 0.7f, -0.5f}, {0.8f, 0.8f, 0.5f});
  for (float sx : {-0.7f, 0.6f}) {
    for (float sz : {-0.4f, 0.3f}) {
      m.addBox({sx, 0.0f, sz}, {sx + 0.1f, 0.7f, sz + 0.1f});
    }
  }
}

// 96-frame camera path: dolly (0-47), fast pan (48-63), cut, slow orbit by the steps (64-95).
constexpr int kPathFrames = 96;

CameraPose hallCamera(int frame) {
  int f = frame % kPathFrames;
  CameraPose c;
  c.fovYDegrees = 60.0f;
  const glm::vec3 dollyStart(-1.5f, 1.7f, 5.2f);
  const glm::vec3 dollyEnd(-3.0f, 1.6f, 3.6f);
  const glm::vec3 wallTarget(-7.5f, 0.7f, 0.0f);
  if (f < 48) {
    float t = static_cast<float>(f) / 48.0f;
    c.eye = glm::mix(dollyStart, dollyEnd, t);
    c.target = wallTarget;
  } else if (f < 64) {
    float t = static_cast<float>(f - 48) / 16.0f;
    float s = t * t * (3.0f - 2.0f * t);
    c.eye = dollyEnd;
    glm::vec3 panEnd(4.0f, 1.0f, -5.0f);
    c.target = glm::mix(wallTarget, panEnd, s);
  } else {
    float t = static_cast<float>(f - 64) / 32.0f;
    float a = 0.9f + 0.35f * t;
    glm::vec3 centre(5.5f, 0.8f, -3.5f);
    c.eye = centre + glm::vec3(-5.0f * std::cos(a), 1.6f, 5.0f * std::sin(a));
    c.target = centre;
  }
  return c;
}

}  // namespace

Scene builtinScene() {
  Scene s;
  s.name = "hall";
  addShell(s.staticMesh);
  addPillarsArchesBeams(s.staticMesh);
  addStepsAndProps(s.staticMesh);

  MovingObject ball;
  ball.name = "ball";
  ball.mesh.addSphere({0.0f, 0.0f, 0.0f}, 0.45f);
  // Rolls along the left wall, 0.15 m from it, touching the floor; up to 3.2 m/s.
  ball.transform = [](double t) {
    float z = 4.0f * static_cast<float>(std::sin(0.8 * t));
    return glm::translate(glm::mat4(1.0f), {-kHalfX + 0.45f + 0.15f, 0.45f, z});
  };
  s.movers.push_back(std::move(ball));

  MovingObject crate;
  crate.name = "crate";
  crate.mesh.addBox({-0.3f, 0.0f, -0.3f}, {0.3f, 0.6f, 0.3f});
  // Circles the pillar at (-4.5, -2.5) at 0.25 m from its plinth, turning as it goes.
  crate.transform = [](double t) {
    float a = static_cast<float>(1.3 * t);
    glm::mat4 m = glm::translate(glm::mat4(1.0f), {-4.5f + 1.1f * std::cos(a), 0.0f, -2.5f + 1.1f * std::sin(a)});
    return glm::rotate(m, -a, {0.0f, 1.0f, 0.0f});
  };
  s.movers.push_back(std::move(crate));

  s.camera = hallCamera;
  s.isCut = [](int frame) { return frame > 0 && (frame % kPathFrames == 64 || frame % kPathFrames == 0); };
  return s;
}

std::vector<std::string> builtinSceneNames() {
  return {"hall", "corner", "rolling-ball", "disocclusion", "close-pass", "still-cut", "thin"};
}

Scene builtinScene(const std::string& name) {
  if (name == "corner") {
    return cornerScene();
  }
  if (name == "rolling-ball") {
    return rollingBallScene();
  }
  if (name == "disocclusion") {
    return disocclusionScene();
  }
  if (name == "close-pass") {
    return closePassScene();
  }
  if (name == "still-cut") {
    return stillCutScene();
  }
  if (name == "thin") {
    return thinScene();
  }
  return builtinScene();
}

}  // namespace tsao::harness
