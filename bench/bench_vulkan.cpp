// Times the Vulkan backend's passes with GPU timestamps (not a test). For each size it runs
// the article's configuration (6 taps, temporal, blur) and the plain SAO it replaced (11 taps,
// no temporal, SAO's radius-4 stride-2 blur), the accumulating filter and the quality levels,
// prints per-pass GPU milliseconds, taps per pixel and bytes per pixel per pass, half
// resolution's ratio to full (goal <= 0.5), and checks the Vulkan backend's two cost ratios
// (their history: docs/log/PERFORMANCE.md):
//   whole effect (6 taps) <= 1.8 x its bare 6-tap AO pass;
//   article configuration <= 0.7 x plain SAO.
// Run: build/release/tsao_bench_vulkan [--frames N] [--device I] [--size WxH ...]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "harness/run/configurations.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/scene.h"
#include "harness/vulkan/vulkan_device.h"
#include "harness/vulkan/vulkan_effect.h"

namespace {

using namespace tsao;

struct Row {
  PassTimes mean;
  double tapsPerPixel = 0;
  int frames = 0;
};

// The defaults until 2026-12-24 (SAO): every row starts from them unless it says otherwise, so
// that the article rows and their ratios keep their meaning.
Settings saoDefaults() {
  Settings s;
  harness::defaults2026_12(s);
  return s;
}

// One configuration on its own context, so that it keeps its history while the others run.
struct Config {
  const char* name;
  Settings settings = saoDefaults();
  bool fusedBlur = false;
  bool fold = true;      // prepared (vk::Context::prepare), else the generic pipelines
  bool banded = false;   // handed the guard band (64 pixels a side at 1080p, in proportion)
  bool layered = false;  // handed the second depth layer (the settings use it)
  std::unique_ptr<harness::VulkanEffect> effect;
  harness::GBuffer gb;
  PassTimes sum;
  double taps = 0;
  int counted = 0;
  std::uint64_t last = ~0ull;
  Row row;
};

// Mean GPU times over `frames` frames after 4 of warm-up. The configurations take turns frame
// by frame, so that a change of the machine's load (lavapipe shares the CPU) reaches all of
// them alike and their ratios hold within one run.
Status measureInterleaved(const std::vector<Config*>& configs, const harness::GBuffer& first, int frames) {
  for (Config* c : configs) {
    c->gb = first;
    c->gb.camera.resetHistory = true;
    c->sum = PassTimes{};
    c->counted = 0;
    c->last = ~0ull;
  }
  harness::VulkanFrameResult r;
  for (int f = 0; f < frames + 4; ++f) {
    for (Config* c : configs) {
      c->gb.camera.frameIndex = first.camera.frameIndex + static_cast<std::uint64_t>(f) + 1000;
      if (Status st = c->effect->render(c->settings, c->gb, false, true, r, false, c->banded ? -1 : 0, c->layered);
          !st) {
        return st;
      }
      c->gb.camera.resetHistory = false;
      if (f >= 4 && r.haveTimes && r.times.frameIndex != c->last) {
        c->last = r.times.frameIndex;
        c->sum += r.times.passes;
        c->taps = r.times.tapsPerPixel;
        ++c->counted;
      }
    }
  }
  for (Config* c : configs) {
    c->row.mean = c->sum / (c->counted > 0 ? c->counted : 1);
    c->row.tapsPerPixel = c->taps;
    c->row.frames = c->counted;
  }
  return {};
}

void print(const char* name, const Row& r) {
  std::printf("| %-34s | %5.2f | %7.3f | %7.3f | %8.3f | %8.3f | %7.3f | %8.3f | %8.3f |\n", name, r.tapsPerPixel,
              r.mean.csz, r.mean.mips, r.mean.ao, r.mean.temporal, r.mean.blur, r.mean.resample, r.mean.total);
}

}  // namespace

