// Where a run's frames come from. Every run reads its G-buffers from one frame source (a
// built-in or lab scene, a glTF scene with a shot, or an engine capture folder) and puts each
// frame through the same steps: the configurations, the metrics, the outputs (run.h).
//
// A source that holds a scene knows where every surface point goes and where the moving
// objects are, and can ray-trace the ground truth; a capture has only what an engine wrote
// (depth, motion, optionally normals and a moving mask), so the metrics that need the scene
// are left out and the report says why (`unavailableMetrics`).
#ifndef TSAO_HARNESS_FRAME_SOURCE_H
#define TSAO_HARNESS_FRAME_SOURCE_H

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <glm/vec2.hpp>
#include <nlohmann/json.hpp>

#include "harness/scene/gbuffer.h"
#include "harness/scene/scene.h"
#include "tsao/tsao.h"

namespace tsao::harness {

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // A short name for reports and progress: "hall", "sponza.glb", "capture cap/".
  virtual std::string name() const = 0;
  // What the source is and what it chose (kind, file, shot, camera, props, notes): report.json's
  // `source` object (docs/REPORT.md).
  virtual nlohmann::json description() const = 0;

  // Frames a run takes when --frames is not given (the shot's or the capture's count).
  virtual int defaultFrameCount() const = 0;
  // The most frames the source has; 0 when it renders any number (scenes).
  virtual int maxFrameCount() const { return 0; }
  // The frame size when the source fixes it (a capture); empty when any size renders.
  virtual std::optional<glm::ivec2> fixedSize() const { return std::nullopt; }
  // The effect radius the source asks for (a shot's "radius"), applied before --set.
  virtual std::optional<float> effectRadius() const { return std::nullopt; }

  // Fills `out` with frame `index` (0-based; frames are read in order) at width x height, with
  // the guard band setGuardBand() asked for. Fails with a message naming the frame and the problem.
  virtual Status frame(int index, int width, int height, GBuffer& out) = 0;
  // Every frame() after this also fills GBuffer::band with `band` pixels of guard band on every
  // side (0: none). A scene renders any band; a capture has the band it was written with, and
  // refuses a wider one.
  virtual Status setGuardBand(int band) = 0;
  // Every frame() after this also fills GBuffer::secondDepth (and the band's) with the second
  // depth layer: the nearest surface at least `separation` scene units behind the visible one
  // (0: none). Scenes render it; a capture gives the one it holds, and refuses where it holds
  // none (a run asks only where hasSecondLayer()).
  virtual Status setSecondLayer(float separation) = 0;
  // What a capture was written with, which is all it can give: its guard band (nullopt: a scene,
  // which renders any), and whether it holds a second layer. A run asks for no more than these
  // where a level's defaults, not the command line, asked for a band or a layer.
  virtual std::optional<int> fixedGuardBand() const { return std::nullopt; }
  virtual bool hasSecondLayer() const { return true; }

  // True when G-buffers carry exact scene motion (world positions, object ids, the movers'
  // transforms and bounds) and traceGroundTruth works.
  virtual bool hasScene() const = 0;
  // The scene itself (meshes, movers, camera path) when there is one, for renderers of their
  // own (tsao view); null for captures.
  virtual const Scene* scene() const { return nullptr; }
  // The ray-traced ground truth of the latest frame (see GBufferSource::traceGroundTruth).
  virtual Status traceGroundTruth(const GBuffer& gb, const TruthOptions& options, TruthImages& out);

  // The metrics this source cannot feed, each with the reason (empty for scenes).
  virtual std::map<std::string, std::string> unavailableMetrics() const { return {}; }
};

// What the command line names as a run's input: exactly one of a built-in scene name, a glTF
// file (with an optional shot file), or a capture folder.
struct SourceSpec {
  std::string builtin = "hall";
  std::filesystem::path sceneFile;                    // .gltf or .glb
  std::filesystem::path shotFile;                     // optional, with sceneFile or a built-in scene: see INPUTS.md
  std::filesystem::path captureDir;                   // a capture folder (INPUTS.md)
  DepthConvention depth = DepthConvention::Standard;  // scenes only: the G-buffer's depth
};

// Opens the source; the error names the input (file, folder or scene name) and the problem.
Status openFrameSource(const SourceSpec& spec, std::unique_ptr<FrameSource>& out);

// The frame size and count every run and capture accepts: [16, 8192] pixels a side, [1, 100000]
// frames.
Status checkFrameRange(int width, int height, int frames);

}  // namespace tsao::harness

#endif
