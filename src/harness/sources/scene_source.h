// Frames rendered from a scene (a built-in or lab scene, or a glTF file) by Embree primary rays:
// exact depth, normals, motion and moving mask, and the ray-traced ground truth.
#ifndef TSAO_HARNESS_SCENE_SOURCE_H
#define TSAO_HARNESS_SCENE_SOURCE_H

#include <memory>

#include "harness/formats/gltf_document.h"
#include "harness/scene/scene.h"
#include "harness/sources/frame_source.h"

namespace tsao::harness {

class SceneSource : public FrameSource {
 public:
  // `description`: report.json's `source`; `document`: kept alive for the scene's functions.
  SceneSource(const Scene& scene, DepthConvention depth, nlohmann::json description, int defaultFrames,
              std::optional<float> radius, std::shared_ptr<const GltfDocument> document = nullptr);

  std::string name() const override { return scene_.name; }
  nlohmann::json description() const override { return description_; }
  int defaultFrameCount() const override { return defaultFrames_; }
  std::optional<float> effectRadius() const override { return radius_; }
  // Renders the frame; fails when nothing is in view or the camera is inside geometry.
  Status frame(int index, int width, int height, GBuffer& out) override;
  Status setGuardBand(int band) override {
    band_ = band;
    return {};
  }
  Status setSecondLayer(float separation) override {
    layerSeparation_ = separation;
    return {};
  }
  bool hasScene() const override { return true; }
  const Scene* scene() const override { return &scene_; }
  Status traceGroundTruth(const GBuffer& gb, const TruthOptions& options, TruthImages& out) override;
  // Whether Embree started for this scene (GBufferSource::status): openSceneSource checks it.
  const Status& rayTracing() const { return source_.status(); }

 private:
  std::shared_ptr<const GltfDocument> document_;
  Scene scene_;
  GBufferSource source_;
  nlohmann::json description_;
  int defaultFrames_;
  std::optional<float> radius_;
  float size_;                    // the bounds' diagonal (metres)
  int band_ = 0;                  // setGuardBand
  float layerSeparation_ = 0.0f;  // setSecondLayer
};

// A built-in scene by name, or a glTF file, each with an optional shot (frame_source.h).
Status openSceneSource(const SourceSpec& spec, std::unique_ptr<FrameSource>& out);

}  // namespace tsao::harness

#endif