// Every row of the table, set up as its name says.
struct Rows {
  Config article{"article (6 taps, temporal, blur r2)"};
  Config plain{"plain SAO (11 taps, blur r4 s2)"};
  Config fused{"article, fused blur (fusedBlur)"};
  Config bare{"article, no temporal (ao = bare AO)"};
  Config accumulate{"accumulate (two dispatches)"};
  Config accumulateFused{"accumulate, fused blur"};
  Config low{"low (bitmask, half, 8 taps)"};
  Config medium{"medium (bitmask, half, 12 taps)"};
  Config high{"high, the defaults (bitmask, band)"};
  Config ultra{"ultra (bitmask, 12 taps, band)"};
  Config articleGeneric{"article, generic pipelines"};
  Config bareGeneric{"article, no temporal, generic pipelines"};
  Config gtao{"gtao (6 taps)"};
  Config bitmask{"bitmask (6 taps)"};
  Config gtaoBent{"gtao, bent normals"};
  Config bitmaskBent{"bitmask, bent normals"};
  Config articleBand{"article, guard band 64 px at 1080p"};
  Config gtaoBand{"gtao, guard band 64 px at 1080p"};
  Config bitmaskLayer{"bitmask, second layer (taps, thickness)"};

  Status setUp() {
    // The bare 6-tap AO pass: with accumulation on, the AO dispatch also runs the temporal step
    // (its column is then 0), so the AO pass alone is timed in a run with accumulation off.
    fused.fusedBlur = true;
    plain.settings.tapCount = 11;
    plain.settings.spiralTurns = 7;
    plain.settings.temporal = false;
    plain.settings.haltonRotation = false;
    plain.settings.radiusDither = false;
    plain.settings.blurRadius = 4;
    plain.settings.blurStride = 2;
    bare.settings.temporal = false;
    // The accumulating filter (the `accumulate` preset): AO and temporal as two dispatches.
    harness::NamedConfig preset;
    if (Status st = harness::findPreset("accumulate", preset); !st) {
      return st;
    }
    accumulate.settings = preset.settings;
    accumulateFused.settings = preset.settings;
    accumulateFused.fusedBlur = true;
    // The quality levels (tsao::qualitySettings) as measured against the truth: each with the
    // second layer its layerTaps reads, high and ultra with their guard band.
    for (auto [row, q] : {std::pair{&low, Quality::Low}, std::pair{&medium, Quality::Medium},
                          std::pair{&high, Quality::High}, std::pair{&ultra, Quality::Ultra}}) {
      row->settings = qualitySettings(q);
      row->layered = true;
      row->banded = qualityBandShare(q) > 0.0f;
    }
    // The same two without prepare(): the generic pipelines, which read the code-choosing
    // values from the constants buffer (what every frame ran before they were folded).
    articleGeneric.fold = false;
    bareGeneric.settings = bare.settings;
    bareGeneric.fold = false;

    articleBand.banded = true;
    gtaoBand.banded = true;
    bitmaskLayer.layered = true;
    for (auto [row, name] : {std::pair{&gtao, "gtao"}, std::pair{&bitmask, "bitmask"}, std::pair{&gtaoBand, "gtao"},
                             std::pair{&bitmaskLayer, "bitmask-layer"}, std::pair{&gtaoBent, "gtao-bent"},
                             std::pair{&bitmaskBent, "bitmask-bent"}}) {
      harness::NamedConfig p;
      if (Status st = harness::findPreset(name, p); !st) {
        return st;
      }
      row->settings = p.settings;
    }
    return {};
  }

  std::vector<Config*> all() {
    return {&article,     &plain,   &fused,    &bare,        &accumulate,  &accumulateFused,
            &low,         &medium,  &high,     &ultra,       &bareGeneric, &articleGeneric,
            &gtao,        &bitmask, &gtaoBent, &bitmaskBent, &articleBand, &gtaoBand,
            &bitmaskLayer};
  }
};

