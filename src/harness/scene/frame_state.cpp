// The frame's camera and views, apart from the ray tracer: view and projection matrices, the
// frame state of a scene at a frame, and GBuffer::inputs (the effect's views of a G-buffer, with
// or without its guard band).
#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "harness/scene/gbuffer.h"

namespace tsao::harness {

glm::vec3 viewDirection(glm::vec2 ndc, const glm::mat4& proj) {
  return {(ndc.x + proj[2][0]) / proj[0][0], (ndc.y + proj[2][1]) / proj[1][1], -1.0f};
}

glm::mat4 viewMatrix(const CameraPose& pose) {
  const glm::vec3 forward = glm::normalize(pose.target - pose.eye);
  glm::vec3 up = glm::length(pose.up) > 0.0f ? glm::normalize(pose.up) : glm::vec3(0.0f, 1.0f, 0.0f);
  if (std::abs(glm::dot(forward, up)) > 0.999f) {
    up = std::abs(forward.z) < 0.9f ? glm::vec3(0.0f, 0.0f, 1.0f) : glm::vec3(1.0f, 0.0f, 0.0f);
  }
  return glm::lookAt(pose.eye, pose.target, up);
}

bool parseDepthConvention(std::string_view text, DepthConvention& out) {
  if (text == "standard") {
    out = DepthConvention::Standard;
  } else if (text == "reversed") {
    out = DepthConvention::Reversed;
  } else if (text == "reversed-infinite") {
    out = DepthConvention::ReversedInfinite;
  } else {
    return false;
  }
  return true;
}

std::string depthConventionName(DepthConvention c) {
  switch (c) {
    case DepthConvention::Standard:
      return "standard";
    case DepthConvention::Reversed:
      return "reversed";
    case DepthConvention::ReversedInfinite:
      return "reversed-infinite";
  }
  return "standard";
}

glm::mat4 makeProjection(float fovYDegrees, float aspect, float n, float f, DepthConvention c) {
  const float fovy = glm::radians(fovYDegrees);
  glm::mat4 p;
  switch (c) {
    case DepthConvention::Standard:
      p = glm::perspectiveRH_ZO(fovy, aspect, n, f);
      break;
    case DepthConvention::Reversed:
      p = glm::perspectiveRH_ZO(fovy, aspect, f, n);
      break;
    case DepthConvention::ReversedInfinite: {
      const float t = 1.0f / std::tan(0.5f * fovy);
      p = glm::mat4(0.0f);
      p[0][0] = t / aspect;
      p[1][1] = t;
      p[2][3] = -1.0f;
      p[3][2] = n;
      break;
    }
  }
  p[1][1] = -p[1][1];  // Vulkan: first row at NDC y = -1
  return p;
}

CpuFrameInputs GBuffer::inputs(bool withNormals, bool withMask, int wanted, bool withLayer) const {
  CpuFrameInputs in;
  const int rendered = bandWidth();
  const int b = wanted < 0 ? rendered : std::min(wanted, rendered);
  if (b > 0) {  // the guard band's inputs (or their inner part), with the output as their inner rect
    const int skip = rendered - b;
    const int w = width + 2 * b;
    const int h = height + 2 * b;
    const std::size_t first = static_cast<std::size_t>(skip) * static_cast<std::size_t>(band.width) + skip;
    in.output = guardBandRect(width, height, b);
    // The narrower band's view is a rectangle of the rendered band's: its projection is that
    // rectangle's (the rendered band's own where nothing is cut away). The views, the frame index
    // and the reset are the frame's own (`camera`), as a caller may set them.
    const OutputRect part{skip, skip, w, h};
    in.camera = camera;
    in.camera.projection = outputProjection(band.camera.projection, part, band.width, band.height);
    in.camera.prevProjection = outputProjection(band.camera.prevProjection, part, band.width, band.height);
    in.depth = {band.depth.data() + first, w, h, band.width};
    in.motion = {band.motion.data() + first, w, h, band.width};
    if (withMask && hasMovingMask) {
      in.movingMask = {band.moving.data() + first, w, h, band.width};
    }
    if (withNormals && hasNormals) {
      in.normals = {band.normals.data() + first, w, h, band.width};
    }
    if (withLayer && !band.secondDepth.empty()) {
      in.secondDepth = {band.secondDepth.data() + first, w, h, band.width};
    }
    return in;
  }
  in.camera = camera;
  in.depth = {depth.data(), width, height, 0};
  in.motion = {motion.data(), width, height, 0};
  if (withMask && hasMovingMask) {
    in.movingMask = {moving.data(), width, height, 0};
  }
  if (withNormals && hasNormals) {
    in.normals = {normals.data(), width, height, 0};
  }
  if (withLayer && !secondDepth.empty()) {
    in.secondDepth = {secondDepth.data(), width, height, 0};
  }
  return in;
}

FrameState poseState(const Scene& sc, const CameraPose& now, const CameraPose& before, double t, double tPrev,
                     int width, int height, DepthConvention convention) {
  FrameState s;
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  s.camera.view = viewMatrix(now);
  s.camera.projection = makeProjection(now.fovYDegrees, aspect, sc.nearPlane, sc.farPlane, convention);
  s.camera.prevView = viewMatrix(before);
  s.camera.prevProjection = makeProjection(before.fovYDegrees, aspect, sc.nearPlane, sc.farPlane, convention);
  s.camera.depthRange = DepthRange::ZeroToOne;
  for (const MovingObject& mover : sc.movers) {
    s.movers.push_back(mover.transform(t));
    s.prevMovers.push_back(mover.transform(tPrev));
  }
  return s;
}

FrameState frameState(const Scene& sc, int frame, int width, int height, DepthConvention convention) {
  const bool cut = frame == 0 || sc.isCut(frame);
  const int prevFrame = cut ? frame : frame - 1;
  FrameState s = poseState(sc, sc.camera(frame), sc.camera(prevFrame), frame / sc.framesPerSecond,
                           prevFrame / sc.framesPerSecond, width, height, convention);
  s.camera.frameIndex = static_cast<std::uint64_t>(frame);
  s.camera.resetHistory = cut;
  return s;
}

}  // namespace tsao::harness
