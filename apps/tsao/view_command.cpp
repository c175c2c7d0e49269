#include "view_command.h"

#include <fmt/format.h>

#include "cli_util.h"
#include "harness/run/configurations.h"
#include "viewer/viewer.h"
#if TSAO_HAS_WINDOW
#include "viewer/window.h"
#endif

namespace tsao::cli {
namespace {

// --depth-format's names and the formats they stand for.
Status parseDepthFormat(const std::string& name, VkFormat& out) {
  if (name == "d32") {
    out = VK_FORMAT_D32_SFLOAT;
  } else if (name == "d32s8") {
    out = VK_FORMAT_D32_SFLOAT_S8_UINT;
  } else if (name == "d24s8") {
    out = VK_FORMAT_D24_UNORM_S8_UINT;
  } else {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("--depth-format '{}': expected d32, d32s8 or d24s8", name));
  }
  return {};
}

// A configuration from a preset name (empty: the defaults) and --set overrides.
Status configuration(const std::string& preset, const std::vector<std::string>& sets, Settings& out,
                     std::string& name) {
  out = Settings{};
  name = preset.empty() ? "default" : preset;
  if (!preset.empty()) {
    harness::NamedConfig c;
    if (Status st = harness::findPreset(preset, c); !st) {
      return st;
    }
    out = c.settings;
  }
  if (Status st = applySets(sets, out); !st) {
    return st;
  }
  return out.validate();
}

}  // namespace

CLI::App* addViewCommand(CLI::App& app, ViewArgs& a) {
  CLI::App* v = app.add_subcommand(
      "view",
      "a small Vulkan deferred renderer with tsao in its frame: fly through a scene and tune the effect live in a "
      "window, or --headless to render the shot's frames to PNG files");
  v->add_option("scene", a.scene, "built-in scene name or glTF file (the same as --scene)");
  v->add_option("--scene", a.scene,
                "built-in scene (hall, corner, rolling-ball, disocclusion, close-pass, still-cut, thin) or a glTF "
                "2.0 file (.gltf, .glb); default: hall");
  v->add_option("--shot", a.shot, "shot file (JSON, docs/INPUTS.md): camera path, frames, props, movers, scale");
  v->add_option("--size", a.size, "picture size WIDTHxHEIGHT (the window's first size)")->capture_default_str();
  v->add_option("--frames", a.frames, "headless: frames to render (default: the shot's, else 96)");
  v->add_option("--out", a.out, "headless: output folder; windowed: where screenshots go")->capture_default_str();
  v->add_option("--preset", a.preset, "configuration A from a preset (`tsao compare --list`; default: the defaults)");
  v->add_option("--set", a.sets, "override a setting of A, NAME=VALUE (repeatable; see `tsao settings`)");
  v->add_option("--compare", a.compare, "configuration B from a preset: A left of the split line, B right of it");
  v->add_option("--set-b", a.setsB, "override a setting of B, NAME=VALUE (repeatable)");
  v->add_option("--split", a.split, "where the split line is, a fraction of the width")->capture_default_str();
  v->add_option("--view", a.view,
                "what the picture shows: shaded, ao, raw-ao, depth-similarity, velocity-similarity, "
                "samples-similarity, similarity, moving-bit, mip-level, normals, motion, moving-mask, bent-normals "
                "(A's bent normals: estimator gtao or bitmask; with temporalFilter=accumulate, depth-similarity shows "
                "the history footprint's valid share and "
                "velocity-similarity how far the clamp moved the history)")
      ->capture_default_str();
  v->add_option("--depth-format", a.depthFormat, "the depth attachment: d32, d32s8 or d24s8 (where the device has it)")
      ->capture_default_str();
  v->add_option("--depth", a.depth, "depth convention: standard, reversed, reversed-infinite")->capture_default_str();
  v->add_flag("--no-normals", a.noNormals, "do not give tsao the G-buffer's normals (it reconstructs them from depth)");
  v->add_option("--layer-separation", a.layerSeparation,
                "render the second depth layer too (a second raster pass): the nearest surface at least this far "
                "behind the visible one, scene units; tsao's settings layerTaps and layerThickness use it (0: none)")
      ->capture_default_str();
  v->add_option("--band", a.band,
                "guard band: render the G-buffer N pixels wider on every side (a wider view of the same camera), "
                "which tsao's taps read; the picture stays WIDTHxHEIGHT")
      ->capture_default_str();
  v->add_flag("--validation", a.validation, "Vulkan validation and synchronization validation; any message fails");
  v->add_option("--device", a.device, "Vulkan device index from `tsao info` (default: the first suitable)");
  v->add_flag("--headless", a.headless, "render offscreen: no window, the frames go to --out");
  v->add_flag("--no-frames", a.noFrames, "headless: write only the last picture, settings and times");
  v->add_flag("-q,--quiet", a.quiet, "no progress");
  v->add_option("--close-after", a.closeAfter,
                "windowed: close after this many frames, saving the window with its panel as OUT/window.png");
  return v;
}

