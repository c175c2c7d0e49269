// The harness's G-buffer source: Embree primary rays through pixel centres give what an engine
// would hand tsao (hardware depth, view-space normals, exact motion vectors, a moving mask).
#ifndef TSAO_HARNESS_GBUFFER_H
#define TSAO_HARNESS_GBUFFER_H

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "harness/scene.h"
#include "tsao/cpu.h"

namespace tsao::harness {

enum class DepthConvention { Standard, Reversed, ReversedInfinite };

// Parses "standard", "reversed", "reversed-infinite".
bool parseDepthConvention(std::string_view text, DepthConvention& out);
std::string depthConventionName(DepthConvention c);

// A Vulkan-style projection (NDC z in [0, 1], y flipped so NDC y = -1 is the first row).
glm::mat4 makeProjection(float fovYDegrees, float aspect, float nearPlane, float farPlane, DepthConvention c);

struct GBuffer {
  int width = 0;
  int height = 0;
  FrameCamera camera;               // matrices of this frame and the previous one
  std::vector<float> depth;         // hardware depth
  std::vector<glm::vec2> motion;    // uv_prev - uv
  std::vector<std::uint8_t> moving; // 1 on moving objects
  std::vector<glm::vec3> normals;   // view space, facing the camera
  std::vector<float> viewDepth;     // camera distance (metres); 0 for background

  // Views for CpuEffect; normals only when `withNormals`.
  CpuFrameInputs inputs(bool withNormals, bool withMask = true) const;
};

class GBufferSource {
 public:
  GBufferSource(const Scene& scene, DepthConvention convention);
  ~GBufferSource();
  GBufferSource(const GBufferSource&) = delete;
  GBufferSource& operator=(const GBufferSource&) = delete;

  // Renders frame `frame` (its previous frame is frame - 1, except at frame 0 and cuts, where
  // the previous camera is this one and resetHistory is set).
  void render(int frame, int width, int height, GBuffer& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tsao::harness

#endif
