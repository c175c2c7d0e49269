// Google Benchmark of the CPU backend at 1920x1080 on the built-in scene (not a test).
// Run: build/release/tsao_bench_cpu --benchmark_counters_tabular=true
// Each iteration renders one frame of the effect on a G-buffer rendered once beforehand;
// counters are mean milliseconds per pass and the counted taps per pixel.
#include <benchmark/benchmark.h>

#include "harness/gbuffer.h"
#include "harness/scene.h"
#include "tsao/cpu.h"

namespace {

void runEffect(benchmark::State& state, tsao::Settings settings) {
  const int w = static_cast<int>(state.range(0));
  const int h = static_cast<int>(state.range(1));
  tsao::harness::Scene scene = tsao::harness::builtinScene();
  tsao::harness::GBufferSource source(scene, tsao::harness::DepthConvention::Standard);
  tsao::harness::GBuffer gb;
  source.render(10, w, h, gb);
  tsao::CpuEffect effect;
  tsao::CpuFrameInputs in = gb.inputs(false);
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
  state.counters["ms_total"] = mean.total;
  state.counters["taps_per_pixel"] = taps;
}

void BM_Article(benchmark::State& state) { runEffect(state, tsao::Settings{}); }

// Plain SAO as the article's studio had it: 11 taps, no temporal, blur.
void BM_PlainSao11(benchmark::State& state) {
  tsao::Settings s;
  s.tapCount = 11;
  s.spiralTurns = 7;
  s.temporal = false;
  s.haltonRotation = false;
  s.radiusDither = false;
  runEffect(state, s);
}

}  // namespace

BENCHMARK(BM_Article)->Args({1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_PlainSao11)->Args({1920, 1080})->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK_MAIN();
