#include "harness/scene/lab_scenes.h"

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

}  // namespace tsao::harness