int runViewCommand(const ViewArgs& a) {
  viewer::ViewOptions o;
  if (Status st = parseSize(a.size, o.width, o.height); !st) {
    return fail(st.message());
  }
  setSceneArgument(a.scene, o.source);
  o.source.shotFile = a.shot;
  if (Status st = parseDepthOption(a.depth, o.source.depth); !st) {
    return fail(st.message());
  }
  o.renderer.convention = o.source.depth;
  if (Status st = parseDepthFormat(a.depthFormat, o.renderer.depthFormat); !st) {
    return fail(st.message());
  }
  o.renderer.normals = !a.noNormals;
  if (Status st = harness::checkGuardBand(a.band, o.width, o.height, "--band"); !st) {
    return fail(st.message());
  }
  o.renderer.band = a.band;
  if (!(a.layerSeparation >= 0.0f && a.layerSeparation <= 10.0f)) {
    return fail(fmt::format("--layer-separation {}: must be in [0, 10] scene units (0: no layer)", a.layerSeparation));
  }
  o.renderer.layerSeparation = a.layerSeparation;
  if (a.frames < 0) {
    return fail(fmt::format("--frames {}: must be positive", a.frames));
  }
  o.frames = a.frames;
  o.out = a.out;
  if (Status st = configuration(a.preset, a.sets, o.a, o.aName); !st) {
    return fail("configuration A: " + st.message());
  }
  if (!a.compare.empty()) {
    Settings b;
    if (Status st = configuration(a.compare, a.setsB, b, o.bName); !st) {
      return fail("configuration B (--compare): " + st.message());
    }
    o.b = b;
  } else if (!a.setsB.empty()) {
    return fail("--set-b needs --compare PRESET (configuration B)");
  }
  if (!(a.split > 0.0f && a.split < 1.0f)) {
    return fail(fmt::format("--split {}: must be between 0 and 1", a.split));
  }
  o.split = a.split;
  if (!viewer::parseViewMode(a.view, o.view)) {
    return fail(fmt::format("--view '{}': not a view (see tsao view --help)", a.view));
  }
  if (std::string why = viewer::viewUnavailable(o.view, o.a); !why.empty()) {
    return fail(fmt::format("--view {}: {}", a.view, why));
  }
  o.validation = a.validation;
  o.deviceIndex = a.device;
  o.writeFrames = !a.noFrames;
  o.quiet = a.quiet;
  if (a.headless) {
    viewer::ViewTimes t;
    if (Status st = viewer::runHeadless(o, t); !st) {
      return fail(st.message());
    }
    fmt::print("tsao view: {} frames at {}x{} in {}\n", t.rendered, o.width, o.height, o.out.string());
    fmt::print(
        "  GPU ms a frame (mean of {}): g-buffer {:.2f}{}, tsao {:.2f}{}, composite {:.2f}, all {:.2f}; wall "
        "{:.2f} ms ({:.1f} fps)\n",
        t.frames, t.gbuffer,
        o.renderer.layerSeparation > 0.0f ? fmt::format(", second layer {:.2f}", t.layer) : std::string(), t.tsaoA,
        o.b ? fmt::format(" + B {:.2f}", t.tsaoB) : std::string(), t.composite, t.gpuTotal, t.wall,
        t.wall > 0 ? 1000.0 / t.wall : 0.0);
    return 0;
  }
#if TSAO_HAS_WINDOW
  if (a.closeAfter < 0) {
    return fail(fmt::format("--close-after {}: must be positive", a.closeAfter));
  }
  if (Status st = viewer::runWindow(o, a.closeAfter); !st) {
    return fail(st.message());
  }
  return 0;
#else
  return fail("this tsao was built without a window (GLFW and Dear ImGui not found): use --headless");
#endif
}

}  // namespace tsao::cli
