// Runs tsao's Vulkan backend on harness G-buffers: uploads the inputs, records one frame,
// submits, waits and reads back what the CPU backend's result holds, for parity tests and
// `tsao run --backend vulkan`.
#ifndef TSAO_HARNESS_VULKAN_EFFECT_H
#define TSAO_HARNESS_VULKAN_EFFECT_H

#include <memory>

#include "harness/scene/gbuffer.h"
#include "harness/vulkan/vulkan_device.h"
#include "tsao/cpu.h"
#include "tsao/vulkan.h"

namespace tsao::harness {

// The output has the output rect's size (the frame's without a guard band); the debug images the
// pipeline's (half at half resolution).
struct VulkanFrameResult {
  Image ao;                 // the output
  Image rawAo;              // clamped single-frame AO
  Image accumulationInput;  // what the temporal pass accumulates
  Image movingTaps;
  Image mipLevel;
  Image depthSimilarity, velocitySimilarity, samplesSimilarity, similarity;
  Image csz;                // stored CSZ, level 0 (signed: moving bit)
  Image historyFrames;      // frames the new history holds (temporal on; else empty)
  NormalImage bentNormals;  // with Settings::bentNormals (a context created for them): decoded, the frame's size
  bool haveTimes = false;   // GPU times of an earlier frame were ready
  vk::GpuFrameTimes times;
};

class VulkanEffect {
 public:
  // fold: prepare the context for each frame's settings (vk::Context::prepare) and its quality
  // levels at creation; false runs the generic pipelines (for tests and the bench's comparison).
  // bentNormals: create the context with the bent normal's images (vk::ContextCreateInfo), so
  // that settings with bentNormals on can run.
  // secondLayer: create the context with the second depth layer's images, so that frames can
  // hand it over (render's withLayer).
  static Status create(VulkanDevice& device, std::unique_ptr<VulkanEffect>& out, bool fusedBlur = false,
                       bool fold = true, bool bentNormals = false, bool secondLayer = false);
  ~VulkanEffect();

  // debugImages: also ask for (and read back) the raw AO, the similarity terms and CSZ; without
  // them only the output is read back, and the frame costs what an engine's would.
  // band: the guard band to hand the effect (GBuffer::inputs; -1: as rendered).
  Status render(const Settings& settings, const GBuffer& gb, bool withNormals, bool withMask, VulkanFrameResult& out,
                bool debugImages = true, int band = -1, bool withLayer = false);
  vk::Context& context();

 private:
  VulkanEffect(VulkanDevice& device) : device_(device) {}
  Status ensureSize(std::uint32_t w, std::uint32_t h, Resolution resolution, const OutputRect& rect);
  // The raw AO, the terms and CSZ (the pipeline's size) after a frame.
  Status readDebugImages(VulkanFrameResult& out, bool temporal);
  VulkanDevice& device_;
  vk::Context* ctx_ = nullptr;
  DeviceImage depth_, motion_, mask_, normals_, output_, terms_, bent_, second_;
  std::uint32_t w_ = 0, h_ = 0;
  Resolution resolution_ = Resolution::Full;
  OutputRect rect_;
  FrameExtents extents_;
  bool fold_ = true;
};

}  // namespace tsao::harness

#endif
