// The CPU reference backend: the whole tsao pipeline on images in memory, running the same
// per-pixel math as the Vulkan backend (shaders/shared/). Parallel over rows with TBB.
//
//   tsao::CpuEffect effect;
//   for each frame:
//     tsao::CpuFrameInputs in;  in.camera = ...; in.depth = {ptr, w, h}; in.motion = {...};
//     if (auto st = effect.render(settings, in); !st) { report st.message(); }
//     use effect.result().ao
//
// The effect owns its history; it resets on the first frame, on a size change and when
// camera.resetHistory is set.
#ifndef TSAO_CPU_H
#define TSAO_CPU_H

#include <cstdint>
#include <memory>
#include <vector>

#include "tsao/tsao.h"

namespace tsao {

// A read-only view of a caller's image: `width * height` texels, row by row, `stride` texels
// from one row to the next (0 means `width`). The caller keeps the memory alive during render().
template <class T>
struct ImageView {
  const T* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;

  bool empty() const { return data == nullptr; }
  const T& at(int x, int y) const {
    return data[static_cast<std::size_t>(y) * static_cast<std::size_t>(stride ? stride : width) +
                static_cast<std::size_t>(x)];
  }
};

struct CpuFrameInputs {
  FrameCamera camera;
  ImageView<float> depth;              // required: hardware depth in [0, 1]
  ImageView<glm::vec2> motion;         // required: UV-unit motion, uv_prev = uv + mv
  ImageView<std::uint8_t> movingMask;  // optional: non-zero on moving objects; without it the
                                       // moving bit comes from motion that the camera does not explain
  ImageView<glm::vec3> normals;        // optional: unit view-space normals; without them, from depth
  // Optional: the second depth layer, hardware depth as `depth` is: at each pixel the surface
  // behind the visible one (the nearest one at least a separation behind it, or the back faces'
  // depth; docs/ALGORITHM.md, "8. Second depth layer"), the far value where there is none. It
  // must lie at or behind `depth`. Used by the settings layerTaps and layerThickness.
  ImageView<float> secondDepth;
  // The guard band (tsao.h, OutputRect): the output as a rectangle of the inputs above, which
  // then all share the larger size; camera.projection and prevProjection are the inputs'. All
  // zero (the default): the whole input.
  OutputRect output;
};

// A single-channel float image the effect owns.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<float> pixels;

  void resize(int w, int h) {
    width = w;
    height = h;
    pixels.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0.0f);
  }
  float& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x]; }
  float at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x]; }
};

// An image of unit vectors the effect owns (the bent normals).
struct NormalImage {
  int width = 0;
  int height = 0;
  std::vector<glm::vec3> pixels;

  void resize(int w, int h) {
    width = w;
    height = h;
    pixels.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), glm::vec3(0.0f, 0.0f, 1.0f));
  }
  const glm::vec3& at(int x, int y) const {
    return pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x];
  }
};

// Everything one frame produced. Debug views are in [0, 1] unless stated. The output has the
// output rect's size (the inputs' without a guard band); the debug views have the size the
// pipeline ran at: at resolution = half, ceil(w / 2) x ceil(h / 2) of the output's w x h.
struct CpuFrameResult {
  Image ao;                  // the output: visibility, 1 = unoccluded
  NormalImage bentNormals;   // with Settings::bentNormals: the unit bent normal in view space,
                             // the output's size ((0, 0, 1) on background); else empty (0 x 0)
  Image rawAo;               // this frame's AO before temporal accumulation and blur
  Image depthSimilarity;     // disocclusion term
  Image velocitySimilarity;  // velocity term
  Image samplesSimilarity;   // dangerous-samples term (after smoothing)
  Image similarity;          // combined history weight
  Image moving;              // 1 where the moving bit is set
  Image movingTaps;          // taps that read a moving texel (count)
  Image mipLevel;            // mean mip level of the taps
  Image historyFrames;       // frames the new history holds (1: this frame alone), which set the
                             // blur's strength and the history fix's reach; not in [0, 1]
  double tapsPerPixel = 0;   // depth taps taken, per pixel of the frame
  bool historyUsed = false;  // false on a reset
  PassTimes times;           // wall time of each pass of this frame
};

class CpuEffect {
 public:
  CpuEffect();
  ~CpuEffect();
  CpuEffect(const CpuEffect&) = delete;
  CpuEffect& operator=(const CpuEffect&) = delete;

  // Runs one frame. On failure nothing changes (history and the last result stay as they were).
  Status render(const Settings& settings, const CpuFrameInputs& inputs);
  const CpuFrameResult& result() const;
  // Forgets the history: the next frame starts over.
  void resetHistory();
  // Bytes the effect's images hold now (history, intermediates, the debug images of the
  // result); docs/log/PERFORMANCE.md has the 1080p figure.
  std::uint64_t memoryBytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The converged screen-space reference: the same estimator with `taps` taps (golden-angle
// spiral, evenly covering the disk in angle and radius), no per-pixel or per-frame rotation, no
// dither, no history, no blur. What the effect's estimator converges to. taps: [16, 4096].
// `linear`, when given, also gets the value before SAO's clamp at 0 (`1 - obscurance`, which
// is linear in the intensity: the reference at intensity I is max(0, 1 - I * (1 - linear))
// for linear computed at intensity 1); for GTAO the unclamped value the history accumulates.
Status convergedReference(const Settings& settings, const CpuFrameInputs& inputs, int taps, Image& out,
                          Image* linear = nullptr);

}  // namespace tsao

#endif
