// Derives the per-frame constants (shaders/shared/constants.h) from the settings and the
// camera, once on the CPU, so the per-pixel code on both backends stays small.
#ifndef TSAO_CORE_FRAME_CONSTANTS_H
#define TSAO_CORE_FRAME_CONSTANTS_H

#include <cstdint>

#include "shared/constants.h"
#include "tsao/tsao.h"

namespace tsao {

using shader::TsaoConstants;

struct FrameShape {
  int width = 0;
  int height = 0;
  bool normalsGiven = false;
  bool maskGiven = false;
  bool historyValid = false;  // history exists, matches the size, and no reset this frame
  // At half resolution: the caller's frame size (width and height above are the half frame's).
  int fullWidth = 0;
  int fullHeight = 0;
  // The guard band (TsaoConstants.band, inputBand, motionScale; FrameLayout below).
  glm::ivec4 band{0};
  glm::ivec4 inputBand{0};
  glm::vec4 motionScale{1.0f};
  bool layerGiven = false;  // a second depth layer (TSAO_OPT_LAYER_INPUT)
};

// Where the pipeline's frame lies in the caller's inputs (tsao.h, OutputRect), at the
// resolution the effect runs at. Both backends derive it the same way from the inputs' size, the
// output rect and the resolution.
struct FrameLayout {
  int inputWidth = 0;  // the caller's inputs
  int inputHeight = 0;
  OutputRect rect;  // resolved: the output, in the inputs
  bool half = false;
  int width = 0;  // the pipeline's frame: the rect, or at half resolution ceil(rect / 2)
  int height = 0;
  glm::ivec4 band{0};  // the CSZ chain beyond the frame: left, top, right, bottom (frame pixels)
  int chainWidth() const { return width + band.x + band.z; }
  int chainHeight() const { return height + band.y + band.w; }
  bool banded() const { return band != glm::ivec4(0); }
  // The shape's size, band and full size fields; the other fields are left as they are.
  void fill(FrameShape& shape) const;
  // The camera the pipeline runs with: the output rect's (outputProjection), and at half
  // resolution its half frame's (halfResolutionCamera).
  FrameCamera pipelineCamera(const FrameCamera& inputs) const;
};
Status frameLayout(int inputWidth, int inputHeight, const OutputRect& rect, Resolution resolution, FrameLayout& out);

// The half-resolution frame of a full-resolution side: ceil(full / 2).
inline int halfExtent(int full) { return (full + 1) / 2; }

// The camera the half-resolution frame runs with (shaders/shared/resolution.h): both
// projections scaled so that half texel i's centre is the full frame's point between pixels 2i
// and 2i + 1, which for an odd side differs from scaling by 2.
FrameCamera halfResolutionCamera(const FrameCamera& camera, int fullWidth, int fullHeight);

// Fills `out`; fails on invalid settings or matrices.
Status deriveConstants(const Settings& settings, const FrameCamera& camera, const FrameShape& shape,
                       TsaoConstants& out);

// The values of TsaoConstants that choose code (shaders/shared/constants.h, tsao_options and
// the others): what the Vulkan backend compiles into a pipeline as specialization constants.
// The same for every frame of the same settings, whatever the camera, the size, a reset or
// the optional inputs.
struct FoldedCode {
  std::int32_t options = 0;  // options.x without TSAO_OPT_PER_FRAME
  std::int32_t taps = 0;
  std::int32_t sequence = 0;
  std::int32_t gtaoSlices = 0;
  std::int32_t gtaoSteps = 0;
  std::int32_t clampRadius = 0;
  bool operator==(const FoldedCode&) const = default;
};
FoldedCode foldedCode(const TsaoConstants& k);
// The folded code of the frames `settings` give; fails on invalid settings.
Status foldedCodeFor(const Settings& settings, FoldedCode& out);

// Size of depth mip level `level` for a full-resolution size.
inline int mipExtent(int full, int level) { return std::max(1, full >> level); }

// The Vulkan backend's CSZ atlas for a frame size: fills origins[0..TSAO_MAX_MIP_LEVELS) and
// returns the atlas size.
glm::ivec2 atlasLayout(int width, int height, glm::ivec2* origins);

}  // namespace tsao

#endif
