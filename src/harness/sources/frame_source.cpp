#include "harness/sources/frame_source.h"

#include <fmt/format.h>

#include "harness/sources/capture_source.h"
#include "harness/sources/scene_source.h"

namespace tsao::harness {

Status openFrameSource(const SourceSpec& spec, std::unique_ptr<FrameSource>& out) {
  if (!spec.captureDir.empty()) {
    if (!spec.sceneFile.empty() || !spec.shotFile.empty()) {
      return Status::error(ErrorCode::InvalidArgument, "a capture cannot be combined with a scene file or a shot");
    }
    return openCaptureSource(spec.captureDir, out);
  }
  return openSceneSource(spec, out);
}

Status checkFrameRange(int width, int height, int frames) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("size {}x{}: width and height must be in [16, 8192]", width, height));
  }
  if (frames < 1 || frames > 100000) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("frames {}: must be in [1, 100000]", frames));
  }
  return {};
}

}  // namespace tsao::harness
