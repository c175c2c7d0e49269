// Which of the CPU backend's row loops a frame runs. The temporal pass has a row loop with the
// defaults' option bits compiled in (the one g++ vectorizes) beside the generic one; both run the
// shared code, and the Vulkan parity tests compare each against the GPU (the folded one under
// the default settings, the generic one under the others).
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "core/frame_constants.h"
#include "cpu/stages.h"

namespace {

using namespace tsao;

TsaoConstants constantsWith(const Settings& s, bool historyValid) {
  FrameCamera cam;
  cam.projection = cam.prevProjection = glm::perspective(1.0f, 16.0f / 9.0f, 0.1f, 100.0f);
  FrameShape shape{64, 36, false, false, historyValid};
  TsaoConstants k{};
  const Status st = deriveConstants(s, cam, shape, k);
  EXPECT_TRUE(st.ok()) << st.message();
  return k;
}

// kDefaultTemporalOptions is written out by hand: if a default changes, this says so (the frame
// would still be right, on the generic row, but slow under g++).
TEST(CpuTemporalRow, TheFoldedRowServesTheDefaultsWithEitherFilterAndHistoryFetch) {
  Settings s;
  EXPECT_TRUE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
  s.temporalFilter = TemporalFilter::Accumulate;
  EXPECT_TRUE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
  s.cubicHistory = true;
  EXPECT_TRUE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
  for (Quality q : {Quality::Low, Quality::Medium, Quality::High, Quality::Ultra}) {
    EXPECT_TRUE(cpu::temporalOptionsFold(constantsWith(qualitySettings(q), true).options.x)) << static_cast<int>(q);
  }
}

TEST(CpuTemporalRow, AnyOtherTemporalBitTakesTheGenericRow) {
  EXPECT_FALSE(cpu::temporalOptionsFold(constantsWith(Settings{}, false).options.x));  // a reset
  Settings s;
  s.historyConfidence = !s.historyConfidence;
  EXPECT_FALSE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
  s = Settings{};
  s.depthRatio = s.depthRatio == DepthRatio::Printed ? DepthRatio::Symmetric : DepthRatio::Printed;
  EXPECT_FALSE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
  s = Settings{};
  s.combine = s.combine == SimilarityCombine::Printed ? SimilarityCombine::Normalized : SimilarityCombine::Printed;
  EXPECT_FALSE(cpu::temporalOptionsFold(constantsWith(s, true).options.x));
}

}  // namespace
