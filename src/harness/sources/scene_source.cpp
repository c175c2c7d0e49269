#include "harness/sources/scene_source.h"

#include <algorithm>

#include <fmt/format.h>

#include "harness/formats/shot.h"
#include "harness/scene/thin.h"
#include "harness/sources/gltf_scene.h"
#include "harness/sources/shot_scene.h"

namespace tsao::harness {

Status FrameSource::traceGroundTruth(const GBuffer&, const TruthOptions&, TruthImages&) {
  return Status::error(ErrorCode::InvalidArgument, fmt::format("{}: this source has no scene to ray-trace", name()));
}

SceneSource::SceneSource(const Scene& scene, DepthConvention depth, nlohmann::json description, int defaultFrames,
                         std::optional<float> radius, std::shared_ptr<const GltfDocument> document)
    : document_(std::move(document)),
      scene_(scene),
      source_(scene_, depth),
      description_(std::move(description)),
      defaultFrames_(defaultFrames),
      radius_(radius) {
  const auto [lo, hi] = sceneBounds(scene_);
  size_ = std::max(glm::length(hi - lo), 1e-3f);
  description_["depth_convention"] = depthConventionName(depth);
}

Status SceneSource::frame(int index, int width, int height, GBuffer& out) {
  source_.render(index, width, height, out, band_, layerSeparation_);
  if (std::none_of(out.viewDepth.begin(), out.viewDepth.end(), [](float z) { return z > 0.0f; })) {
    const CameraPose p = scene_.camera(index);
    return Status::error(
        ErrorCode::InvalidArgument,
        fmt::format(
            "frame {}: nothing in view (camera at ({:.3g}, {:.3g}, {:.3g}) looking at ({:.3g}, {:.3g}, {:.3g}), clip "
            "planes {:.3g} to {:.3g} m)",
            index, p.eye.x, p.eye.y, p.eye.z, p.target.x, p.target.y, p.target.z, scene_.nearPlane, scene_.farPlane));
  }
  return checkCameraOutsideGeometry(source_, scene_.camera(index), index, size_);
}

Status SceneSource::traceGroundTruth(const GBuffer& gb, const TruthOptions& options, TruthImages& out) {
  source_.traceGroundTruth(gb, options, out);
  out.behindThin = behindThinOccluders(gb, thinPixels(source_, gb), options.radius);
  return {};
}

namespace {

Status builtinSource(const SourceSpec& spec, const Shot* shot, std::unique_ptr<FrameSource>& out) {
  const auto names = builtinSceneNames();
  if (std::find(names.begin(), names.end(), spec.builtin) == names.end()) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("scene '{}' is not a built-in scene (known: {}; or give a .gltf or .glb file)",
                                     spec.builtin, fmt::join(names, ", ")));
  }
  Scene scene = builtinScene(spec.builtin);
  nlohmann::json description = {{"kind", "built-in"}, {"name", spec.builtin}};
  if (shot != nullptr) {
    if (!shot->movers.empty()) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("{}: movers: a built-in scene has no nodes to move (use props)", shot->name));
    }
    if (shot->scale && *shot->scale != 1.0f) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("{}: scale: a built-in scene is already in metres", shot->name));
    }
    nlohmann::json chosen;
    if (Status st = filmScene(shot, nullptr, 1.0f, scene, chosen); !st) {
      return st;
    }
    description["shot"] = chosen;
  }
  const int frames = shot != nullptr && shot->frames ? *shot->frames : 0;
  const std::optional<float> radius = shot != nullptr ? shot->radius : std::nullopt;
  auto source = std::make_unique<SceneSource>(scene, spec.depth, description, frames, radius);
  if (const Status& st = source->rayTracing(); !st) {
    return st;
  }
  out = std::move(source);
  return {};
}

Status gltfSource(const SourceSpec& spec, const Shot* shot, std::unique_ptr<FrameSource>& out) {
  auto doc = std::make_shared<GltfDocument>();
  if (Status st = GltfDocument::load(spec.sceneFile, *doc); !st) {
    return st;
  }
  GltfSceneOptions o;
  if (shot != nullptr) {
    o.scale = shot->scale.value_or(1.0f);
    o.animate = shot->animations;
    o.fps = shot->fps.value_or(30.0);
    o.movers = shot->movers;
  }
  Scene scene;
  nlohmann::json built;
  if (Status st = buildGltfScene(doc, o, scene, built); !st) {
    return shot != nullptr && !shot->movers.empty() && st.message().rfind("movers", 0) == 0 ? st.within(shot->name)
                                                                                            : st;
  }
  scene.framesPerSecond = o.fps;
  nlohmann::json chosen;
  if (Status st = filmScene(shot, doc, o.scale, scene, chosen); !st) {
    return st.within(spec.sceneFile.string());
  }
  nlohmann::json description = {
      {"kind", "gltf"}, {"name", doc->name()}, {"file", spec.sceneFile.string()}, {"scene", built}, {"shot", chosen}};
  const int frames = shot != nullptr && shot->frames ? *shot->frames : 0;
  const std::optional<float> radius = shot != nullptr ? shot->radius : std::nullopt;
  auto source = std::make_unique<SceneSource>(scene, spec.depth, description, frames, radius, doc);
  if (const Status& st = source->rayTracing(); !st) {
    return st;
  }
  out = std::move(source);
  return {};
}

}  // namespace

Status openSceneSource(const SourceSpec& spec, std::unique_ptr<FrameSource>& out) {
  Shot shot;
  const bool haveShot = !spec.shotFile.empty();
  if (haveShot) {
    if (Status st = loadShot(spec.shotFile, shot); !st) {
      return st;
    }
  }
  return spec.sceneFile.empty() ? builtinSource(spec, haveShot ? &shot : nullptr, out)
                                : gltfSource(spec, haveShot ? &shot : nullptr, out);
}

}  // namespace tsao::harness
