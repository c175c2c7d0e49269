// The engine-capture format (docs/INPUTS.md): a folder with capture.json (size, frame count,
// the engine's conventions), and per frame frame_NNNN.exr (hardware depth, motion vectors,
// optionally normals and a moving mask) and frame_NNNN.json (view and projection matrices,
// depth range, frame index, cut, jitter). Everything here converts the engine's conventions to
// tsao's (tsao.h) and checks every value, naming the file, the channel or key, and the pixel.
#ifndef TSAO_HARNESS_CAPTURE_FORMAT_H
#define TSAO_HARNESS_CAPTURE_FORMAT_H

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>

#include "harness/io/exr_io.h"
#include "harness/scene/gbuffer.h"

namespace tsao::harness {

// How the engine wrote its images and matrices; the defaults are tsao's own conventions.
struct CaptureConventions {
  enum class MotionUnits { Uv, Pixels, Ndc };
  MotionUnits motionUnits = MotionUnits::Uv;
  bool motionToPrevious = true;  // mv = uv_prev - uv (tsao); false: mv = uv - uv_prev
  bool motionYDown = true;       // +y goes down the image (tsao); false: up
  bool motionHasJitter = true;   // false: the engine's vectors leave out the jitter difference
  bool ndcYDown = true;          // the projection maps the top row to NDC y = -1 (Vulkan); false: +1
  bool rowMajor = false;         // matrices listed row by row (false: column by column, glm/GLSL)
  bool worldNormals = false;     // normals in world space (false: view space)
  // EXR channel names.
  std::string depth = "Z";
  std::string motionX = "motion.x";
  std::string motionY = "motion.y";
  std::string normalX = "normal.x";
  std::string normalY = "normal.y";
  std::string normalZ = "normal.z";
  std::string moving = "moving";
  std::string secondDepth = "Z2";  // the optional second depth layer (hardware depth)
};

struct CaptureManifest {
  int width = 0;  // the output's size
  int height = 0;
  int guardBand = 0;         // pixels of guard band on every side: the frames' images are
                             // (width + 2 band) x (height + 2 band), their projection the wider view's
  bool secondLayer = false;  // every frame holds the second depth layer (channel secondDepth)
  int frames = 0;
  double fps = 30.0;
  std::string source;  // free text: what wrote the capture
  CaptureConventions conventions;
};

// One frame's camera as the file gives it, before conversion.
struct CaptureCamera {
  glm::mat4 view{1.0f};
  glm::mat4 projection{1.0f};
  DepthRange depthRange = DepthRange::ZeroToOne;
  std::optional<bool> reversedZ;  // when given, checked against the projection
  std::uint64_t frameIndex = 0;
  bool cut = false;
  glm::vec2 jitterPixels{0.0f};  // how far the projection shifts the image (right, down)
};

// capture.json. A capture whose "status" is not "complete" is refused with its recorded error.
Status parseCaptureManifest(std::string_view text, const std::string& name, CaptureManifest& out);
std::string captureManifestJson(const CaptureManifest& m);

Status parseCaptureCamera(std::string_view text, const std::string& name, CaptureCamera& out);
std::string captureCameraJson(const CaptureCamera& c);

// The file names of frame `index` inside a capture folder.
std::string captureFrameStem(int index);

// A G-buffer decoded over a guard band's whole inputs (`padded`, the band's projection) as the
// run uses it: its inner rect in the fields (the output's projection, motion in its UV) and the
// whole in GBuffer::band.
void splitGuardBand(GBuffer& padded, int band, GBuffer& out);

// Turns one frame's EXR channels and camera into a G-buffer in tsao's conventions: converts
// matrices (row-major, left-handed, y-up NDC), motion (units, direction, y, jitter) and normals
// (world to view), checks every value, and derives camera distance and world position from the
// depth (the metrics' geometry). `previous`: the last frame's camera (null on the first frame
// or a cut). `name`, `cameraName`: the frame's two files, for messages.
Status decodeCaptureFrame(const CaptureManifest& manifest, const ExrImage& exr, const std::string& name,
                          const CaptureCamera& camera, const std::string& cameraName, const CaptureCamera* previous,
                          GBuffer& out);

}  // namespace tsao::harness

#endif
