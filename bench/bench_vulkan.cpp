// Times the Vulkan backend's passes with GPU timestamps (not a test). For each size it runs
// the article's configuration (6 taps, temporal, blur) and the plain SAO it replaced (11 taps,
// no temporal, SAO's radius-4 stride-2 blur), prints per-pass GPU milliseconds, taps per pixel
// and bytes per pixel per pass, and checks the ratios issue 3 asks for:
//   whole effect (6 taps) <= 1.8 x its bare 6-tap AO pass;
//   article configuration <= 0.7 x plain SAO.
// Run: build/release/tsao_bench_vulkan [--frames N] [--device I] [--size WxH ...]
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "harness/gbuffer.h"
#include "harness/scene.h"
#include "harness/vulkan_device.h"
#include "harness/vulkan_effect.h"

namespace {

using namespace tsao;

struct Row {
  PassTimes mean;
  double tapsPerPixel = 0;
  int frames = 0;
};

// Mean GPU times over `frames` frames after 3 of warm-up.
Status measure(harness::VulkanEffect& effect, const harness::GBuffer& first, const Settings& s, int frames, Row& row) {
  harness::GBuffer gb = first;
  harness::VulkanFrameResult r;
  PassTimes sum;
  double taps = 0;
  int counted = 0;
  std::uint64_t last = ~0ull;
  gb.camera.resetHistory = true;
  for (int f = 0; f < frames + 4; ++f) {
    gb.camera.frameIndex = first.camera.frameIndex + static_cast<std::uint64_t>(f) + 1000;
    if (Status st = effect.render(s, gb, false, true, r); !st) {
      return st;
    }
    gb.camera.resetHistory = false;
    if (f >= 4 && r.haveTimes && r.times.frameIndex != last) {
      last = r.times.frameIndex;
      sum += r.times.passes;
      taps = r.times.tapsPerPixel;
      ++counted;
    }
  }
  const double n = counted > 0 ? counted : 1;
  row.mean = sum / n;
  row.tapsPerPixel = taps;
  row.frames = counted;
  return {};
}

void print(const char* name, const Row& r) {
  std::printf("| %-34s | %5.2f | %7.3f | %7.3f | %8.3f | %8.3f | %7.3f | %8.3f |\n", name, r.tapsPerPixel,
              r.mean.csz, r.mean.mips, r.mean.ao, r.mean.temporal, r.mean.blur, r.mean.total);
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 10;
  int device = -1;
  std::vector<std::pair<int, int>> sizes;
  for (int i = 1; i < argc; ++i) {
    int w = 0, h = 0;
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--device") == 0 && i + 1 < argc) {
      device = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--size") == 0 && i + 1 < argc && std::sscanf(argv[++i], "%dx%d", &w, &h) == 2) {
      sizes.emplace_back(w, h);
    } else {
      std::fprintf(stderr, "usage: %s [--frames N] [--device I] [--size WxH ...]\n", argv[0]);
      return 2;
    }
  }
  if (sizes.empty()) {
    sizes = {{1920, 1080}, {1280, 720}};
  }
  harness::VulkanDeviceOptions vo;
  vo.deviceIndex = device;
  std::unique_ptr<harness::VulkanDevice> dev;
  if (Status st = harness::VulkanDevice::create(vo, dev); !st) {
    std::fprintf(stderr, "tsao_bench_vulkan: %s\n", st.message().c_str());
    return 1;
  }
  std::unique_ptr<harness::VulkanEffect> effect;
  std::unique_ptr<harness::VulkanEffect> fusedEffect;  // the same, blurring in one dispatch
  if (Status st = harness::VulkanEffect::create(*dev, effect); !st) {
    std::fprintf(stderr, "tsao_bench_vulkan: %s\n", st.message().c_str());
    return 1;
  }
  if (Status st = harness::VulkanEffect::create(*dev, fusedEffect, true); !st) {
    std::fprintf(stderr, "tsao_bench_vulkan: %s\n", st.message().c_str());
    return 1;
  }
  std::printf("GPU: %s, %d timed frames per row (GPU timestamps, ms)\n\n", dev->deviceName().c_str(), frames);
  Settings article;
  Settings plain;
  plain.tapCount = 11;
  plain.spiralTurns = 7;
  plain.temporal = false;
  plain.haltonRotation = false;
  plain.radiusDither = false;
  plain.blurRadius = 4;
  plain.blurStride = 2;
  bool ok = true;
  for (auto [w, h] : sizes) {
    harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
    harness::GBuffer gb;
    source.render(10, w, h, gb);
    Row a, p, af;
    if (Status st = measure(*effect, gb, article, frames, a); !st) {
      std::fprintf(stderr, "%s\n", st.message().c_str());
      return 1;
    }
    if (Status st = measure(*fusedEffect, gb, article, frames, af); !st) {
      std::fprintf(stderr, "%s\n", st.message().c_str());
      return 1;
    }
    if (Status st = measure(*effect, gb, plain, frames, p); !st) {
      std::fprintf(stderr, "%s\n", st.message().c_str());
      return 1;
    }
    std::printf("%dx%d\n\n| configuration | taps/px | csz | mips | ao | temporal | blur | total |\n", w, h);
    std::printf("|---|---|---|---|---|---|---|---|\n");
    print("article (6 taps, temporal, blur r2)", a);
    print("plain SAO (11 taps, blur r4 s2)", p);
    print("article, fused blur (fusedBlur)", af);
    const double wholeOverAo = a.mean.total / a.mean.ao;
    const double articleOverPlain = a.mean.total / p.mean.total;
    std::printf("\nwhole effect / bare 6-tap AO pass = %.2f (target <= 1.8: %s)\n", wholeOverAo,
                wholeOverAo <= 1.8 ? "met" : "NOT met");
    std::printf("article / plain SAO = %.2f (target <= 0.7: %s)\n\n", articleOverPlain,
                articleOverPlain <= 0.7 ? "met" : "NOT met");
    ok = ok && wholeOverAo <= 1.8 && articleOverPlain <= 0.7;
  }
  std::printf("Bytes per pixel per pass (texel formats; each texel counted once, as if every\n"
              "neighbouring read hit the cache): csz reads 4 depth + 8 motion (R32G32F here, 4 as\n"
              "R16G16F) + 1 mask, writes 4; mips read and write 4 per texel of each level (0.33 of\n"
              "the pixels in all); ao reads 4 + taps, writes 8 (RGBA16F); temporal reads 8 + 4 + 8 +\n"
              "4 + 4, writes 4 (+8 with debug terms); blur x reads 4 + 4, writes 2; blur y reads\n"
              "2 + 4, writes the output (1, 2 or 4).\n");
  return ok ? 0 : 3;
}
