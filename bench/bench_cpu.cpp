// Google Benchmark of the CPU backend at 1920x1080 on the built-in scene (not a test).
// Run: build/release/tsao_bench_cpu --benchmark_counters_tabular=true (and build/gcc/tsao_bench_cpu
// for the g++ build; the context line "compiler" says which built it)
// Each iteration renders one frame of the effect on a G-buffer rendered once beforehand;
// counters are mean milliseconds per pass, the counted taps per pixel, and the memory floor
// (memoryFloorMs) with the effect's multiple of it.
#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <vector>

#include "harness/run/configurations.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/scene.h"
#include "tsao/cpu.h"

namespace {

// The memory floor (docs/log/PERFORMANCE.md, "The CPU backend against its memory floor"): the time these cores take to
// stream the bytes the effect cannot avoid touching, in the CPU backend's own formats, with a plain loop over buffers
// of that size: read depth (4 B), motion (8 B) and the history (AO, samples term, frame count, camera distance: 16 B);
// write the AO (4 B) and the history (16 B). 48 bytes a pixel; the best of `repeats` passes, parallel over rows like
// the effect.
double memoryFloorMs(int w, int h, int repeats) {
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<float> depth(n, 0.5f), motion(2 * n, 0.001f), historyIn(4 * n, 0.25f), ao(n), historyOut(4 * n);
  double best = 1e30;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
      for (int y = rows.begin(); y < rows.end(); ++y) {
        const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
        for (std::size_t i = row; i < row + static_cast<std::size_t>(w); ++i) {
          const float v = depth[i] + motion[2 * i] + motion[2 * i + 1];
          const float* hin = &historyIn[4 * i];
          float* hout = &historyOut[4 * i];
          ao[i] = v + hin[0];
          hout[0] = hin[0] + v;
          hout[1] = hin[1];
          hout[2] = hin[2] + 1.0f;
          hout[3] = hin[3];
        }
      }
    });
    best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(ao.data());
    benchmark::DoNotOptimize(historyOut.data());
    benchmark::ClobberMemory();
  }
  return best;
}

// The guard band of the band rows: 64 pixels a side at 1080p (G3D's depth band), in proportion
// at other heights.
int benchBand(int height) { return (64 * height + 540) / 1080; }

// Frame 10 of the built-in scene at the benchmark's size (range 0 x range 1), with `band` pixels
// of guard band; false (and the benchmark skipped with the reason) where Embree cannot start.
bool benchFrame(benchmark::State& state, tsao::harness::GBuffer& gb, int band = 0, bool layer = false) {
  tsao::harness::GBufferSource source(tsao::harness::builtinScene(), tsao::harness::DepthConvention::Standard);
  if (!source.status()) {
    state.SkipWithError(source.status().message().c_str());
    return false;
  }
  source.render(10, static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), gb, band, layer ? 0.02f : 0.0f);
  return true;
}

void runEffect(benchmark::State& state, tsao::Settings settings, int band = 0) {
  tsao::harness::GBuffer gb;
  const bool layer = tsao::harness::ConfigEffect::usesLayer(settings);
  if (!benchFrame(state, gb, band, layer)) {
    return;
  }
  tsao::CpuEffect effect;
  tsao::CpuFrameInputs in = gb.inputs(false, true, band, layer);
  in.camera.resetHistory = true;
  if (!effect.render(settings, in)) {
    state.SkipWithError("render failed");
    return;
  }
  in.camera.resetHistory = false;
  tsao::PassTimes sum;
  double taps = 0;
  for (auto _ : state) {
    in.camera.frameIndex += 1;
    tsao::Status st = effect.render(settings, in);
    if (!st) {
      state.SkipWithError(st.message().c_str());
      return;
    }
    const tsao::CpuFrameResult& r = effect.result();
    sum += r.times;
    taps = r.tapsPerPixel;
  }
  const tsao::PassTimes mean = sum / static_cast<double>(state.iterations());
  state.counters["ms_csz"] = mean.csz;
  state.counters["ms_mips"] = mean.mips;
  state.counters["ms_ao"] = mean.ao;
  state.counters["ms_temporal"] = mean.temporal;
  state.counters["ms_blur"] = mean.blur;
  state.counters["ms_resample"] = mean.resample;
  state.counters["ms_total"] = mean.total;
  state.counters["taps_per_pixel"] = taps;
  state.counters["mb_held"] = static_cast<double>(effect.memoryBytes()) / 1e6;
  // Measured beside the effect, in the same run: how far above the memory floor it is.
  const double floorMs = memoryFloorMs(gb.width, gb.height, 20);
  state.counters["ms_memory_floor"] = floorMs;
  state.counters["x_memory_floor"] = mean.total / floorMs;
}