// Creates every row's effect, and prints what creation costs with the quality levels' folded
// pipelines built and without.
Status createEffects(harness::VulkanDevice& dev, const std::vector<Config*>& configs) {
  double createMs[2] = {0, 0};
  int created[2] = {0, 0};
  for (Config* c : configs) {
    const auto t0 = std::chrono::steady_clock::now();
    if (Status st =
            harness::VulkanEffect::create(dev, c->effect, c->fusedBlur, c->fold, c->settings.bentNormals, c->layered);
        !st) {
      return st;
    }
    createMs[c->fold ? 1 : 0] +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++created[c->fold ? 1 : 0];
  }
  std::printf("createContext (wall, mean): %.0f ms with the quality levels prepared, %.0f ms without\n",
              createMs[1] / created[1], createMs[0] / created[0]);
  return {};
}

// The ratios the goals are stated in, for one size; true when the targets are met.
bool printRatios(Rows& r, int w, int h) {
  std::printf("\nfolded / generic pipelines: bare AO pass %.2f, whole article frame %.2f\n",
              r.bare.row.mean.ao / r.bareGeneric.row.mean.ao,
              r.article.row.mean.total / r.articleGeneric.row.mean.total);
  for (auto [with, without, name] :
       {std::tuple{&r.articleBand, &r.article, "article"}, std::tuple{&r.gtaoBand, &r.gtao, "gtao"}}) {
    const double ratio = with->row.mean.total / without->row.mean.total;
    std::printf("%s with the guard band / without = %.2f (target <= 1.2 at 1920x1080: %s)\n", name, ratio,
                ratio <= 1.2 ? "met" : "NOT met");
  }
  const double layerOverAo = r.bitmaskLayer.row.mean.ao / r.bitmask.row.mean.ao;
  std::printf("bitmask with the second layer / without: AO pass %.2f (target <= 1.25: %s), frame %.2f\n", layerOverAo,
              layerOverAo <= 1.25 ? "met" : "NOT met", r.bitmaskLayer.row.mean.total / r.bitmask.row.mean.total);
  std::printf("bitmask / gtao = %.2f (target <= 1.2: %s)\n", r.bitmask.row.mean.total / r.gtao.row.mean.total,
              r.bitmask.row.mean.total / r.gtao.row.mean.total <= 1.2 ? "met" : "NOT met");
  for (auto [with, without, name] :
       {std::tuple{&r.gtaoBent, &r.gtao, "gtao"}, std::tuple{&r.bitmaskBent, &r.bitmask, "bitmask"}}) {
    const double ratio = with->row.mean.total / without->row.mean.total;
    std::printf("%s with bent normals / without = %.2f (target <= 1.25: %s)\n", name, ratio,
                ratio <= 1.25 ? "met" : "NOT met");
  }
  std::printf("accumulate / article (both fused blur) = %.2f\n",
              r.accumulateFused.row.mean.total / r.fused.row.mean.total);
  const double halfOverFull = r.medium.row.mean.total / r.high.row.mean.total;
  std::printf("half / full resolution (medium / high) = %.2f (target <= 0.5: %s)\n", halfOverFull,
              halfOverFull <= 0.5 ? "met" : "NOT met");
  std::printf("levels / the defaults of 2026-12 (article): low %.2f, medium %.2f, high %.2f, ultra %.2f\n",
              r.low.row.mean.total / r.article.row.mean.total, r.medium.row.mean.total / r.article.row.mean.total,
              r.high.row.mean.total / r.article.row.mean.total, r.ultra.row.mean.total / r.article.row.mean.total);
  std::printf("device memory at half resolution: %.1f MB (%.1f bytes a pixel of the frame)\n",
              static_cast<double>(r.medium.effect->context().deviceMemoryBytes()) / 1e6,
              static_cast<double>(r.medium.effect->context().deviceMemoryBytes()) / (static_cast<double>(w) * h));
  const double wholeOverAo = r.article.row.mean.total / r.bare.row.mean.ao;
  const double articleOverPlain = r.article.row.mean.total / r.plain.row.mean.total;
  std::printf("\ndevice memory of one context at %dx%d: %.1f MB (%.1f bytes a pixel)\n", w, h,
              static_cast<double>(r.article.effect->context().deviceMemoryBytes()) / 1e6,
              static_cast<double>(r.article.effect->context().deviceMemoryBytes()) / (static_cast<double>(w) * h));
  std::printf("device memory with the guard band: %.1f MB (%.1f bytes a pixel of the output)\n",
              static_cast<double>(r.articleBand.effect->context().deviceMemoryBytes()) / 1e6,
              static_cast<double>(r.articleBand.effect->context().deviceMemoryBytes()) / (static_cast<double>(w) * h));
  std::printf("whole effect / bare 6-tap AO pass = %.2f (target <= 1.8: %s)\n", wholeOverAo,
              wholeOverAo <= 1.8 ? "met" : "NOT met");
  std::printf("article / plain SAO = %.2f (target <= 0.7: %s)\n\n", articleOverPlain,
              articleOverPlain <= 0.7 ? "met" : "NOT met");
  return wholeOverAo <= 1.8 && articleOverPlain <= 0.7;
}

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
  Rows rows;
  if (Status st = rows.setUp(); !st) {
    std::fprintf(stderr, "tsao_bench_vulkan: %s\n", st.message().c_str());
    return 1;
  }
  const std::vector<Config*> configs = rows.all();
  if (Status st = createEffects(*dev, configs); !st) {
    std::fprintf(stderr, "tsao_bench_vulkan: %s\n", st.message().c_str());
    return 1;
  }
  std::printf("GPU: %s, %d timed frames per row, rows interleaved frame by frame (GPU timestamps, ms)\n\n",
              dev->deviceName().c_str(), frames);
  bool ok = true;
  for (auto [w, h] : sizes) {
    harness::GBufferSource source(harness::builtinScene(), harness::DepthConvention::Standard);
    if (!source.status()) {
      std::fprintf(stderr, "%s\n", source.status().message().c_str());
      return 1;
    }
    harness::GBuffer gb;
    // The band rows' band and the layer rows' layer; the others take neither.
    source.render(10, w, h, gb, (64 * h + 540) / 1080, 0.02f);
    if (Status st = measureInterleaved(configs, gb, frames); !st) {
      std::fprintf(stderr, "%s\n", st.message().c_str());
      return 1;
    }
    std::printf("%dx%d\n\n| configuration | taps/px | csz | mips | ao | temporal | blur | resample | total |\n", w, h);
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    for (const Config* c : configs) {
      print(c->name, c->row);
    }
    ok = printRatios(rows, w, h) && ok;
  }
  std::printf(
      "Bytes per pixel per pass (texel formats; each texel counted once, as if every\n"
      "neighbouring read hit the cache): csz reads 4 depth + 8 motion (R32G32F here, 4 as\n"
      "R16G16F) + 1 mask, writes 4; mips read and write 4 per texel of each level (0.33 of\n"
      "the pixels in all); ao without accumulation reads 4 + taps, writes 8 (RGBA16F); ao with\n"
      "the temporal step fused reads 4 + taps + 8 motion + 4 history + 4 previous CSZ, writes\n"
      "4 (+16 with debug images); blur x reads 4 + 4, writes 2; blur y reads\n"
      "2 + 4, writes the output (1, 2 or 4). At half resolution every pass above runs on a\n"
      "quarter of the pixels; the downsample reads 4 depths (16) and the kept child's motion,\n"
      "mask and normal, and writes 21 per half pixel; the upsample reads the depth (4) and\n"
      "four half texels (cached: 6 per half pixel), and writes the output, per pixel.\n");
  return ok ? 0 : 3;
}
