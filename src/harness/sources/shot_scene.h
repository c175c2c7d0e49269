// Films a scene for a run: the camera path and its cuts, the frame rate, the clip planes and
// the props, from a shot file or, without one, by the default rules (docs/INPUTS.md): the file's
// own camera when it has one, else a slow pan at eye height inside the scene or an orbit around
// it, and one ball rolling on the ground in view.
#ifndef TSAO_HARNESS_SHOT_SCENE_H
#define TSAO_HARNESS_SHOT_SCENE_H

#include <memory>

#include <nlohmann/json.hpp>

#include "harness/formats/gltf_document.h"
#include "harness/formats/shot.h"
#include "harness/scene/scene.h"

namespace tsao::harness {

// `shot` null: the defaults. `doc`: the glTF document the scene came from (null for a built-in
// scene, which keeps its own camera and movers unless the shot replaces the camera). `scale`:
// the document's units to metres. `chosen` receives what was picked, for the report.
Status filmScene(const Shot* shot, const std::shared_ptr<const GltfDocument>& doc, float scale, Scene& scene,
                 nlohmann::json& chosen);

// A camera pose is inside geometry when nearly every ray from it sees the back of a surface
// close by (INPUTS.md); the message names the pose. `probe` sees the scene as of `frame`.
class GBufferSource;
Status checkCameraOutsideGeometry(const GBufferSource& probe, const CameraPose& pose, int frame, float sceneSize);

}  // namespace tsao::harness

#endif
