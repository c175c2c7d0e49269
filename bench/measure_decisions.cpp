// Measures the choices the article leaves open (not a test). Each row runs one alternative on
// two sequences and prints, as a markdown table:
//   trail: RMSE against the converged reference where the rolling ball just passed (fixed
//          camera, frames 16-47; harness::trailMask) -- the ghosting the choice causes;
//   static: RMSE against the converged reference on the fixed-camera corner at frame 16;
//   hall: mean RMSE against the converged reference on the built-in hall, frames 8-47.
// Run: build/release/tsao_measure_decisions [WIDTHxHEIGHT]   (default 320x180)
#include <cstdio>
#include <functional>
#include <string>

#include "harness/metrics/metrics.h"
#include "harness/scene/gbuffer.h"
#include "harness/scene/lab_scenes.h"
#include "harness/scene/scene.h"
#include "tsao/cpu.h"

namespace {

using namespace tsao;

struct Alternative {
  const char* name;
  std::function<void(Settings&)> apply;
};

void sequence(const harness::Scene& scene, const Settings& s, int w, int h, int frames,
              const std::function<void(int, const harness::GBuffer&, const CpuFrameResult&, const Image&)>& visit) {
  harness::GBufferSource source(scene, harness::DepthConvention::Standard);
  harness::GBuffer gb;
  CpuEffect effect;
  Image ref;
  for (int f = 0; f < frames; ++f) {
    source.render(f, w, h, gb);
    CpuFrameInputs in = gb.inputs(false);
    if (Status st = effect.render(s, in); !st) {
      std::fprintf(stderr, "%s\n", st.message().c_str());
      std::exit(1);
    }
    convergedReference(s, in, 256, ref);
    visit(f, gb, effect.result(), ref);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int w = 320;
  int h = 180;
  if (argc > 1 && std::sscanf(argv[1], "%dx%d", &w, &h) != 2) {
    std::fprintf(stderr, "usage: %s [WIDTHxHEIGHT]\n", argv[0]);
    return 2;
  }
  const Alternative alternatives[] = {
      {"defaults", [](Settings&) {}},
      {"movingBitMips=or", [](Settings& s) { s.movingBitMips = MovingBitMips::Or; }},
      {"samplesSmoothingMode=min (printed)", [](Settings& s) { s.samplesSmoothingMode = SamplesSmoothing::Min; }},
      {"samplesTerm=false", [](Settings& s) { s.samplesTerm = false; }},
      {"combine=printed", [](Settings& s) { s.combine = SimilarityCombine::Printed; }},
      {"depthRatio=printed", [](Settings& s) { s.depthRatio = DepthRatio::Printed; }},
      {"linearAccumulation=false", [](Settings& s) { s.linearAccumulation = false; }},
      {"blurRadius=4 blurStride=2 (SAO)",
       [](Settings& s) {
         s.blurRadius = 4;
         s.blurStride = 2;
       }},
      {"blur=false", [](Settings& s) { s.blur = false; }},
      {"blurHistory=true", [](Settings& s) { s.blurHistory = true; }},
      {"temporal=false", [](Settings& s) { s.temporal = false; }},
  };
  std::printf("Measured at %dx%d (tsao_measure_decisions %dx%d)\n\n", w, h, w, h);
  std::printf("| alternative | trail RMSE | static RMSE @16 | hall RMSE |\n|---|---|---|---|\n");
  for (const Alternative& a : alternatives) {
    Settings s;
    a.apply(s);
    std::vector<Image> refs;
    double trail = 0;
    int trailFrames = 0;
    sequence(harness::rollingBallScene(), s, w, h, 48,
             [&](int f, const harness::GBuffer& gb, const CpuFrameResult& r, const Image& ref) {
               refs.push_back(ref);
               if (f >= 16) {
                 auto mask = harness::trailMask(refs, gb.moving, harness::geometryMask(gb.depth, 1.0f));
                 trail += harness::rmse(r.ao, ref, mask);
                 ++trailFrames;
               }
             });
    double still = 0;
    sequence(harness::cornerScene(), s, w, h, 17,
             [&](int f, const harness::GBuffer& gb, const CpuFrameResult& r, const Image& ref) {
               if (f == 16) {
                 still = harness::rmse(r.ao, ref, harness::geometryMask(gb.depth, 1.0f));
               }
             });
    double hall = 0;
    int hallFrames = 0;
    sequence(harness::builtinScene(), s, w, h, 48,
             [&](int f, const harness::GBuffer& gb, const CpuFrameResult& r, const Image& ref) {
               if (f >= 8) {
                 hall += harness::rmse(r.ao, ref, harness::geometryMask(gb.depth, 1.0f));
                 ++hallFrames;
               }
             });
    std::printf("| %s | %.4f | %.4f | %.4f |\n", a.name, trail / trailFrames, still, hall / hallFrames);
    std::fflush(stdout);
  }
  return 0;
}