// The defaults until 2026-12-24 (SAO under the article's filter): the base of the ratios in
// docs/log/PERFORMANCE.md before then, and `default-2026-12` beside the new default (BM_High).
tsao::Settings saoDefaults() {
  tsao::Settings s;
  tsao::harness::defaults2026_12(s);
  return s;
}
void BM_Article(benchmark::State& state) { runEffect(state, saoDefaults()); }
// The guard band's cost (its goal: <= 1.2x the frame without it at 1920x1080): the depth
// passes cover the band, the rest the output only.
void BM_ArticleBand(benchmark::State& state) {
  runEffect(state, saoDefaults(), benchBand(static_cast<int>(state.range(1))));
}

// What an embedding that renders one frame, a short run or a test meets: a new effect's first
// frame (sizing its images is most of it: docs/log/PERFORMANCE.md), against the steady frames that
// follow it, in the same iteration. Each first frame must touch fresh pages, as a new process's
// does: glibc's mmap threshold is pinned at its initial 128 KiB (it would otherwise grow past
// the images' size after the first free and hand the next effect reused, faulted-in memory) and
// the freed memory goes back to the system between iterations. Registered last, since the pin
// lasts for the process.
// A new effect's first frame against its steady frames, with `settings`: the defaults
// (BM_FirstFrame) or the defaults until 2026-12-24 (BM_FirstFrameArticle, SAO).
void firstFrame(benchmark::State& state, const tsao::Settings& settings) {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
#endif
  tsao::harness::GBuffer gb;
  if (!benchFrame(state, gb)) {
    return;
  }
  constexpr int kSteady = 4;
  double first = 0;
  double firstValidate = 0;
  double steady = 0;
  for (auto _ : state) {
    tsao::CpuEffect effect;
    tsao::CpuFrameInputs in = gb.inputs(false);
    in.camera.resetHistory = true;
    const auto t0 = std::chrono::steady_clock::now();
    tsao::Status st = effect.render(settings, in);
    first += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    firstValidate += effect.result().times.validate;
    in.camera.resetHistory = false;
    for (int f = 0; f < kSteady && st; ++f) {
      in.camera.frameIndex += 1;
      const auto t1 = std::chrono::steady_clock::now();
      st = effect.render(settings, in);
      steady += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
    }
    if (!st) {
      state.SkipWithError(st.message().c_str());
      return;
    }
    state.PauseTiming();
#ifdef __GLIBC__
    malloc_trim(0);
#endif
    state.ResumeTiming();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["ms_first"] = first / n;
  state.counters["ms_first_validate"] = firstValidate / n;
  state.counters["ms_steady"] = steady / (n * kSteady);
  state.counters["x_steady"] = (first / n) / (steady / (n * kSteady));
}
void BM_FirstFrame(benchmark::State& state) { firstFrame(state, tsao::Settings{}); }
void BM_FirstFrameArticle(benchmark::State& state) { firstFrame(state, saoDefaults()); }

// A preset of `tsao compare`: the accumulating filter (BM_Article is the library's defaults).
void runPreset(benchmark::State& state, const char* name) {
  tsao::harness::NamedConfig preset;
  if (tsao::Status st = tsao::harness::findPreset(name, preset); !st) {
    state.SkipWithError(st.message().c_str());
    return;
  }
  runEffect(state, preset.settings);
}
void BM_Accumulate(benchmark::State& state) { runPreset(state, "accumulate"); }
// GTAO and the visibility bitmask at the same six taps: the bitmask's cost goal is <= 1.2x GTAO.
void BM_Gtao(benchmark::State& state) { runPreset(state, "gtao"); }
void BM_Bitmask(benchmark::State& state) { runPreset(state, "bitmask"); }
// The second depth layer's cost (its goal: <= 1.25x the AO pass): the bitmask with both uses.
void BM_BitmaskLayer(benchmark::State& state) {
  tsao::harness::NamedConfig p;
  if (tsao::Status st = tsao::harness::findPreset("bitmask-layer", p); !st) {
    state.SkipWithError(st.message().c_str());
    return;
  }
  runEffect(state, p.settings);
}
void BM_GtaoBand(benchmark::State& state) {
  tsao::harness::NamedConfig p;
  if (tsao::Status st = tsao::harness::findPreset("gtao", p); !st) {
    state.SkipWithError(st.message().c_str());
    return;
  }
  runEffect(state, p.settings, benchBand(static_cast<int>(state.range(1))));
}
void BM_GtaoBent(benchmark::State& state) { runPreset(state, "gtao-bent"); }
void BM_BitmaskBent(benchmark::State& state) { runPreset(state, "bitmask-bent"); }
// The quality levels (tsao::qualitySettings) as they were measured against the truth: each with
// its guard band (qualityGuardBand) and a second layer for its layerTaps (docs/log/PERFORMANCE.md,
// "2026-12-24 (later)"); BM_High is the library's defaults.
void runLevel(benchmark::State& state, tsao::Quality q) {
  runEffect(state, tsao::qualitySettings(q), tsao::qualityGuardBand(q, static_cast<int>(state.range(1))));
}
void BM_Low(benchmark::State& state) { runLevel(state, tsao::Quality::Low); }
void BM_Medium(benchmark::State& state) { runLevel(state, tsao::Quality::Medium); }
void BM_High(benchmark::State& state) { runLevel(state, tsao::Quality::High); }
void BM_Ultra(benchmark::State& state) { runLevel(state, tsao::Quality::Ultra); }

// Plain SAO as the article's studio had it: 11 taps, no temporal, blur.
void BM_PlainSao11(benchmark::State& state) {
  tsao::Settings s = saoDefaults();
  s.tapCount = 11;
  s.spiralTurns = 7;
  s.temporal = false;
  s.haltonRotation = false;
  s.radiusDither = false;
  runEffect(state, s);
}

}  // namespace

