// The soak test shared by the CPU and Vulkan backends: many frames of a still camera on a static
// scene (the mean AO must not drift) and of the moving hall (no NaN ever), with the process's
// resident memory sampled to show it stays bounded.
#ifndef TSAO_TESTS_SOAK_H
#define TSAO_TESTS_SOAK_H

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <fstream>
#include <functional>

#include "harness/scene/gbuffer.h"
#include "harness/sources/frame_source.h"
#include "sanitizer.h"
#include "tsao/cpu.h"

namespace tsao::test {

// Resident set size of this process, in MiB (/proc/self/statm).
inline double residentMiB() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0;
  long resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

inline bool allFinite(const Image& im) {
  for (float v : im.pixels) {
    if (!std::isfinite(v)) {
      return false;
    }
  }
  return true;
}

inline double meanOf(const Image& im) {
  double s = 0.0;
  for (float v : im.pixels) {
    s += v;
  }
  return s / static_cast<double>(im.pixels.size());
}

// Renders one frame on the backend under test and returns its output AO.
using RenderFrame = std::function<Status(const harness::GBuffer&, Image&)>;

// Tolerances, and why: with a still camera the history converges in about 30 frames (history
// weight 0.9) and the Halton rotation repeats every 8 frames, so after frame 64 the mean AO of
// an 8-frame window is a fixed point; anything beyond float rounding (1e-4 over the whole
// image) would be a drift of the accumulation. Memory: the effect allocates per size, once;
// from frame 100 of each part to its end, 8 MiB of growth would be a leak of at least 4 KiB a
// frame (lavapipe's per-dispatch shader variants, docs/VULKAN.md, were 450 KiB a frame).
// Under AddressSanitizer freed memory sits in its quarantine, so resident memory says nothing
// there; LeakSanitizer checks for leaks at exit instead.
inline void expectBoundedMemory(double before, const char* part) {
  if (!TSAO_TEST_ASAN) {
    EXPECT_LT(residentMiB() - before, 8.0) << part << ": resident memory after frame 100 " << before << " MiB";
  }
}

inline void soak(const RenderFrame& render, int stillFrames, int movingFrames) {
  const int w = 64;
  const int h = 36;
  std::unique_ptr<harness::FrameSource> corner;
  harness::SourceSpec spec;
  spec.builtin = "corner";  // fixed camera, no moving objects
  ASSERT_TRUE(harness::openFrameSource(spec, corner));
  harness::GBuffer still;
  ASSERT_TRUE(corner->frame(0, w, h, still));
  Image ao;
  // Mean AO of each 64-frame window: long enough that the sample sequence's frame-to-frame
  // noise averages out (IGN does not repeat every 8 frames as the article's Halton does).
  std::vector<double> windowMeans;
  double window = 0.0;
  double memoryAfterWarmUp = 0.0;
  for (int f = 0; f < stillFrames; ++f) {
    still.camera.frameIndex = static_cast<std::uint64_t>(f);
    still.camera.resetHistory = f == 0;
    ASSERT_TRUE(render(still, ao)) << "frame " << f;
    ASSERT_TRUE(allFinite(ao)) << "still frame " << f;
    window += meanOf(ao) / 64.0;
    if (f % 64 == 63) {
      windowMeans.push_back(window);
      window = 0.0;
    }
    if (f == 100) {
      memoryAfterWarmUp = residentMiB();
    }
  }
  const double settled = windowMeans[1];  // frames 64-127
  double drift = 0.0;
  for (std::size_t i = 1; i < windowMeans.size(); ++i) {
    drift = std::max(drift, std::abs(windowMeans[i] - settled));
  }
  EXPECT_LT(drift, 1e-4) << "mean AO of frames 64-127: " << settled;
  expectBoundedMemory(memoryAfterWarmUp, "still camera");
  EXPECT_LT(settled, 0.99);  // there is occlusion to keep (the corner and the box)

  spec.builtin = "hall";  // a moving camera, cuts, moving objects
  std::unique_ptr<harness::FrameSource> hall;
  ASSERT_TRUE(harness::openFrameSource(spec, hall));
  harness::GBuffer gb;
  for (int f = 0; f < movingFrames; ++f) {
    ASSERT_TRUE(hall->frame(f, w, h, gb));
    ASSERT_TRUE(render(gb, ao)) << "frame " << f;
    ASSERT_TRUE(allFinite(ao)) << "hall frame " << f;
    if (f == 100) {
      memoryAfterWarmUp = residentMiB();
    }
  }
  expectBoundedMemory(memoryAfterWarmUp, "hall");
}

}  // namespace tsao::test

#endif
