#include "capture_command.h"

#include <fmt/format.h>

#include "cli_util.h"
#include "harness/run/configurations.h"
#include "harness/sources/capture_source.h"

namespace tsao::cli {

CLI::App* addCaptureCommand(CLI::App& app, CommonArgs& a) {
  CLI::App* captureCmd = app.add_subcommand(
      "capture",
      "render a scene or glTF file into an engine-capture folder (EXR depth, motion, normals, mask, and "
      "camera JSON per frame; docs/INPUTS.md)");
  captureCmd->add_option("scene", a.scene, "built-in scene name or glTF file (the same as --scene)");
  a.size = "640x360";
  a.frames = 32;
  a.out = "tsao-capture";
  a.sizeOption = captureCmd->add_option("--size", a.size, "frame size WIDTHxHEIGHT")->capture_default_str();
  a.framesOption = captureCmd->add_option("--frames", a.frames, "number of frames (default: the shot's, else this)")
                       ->capture_default_str();
  a.depthOption = captureCmd->add_option("--depth", a.depth, "depth convention: standard, reversed, reversed-infinite")
                      ->capture_default_str();
  captureCmd->add_option("--out", a.out, "capture folder (created; an earlier capture there is replaced)")
      ->capture_default_str();
  captureCmd->add_flag("-q,--quiet", a.quiet, "no progress bar");
  a.band = 0;
  a.layerSeparation = 0.0f;
  a.layerOption = captureCmd
                      ->add_option("--layer-separation", a.layerSeparation,
                                   "also write the second depth layer (channel Z2): the nearest surface at least this "
                                   "far behind the visible one, scene units (0: none)")
                      ->capture_default_str();
  a.bandOption = captureCmd
                     ->add_option("--band", a.band,
                                  "guard band: write N pixels of depth beyond the output on every side (capture.json's "
                                  "guard_band; the frames are then (W + 2N) x (H + 2N))")
                     ->capture_default_str();
  captureCmd->add_option("--preset", a.preset,
                         "write what a preset or quality level reads (`tsao compare --list`): its guard band, and the "
                         "second layer (at the default separation, 0.02) when it uses one; --band and "
                         "--layer-separation still win");
  addSource(captureCmd, a, false);
  return captureCmd;
}

int runCaptureCommand(const CommonArgs& a) {
  std::unique_ptr<harness::FrameSource> source;
  if (Status st = openSource(a, source); !st) {
    return fail(st.message());
  }
  harness::CaptureWriteOptions o;
  if (Status st = parseSize(a.size, o.width, o.height); !st) {
    return fail(st.message());
  }
  o.frames = a.framesOption->count() == 0 && source->defaultFrameCount() > 0 ? source->defaultFrameCount() : a.frames;
  o.out = a.out;
  o.progress = !a.quiet;
  int band = a.band;
  float layerSeparation = a.layerSeparation;
  if (!a.preset.empty()) {
    harness::NamedConfig config;
    if (Status st = harness::findPreset(a.preset, config); !st) {
      return fail("--preset: " + st.message());
    }
    if (a.bandOption->count() == 0) {
      band = harness::bandFor(config.bandShare, o.height);
    }
    if (a.layerOption->count() == 0 && harness::ConfigEffect::usesLayer(config.settings)) {
      layerSeparation = CommonArgs{}.layerSeparation;
    }
  }
  if (Status st = harness::checkGuardBand(band, o.width, o.height, "--band"); !st) {
    return fail(st.message());
  }
  o.band = band;
  if (!(layerSeparation >= 0.0f && layerSeparation <= 10.0f)) {
    return fail(fmt::format("--layer-separation {}: must be in [0, 10] scene units (0: no layer)", layerSeparation));
  }
  o.layerSeparation = layerSeparation;
  if (Status st = harness::writeCapture(*source, o); !st) {
    return fail(st.message());
  }
  fmt::print("capture of {} {}x{}, {} frames, guard band {}, {}: {}\n", source->name(), o.width, o.height, o.frames,
             o.band, o.layerSeparation > 0.0f ? fmt::format("second layer at {}", o.layerSeparation) : "one layer",
             (o.out / "capture.json").string());
  return 0;
}

}  // namespace tsao::cli