// The ray-traced truth: the harness's own rate (making, tracing and tallying
// 256 rays a pixel, as traceGroundTruth does) against Embree's alone on the same rays, by
// 8-wide packets and by its stream path (GBufferSource::measureTracePaths). 480x270, the demo's
// size, frame 30 of the hall.
void BM_Truth(benchmark::State& state) {
  tsao::harness::GBufferSource source(tsao::harness::builtinScene(), tsao::harness::DepthConvention::Standard);
  if (!source.status()) {
    state.SkipWithError(source.status().message().c_str());
    return;
  }
  tsao::harness::GBuffer gb;
  source.render(30, static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), gb);
  const tsao::harness::TruthOptions options{1.0f, 256};
  tsao::harness::TruthImages truth;
  for (auto _ : state) {
    source.traceGroundTruth(gb, options, truth);
    benchmark::DoNotOptimize(truth.visibility.pixels.data());
  }
  // measureTracePaths traces the same rays as the truth: its count is the truth's.
  const tsao::harness::TraceRates embree = source.measureTracePaths(gb, options);
  state.counters["harness_mrays_s"] =
      benchmark::Counter(embree.rays * static_cast<double>(state.iterations()) / 1e6, benchmark::Counter::kIsRate);
  state.counters["embree_packet8_mrays_s"] = embree.packet8 / 1e6;
  state.counters["embree_stream_mrays_s"] = embree.stream / 1e6;
}

BENCHMARK(BM_Article)
    ->Args({1920, 1080})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();
BENCHMARK(BM_ArticleBand)->Args({1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_Gtao)->Args({1920, 1080})->Args({1280, 720})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_GtaoBand)->Args({1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_BitmaskLayer)->Args({1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_Bitmask)
    ->Args({1920, 1080})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();
BENCHMARK(BM_GtaoBent)->Args({1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_BitmaskBent)->Args({1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_Medium)->Args({1920, 1080})->Args({1280, 720})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_Low)->Args({1920, 1080})->Args({1280, 720})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_High)->Args({1920, 1080})->Args({1280, 720})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_Ultra)->Args({1920, 1080})->Args({1280, 720})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_Accumulate)->Args({1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_PlainSao11)->Args({1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_Truth)->Args({480, 270})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_FirstFrame)
    ->Args({1920, 1080})
    ->Args({640, 360})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();
BENCHMARK(BM_FirstFrameArticle)->Args({1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
int main(int argc, char** argv) {
  // Which compiler built this (the row loops' speed depends on it: docs/log/PERFORMANCE.md).
#if defined(__clang__)
  benchmark::AddCustomContext("compiler", "clang " __clang_version__);
#elif defined(__GNUC__)
  benchmark::AddCustomContext("compiler", "g++ " __VERSION__);
#endif
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
