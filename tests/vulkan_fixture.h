// The Vulkan tests' fixture: a validated device on lavapipe (or any device), the CPU and
// Vulkan effects on the same frames, and the differences between their images.
#ifndef TSAO_TESTS_VULKAN_FIXTURE_H
#define TSAO_TESTS_VULKAN_FIXTURE_H

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "harness/run/configurations.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/lab_scenes.h"
#include "harness/scene/scene.h"
#include "harness/vulkan/vulkan_device.h"
#include "harness/vulkan/vulkan_effect.h"
#include "soak.h"
#include "tsao/cpu.h"

namespace tsao::test {

using harness::VulkanFrameResult;

constexpr int kW = 160;
constexpr int kH = 90;

class Vulkan : public ::testing::Test {
 protected:
  void SetUp() override {
    harness::VulkanDeviceOptions o;
    o.validation = true;
    Status st = harness::VulkanDevice::create(o, device);
    ASSERT_TRUE(st.ok()) << st.message();
    st = harness::VulkanEffect::create(*device, effect);
    ASSERT_TRUE(st.ok()) << st.message();
  }
  void TearDown() override {
    effect.reset();
    if (device) {
      for (const std::string& m : device->validationMessages()) {
        ADD_FAILURE() << "validation: " << m;
      }
    }
  }
  // Frames [0, frames) of `source` through a fresh CPU effect and a fresh Vulkan context (with
  // the fused blur or not), both with `s`; `check(f, gpu, cpu)` after each frame.
  void renderBoth(harness::GBufferSource& source, const Settings& s, int frames,
                  const std::function<void(int, const VulkanFrameResult&, const CpuFrameResult&)>& check,
                  bool fusedBlur = false) {
    CpuEffect cpu;
    std::unique_ptr<harness::VulkanEffect> fresh;
    ASSERT_TRUE(harness::VulkanEffect::create(*device, fresh, fusedBlur).ok());
    harness::GBuffer gb;
    VulkanFrameResult gpu;
    for (int f = 0; f < frames; ++f) {
      source.render(f, kW, kH, gb);
      ASSERT_TRUE(cpu.render(s, gb.inputs(false)).ok());
      ASSERT_TRUE(fresh->render(s, gb, false, true, gpu).ok());
      check(f, gpu, cpu.result());
    }
  }
  // A context's create info on the test device (what an engine fills from its own objects).
  vk::ContextCreateInfo contextInfo() const {
    vk::ContextCreateInfo info;
    info.instance = device->instance();
    info.physicalDevice = device->physicalDevice();
    info.device = device->device();
    info.queueFamilyIndex = device->queueFamily();
    return info;
  }
  std::unique_ptr<harness::VulkanDevice> device;
  std::unique_ptr<harness::VulkanEffect> effect;
};

// Differences between two images: mean absolute, the q-quantile of absolute, and the maximum.
struct Diff {
  double mean = 0;
  double quantile = 0;
  double max = 0;
};

inline Diff diff(const Image& a, const Image& b, double q = 0.995) {
  std::vector<double> d(a.pixels.size());
  Diff r;
  for (std::size_t i = 0; i < d.size(); ++i) {
    d[i] = std::abs(static_cast<double>(a.pixels[i]) - b.pixels[i]);
    r.mean += d[i] / static_cast<double>(d.size());
  }
  std::sort(d.begin(), d.end());
  r.quantile = d[static_cast<std::size_t>(q * static_cast<double>(d.size() - 1))];
  r.max = d.back();
  return r;
}

// The parity tolerances of the band-less tests (test_vulkan.cpp) for one frame of `s`: GTAO's
// raw AO 2e-3, SAO's 1e-3; the bitmask's sectors (a sample on a sector boundary can fall either
// side: mean and quantile, and at most two sectors' weight, 2 pi/64); the output 5e-3; the
// history weight 5e-3, or with the accumulating filter's step-like clamp its mean and 99%.
inline void expectParity(const Settings& s, const VulkanFrameResult& gpu, const CpuFrameResult& cpu,
                         const std::string& what) {
  const Diff raw = diff(gpu.rawAo, cpu.rawAo);
  if (s.estimator == Estimator::Bitmask) {
    EXPECT_LT(raw.mean, 2e-4) << what;
    EXPECT_LT(raw.quantile, 1e-3) << what;
    EXPECT_LT(raw.max, 0.1) << what;
    EXPECT_LT(diff(gpu.ao, cpu.ao).quantile, 5e-3) << what;
  } else {
    EXPECT_LT(raw.max, s.estimator == Estimator::Gtao ? 2e-3 : 1e-3) << what;
    EXPECT_LT(diff(gpu.ao, cpu.ao).max, 5e-3) << what;
  }
  const Diff weight = diff(gpu.similarity, cpu.similarity, 0.99);
  if (s.temporalFilter == TemporalFilter::Accumulate) {
    EXPECT_LT(weight.quantile, 5e-3) << what;
    EXPECT_LT(weight.mean, 1e-3) << what;
  } else {
    EXPECT_LT(weight.max, 5e-3) << what;
  }
}

}  // namespace tsao::test

#endif  // TSAO_TESTS_VULKAN_FIXTURE_H
