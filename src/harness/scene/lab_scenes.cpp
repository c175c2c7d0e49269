#include "harness/scene/lab_scenes.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace tsao::harness {

Scene cornerScene() {
  Scene s;
  s.name = "corner";
  s.staticMesh.addBox({-4.0f, -0.2f, -4.0f}, {4.0f, 0.0f, 2.0f});  // floor
  s.staticMesh.addBox({-4.0f, 0.0f, -4.2f}, {4.0f, 3.0f, -4.0f});  // back wall
  s.staticMesh.addBox({-4.2f, 0.0f, -4.2f}, {-4.0f, 3.0f, 2.0f});  // left wall
  s.staticMesh.addBox({-1.0f, 0.0f, -4.0f}, {0.0f, 1.0f, -3.0f});  // box against the wall
  s.camera = [](int) {
    CameraPose p;
    p.eye = {1.5f, 1.6f, 1.5f};
    p.target = {-1.5f, 0.5f, -3.0f};
    return p;
  };
  s.isCut = [](int) { return false; };
  return s;
}

Scene rollingBallScene() {
  Scene s = cornerScene();
  s.name = "rolling-ball";
  MovingObject ball;
  ball.name = "ball";
  ball.mesh.addSphere({0.0f, 0.0f, 0.0f}, 0.4f);
  ball.transform = [](double t) {
    return glm::translate(glm::mat4(1.0f), {-3.5f + 1.5f * static_cast<float>(t), 0.4f, -3.5f});
  };
  s.movers.push_back(std::move(ball));
  return s;
}

Scene disocclusionScene() {
  Scene s = cornerScene();
  s.name = "disocclusion";
  MovingObject crate;
  crate.name = "crate";
  crate.mesh.addBox({-0.5f, 0.0f, -0.5f}, {0.5f, 1.2f, 0.5f});
  crate.transform = [](double t) {
    glm::vec3 at = t < 9.5 / 30.0 ? glm::vec3(0.5f, 0.0f, -2.0f) : glm::vec3(0.5f, -50.0f, -2.0f);
    return glm::translate(glm::mat4(1.0f), at);
  };
  s.movers.push_back(std::move(crate));
  return s;
}

Scene closePassScene() {
  Scene s = cornerScene();
  s.name = "close-pass";
  const CameraPose pose = s.camera(0);
  const glm::vec3 forward = glm::normalize(pose.target - pose.eye);
  const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f)));
  const glm::vec3 centre = pose.eye + 1.2f * forward;
  MovingObject ball;
  ball.name = "ball";
  ball.mesh.addSphere({0.0f, 0.0f, 0.0f}, 0.25f);
  ball.transform = [centre, right](double t) {
    return glm::translate(glm::mat4(1.0f), centre + right * (-1.8f + 1.7f * static_cast<float>(t)));
  };
  s.movers.push_back(std::move(ball));
  return s;
}

Scene stillCutScene() {
  Scene s = cornerScene();
  s.name = "still-cut";
  const CameraPose first = s.camera(0);
  s.camera = [first](int frame) {
    if (frame < kStillCutFrame) {
      return first;
    }
    CameraPose p;  // the other side of the box, lower: most of the view is new after the cut
    p.eye = {-2.5f, 1.0f, 0.5f};
    p.target = {-0.2f, 0.4f, -3.6f};
    return p;
  };
  s.isCut = [](int frame) { return frame == kStillCutFrame; };
  return s;
}

Scene thinScene() {
  Scene s;
  s.name = "thin";
  Mesh& m = s.staticMesh;
  // A floor and a back wall 1 m thick and a wall 5 m tall, so that no camera ray passes
  // through either within the thin-occluder size (thin.h): only the props are thin.
  m.addBox({-4.0f, -1.0f, -4.0f}, {4.0f, 0.0f, 1.5f});  // floor
  m.addBox({-4.0f, 0.0f, -5.0f}, {4.0f, 5.0f, -4.0f});  // back wall
  // Two rails (4 cm square) on posts, 0.3 m and 1.0 m in front of the wall.
  for (auto [z, y] : {std::pair{-3.7f, 0.9f}, std::pair{-3.0f, 0.5f}}) {
    m.addBox({-2.1f, y - 0.04f, z - 0.02f}, {-0.3f, y, z + 0.02f});
    for (float x : {-2.1f, -0.34f}) {
      m.addBox({x, 0.0f, z - 0.02f}, {x + 0.04f, y - 0.04f, z + 0.02f});
    }
  }
  // Poles (5 cm square, 2.2 m tall) 0.2, 0.6 and 1.2 m in front of the wall.
  for (auto [x, z] : {std::pair{0.2f, -3.8f}, std::pair{0.7f, -3.4f}, std::pair{1.2f, -2.8f}}) {
    m.addBox({x - 0.025f, 0.0f, z - 0.025f}, {x + 0.025f, 2.2f, z + 0.025f});
  }
  // A stool: a 3 cm seat on four legs 3.5 cm square, 0.45 m tall, 0.8 m in front of the wall.
  const glm::vec3 stool(2.2f, 0.0f, -3.2f);
  m.addBox(stool + glm::vec3(-0.2f, 0.42f, -0.2f), stool + glm::vec3(0.2f, 0.45f, 0.2f));
  for (float dx : {-0.2f, 0.165f}) {
    for (float dz : {-0.2f, 0.165f}) {
      m.addBox(stool + glm::vec3(dx, 0.0f, dz), stool + glm::vec3(dx + 0.035f, 0.42f, dz + 0.035f));
    }
  }
  // A thin plate (2 cm) hung 0.5 m in front of the wall.
  m.addBox({2.7f, 0.4f, -3.51f}, {3.5f, 1.4f, -3.49f});
  // A shelf with depth behind its boards: 0.5 m deep, open toward the camera, 3 cm panels.
  const float x0 = -3.6f, x1 = -2.4f, back = -4.0f, front = -3.5f;
  m.addBox({x0, 0.0f, back}, {x0 + 0.03f, 1.6f, front});
  m.addBox({x1 - 0.03f, 0.0f, back}, {x1, 1.6f, front});
  for (float y : {0.5f, 1.0f, 1.57f}) {
    m.addBox({x0, y, back}, {x1, y + 0.03f, front});
  }
  // A moving pole (5 cm, 1.8 m tall) sweeping 1 m in front of the wall and back, 0.6 m/s.
  MovingObject pole;
  pole.name = "pole";
  pole.mesh.addBox({-0.025f, 0.0f, -0.025f}, {0.025f, 1.8f, 0.025f});
  pole.transform = [](double t) {
    const double phase = std::fmod(0.6 * t, 6.0);  // 3 m out, 3 m back
    const float x = static_cast<float>(-1.5 + (phase < 3.0 ? phase : 6.0 - phase));
    return glm::translate(glm::mat4(1.0f), {x, 0.0f, -3.0f});
  };
  s.movers.push_back(std::move(pole));
  // A slow sideways dolly (0.5 m each way over 96 frames) in front of it all: parallax around
  // every thin edge.
  s.camera = [](int frame) {
    const float side = 0.5f * std::sin(static_cast<float>(frame) * 6.2831853f / 96.0f);
    CameraPose p;
    p.eye = {side, 1.3f, 0.3f};
    p.target = {side * 0.5f, 0.8f, -4.0f};
    return p;
  };
  s.isCut = [](int) { return false; };
  return s;
}

}  // namespace tsao::harness
