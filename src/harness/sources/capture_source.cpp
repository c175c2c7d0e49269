#include "harness/sources/capture_source.h"

#include <system_error>

#include <fmt/format.h>

#include "harness/io/file_bytes.h"
#include "harness/io/progress.h"

namespace tsao::harness {
namespace {

namespace fs = std::filesystem;

constexpr std::uintmax_t kMaxJsonBytes = 1u << 20;

class CaptureSource : public FrameSource {
 public:
  CaptureSource(fs::path dir, CaptureManifest manifest) : dir_(std::move(dir)), manifest_(std::move(manifest)) {}

  std::string name() const override { return "capture " + dir_.filename().string(); }

  nlohmann::json description() const override {
    const CaptureConventions& c = manifest_.conventions;
    return {{"kind", "capture"},
            {"folder", dir_.string()},
            {"source", manifest_.source},
            {"width", manifest_.width},
            {"height", manifest_.height},
            {"frames", manifest_.frames},
            {"fps", manifest_.fps},
            {"has_normals", hasNormals_},
            {"has_moving_mask", hasMask_},
            {"conventions",
             {{"motion_units", c.motionUnits == CaptureConventions::MotionUnits::Uv       ? "uv"
                               : c.motionUnits == CaptureConventions::MotionUnits::Pixels ? "pixels"
                                                                                          : "ndc"},
              {"motion_points_to", c.motionToPrevious ? "previous" : "current"},
              {"motion_y", c.motionYDown ? "down" : "up"},
              {"motion_includes_jitter", c.motionHasJitter},
              {"matrix_layout", c.rowMajor ? "row-major" : "column-major"},
              {"normals", c.worldNormals ? "world" : "view"}}}};
  }

  int defaultFrameCount() const override { return manifest_.frames; }
  int maxFrameCount() const override { return manifest_.frames; }
  std::optional<glm::ivec2> fixedSize() const override { return glm::ivec2(manifest_.width, manifest_.height); }
  bool hasScene() const override { return false; }

  std::map<std::string, std::string> unavailableMetrics() const override {
    const std::string noScene = "a capture holds no scene geometry to ray-trace";
    return {{"rmse_raytraced", noScene},
            {"rmse_raytraced_visibility", noScene},
            {"rmse_thin_visibility", noScene},
            {"surface_normal_error_deg", noScene},
            {"bent_normal_error_deg", noScene},
            {"stability",
             "it resamples the previous frame at the exact point a static surface was at, which needs the scene's "
             "geometry; a capture has motion vectors only"},
            {"young_error_raytraced", noScene},
            {"lag_raytraced", noScene},
            {"ghosting",
             "it needs to know where the moving objects are (their bounds in the world); a capture has only a "
             "per-pixel moving mask"}};
  }

  // The frames carry the band the capture was written with; a configuration takes its part.
  Status setGuardBand(int band) override {
    if (band > manifest_.guardBand) {
      return Status::error(ErrorCode::Unsupported,
                           fmt::format("{}: the capture holds a guard band of {} pixels, so it cannot give the {} "
                                       "asked for (write it with `tsao capture --band {}`)",
                                       dir_.string(), manifest_.guardBand, band, band));
    }
    return {};
  }

  std::optional<int> fixedGuardBand() const override { return manifest_.guardBand; }
  bool hasSecondLayer() const override { return manifest_.secondLayer; }

  // The capture's own layer, whatever separation it was written with (capture.json says).
  Status setSecondLayer(float separation) override {
    if (separation > 0.0f && !manifest_.secondLayer) {
      return Status::error(ErrorCode::Unsupported,
                           fmt::format("{}: the capture holds no second depth layer (the settings layerTaps and "
                                       "layerThickness need one: write it with `tsao capture --layer-separation M`)",
                                       dir_.string()));
    }
    return {};
  }

  Status frame(int index, int width, int height, GBuffer& out) override {
    if (width != manifest_.width || height != manifest_.height) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("{}: the capture is {}x{}; it cannot be read at {}x{}", dir_.string(),
                                       manifest_.width, manifest_.height, width, height));
    }
    if (index < 0 || index >= manifest_.frames) {
      return Status::error(ErrorCode::InvalidArgument, fmt::format("{}: frame {} is beyond the capture's {} frames",
                                                                   dir_.string(), index, manifest_.frames));
    }
    const std::string stem = captureFrameStem(index);
    const fs::path jsonPath = dir_ / (stem + ".json");
    std::string text;
    CaptureCamera camera;
    if (Status st = readFileText(jsonPath, kMaxJsonBytes, text); !st) {
      return st;
    }
    if (Status st = parseCaptureCamera(text, jsonPath.string(), camera); !st) {
      return st;
    }
    const bool follows = previous_ && index == lastIndex_ + 1;
    if (follows && !camera.cut && camera.frameIndex != previous_->frameIndex + 1) {
      return Status::error(
          ErrorCode::MalformedData,
          fmt::format(
              "{}: frame index {} follows {}: it must grow by exactly one (a missing frame?), or the frame must say "
              "\"cut\": true",
              jsonPath.string(), camera.frameIndex, previous_->frameIndex));
    }
    ExrImage exr;
    const fs::path exrPath = dir_ / (stem + ".exr");
    if (Status st = readExr(exrPath, exr); !st) {
      return st;
    }
    const CaptureCamera* previous = follows && !camera.cut ? &*previous_ : nullptr;
    if (manifest_.guardBand == 0) {
      if (Status st = decodeCaptureFrame(manifest_, exr, exrPath.string(), camera, jsonPath.string(), previous, out);
          !st) {
        return st;
      }
    } else {
      // The frames hold the band's whole inputs: decoded at their size, then split.
      CaptureManifest whole = manifest_;
      whole.width += 2 * manifest_.guardBand;
      whole.height += 2 * manifest_.guardBand;
      GBuffer padded;
      if (Status st = decodeCaptureFrame(whole, exr, exrPath.string(), camera, jsonPath.string(), previous, padded);
          !st) {
        return st.code() == ErrorCode::MalformedData && exr.width != whole.width
                   ? Status::error(st.code(), st.message() + fmt::format(" (with its guard band of {} pixels a side)",
                                                                         manifest_.guardBand))
                   : st;
      }
      splitGuardBand(padded, manifest_.guardBand, out);
    }
    if (index == 0) {
      hasNormals_ = out.hasNormals;
      hasMask_ = out.hasMovingMask;
    } else if (out.hasNormals != hasNormals_ || out.hasMovingMask != hasMask_) {
      return Status::error(
          ErrorCode::MalformedData,
          fmt::format("{}: its channels differ from frame 0's (normals {} vs {}, moving mask {} vs {})",
                      exrPath.string(), out.hasNormals ? "present" : "absent", hasNormals_ ? "present" : "absent",
                      out.hasMovingMask ? "present" : "absent", hasMask_ ? "present" : "absent"));
    }
    previous_ = camera;
    lastIndex_ = index;
    return {};
  }

 private:
  fs::path dir_;
  CaptureManifest manifest_;
  std::optional<CaptureCamera> previous_;
  int lastIndex_ = -1;
  bool hasNormals_ = false;
  bool hasMask_ = false;
};

}  // namespace

Status openCaptureSource(const fs::path& dir, std::unique_ptr<FrameSource>& out) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return Status::error(ErrorCode::Io,
                         fmt::format("{}: {}", dir.string(),
                                     fs::exists(dir, ec) ? "not a folder (a capture is a folder)" : "no such folder"));
  }
  const fs::path manifestPath = dir / "capture.json";
  std::string text;
  if (Status st = readFileText(manifestPath, kMaxJsonBytes, text); !st) {
    return Status::error(st.code(), st.message() + " (a capture folder starts with capture.json; see docs/INPUTS.md)");
  }
  CaptureManifest manifest;
  if (Status st = parseCaptureManifest(text, manifestPath.string(), manifest); !st) {
    return st;
  }
  for (int i = 0; i < manifest.frames; ++i) {
    for (const char* ext : {".exr", ".json"}) {
      const fs::path p = dir / (captureFrameStem(i) + ext);
      if (!fs::is_regular_file(p, ec)) {
        return Status::error(ErrorCode::Io, fmt::format("{}: frame {} of {} is missing ({} does not exist)",
                                                        dir.string(), i, manifest.frames, p.filename().string()));
      }
    }
  }
  out = std::make_unique<CaptureSource>(dir, manifest);
  return {};
}

Status writeCapture(FrameSource& source, const CaptureWriteOptions& o) {
  if (Status st = checkFrameRange(o.width, o.height, o.frames); !st) {
    return st;
  }
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    return Status::error(ErrorCode::Io,
                         fmt::format("cannot create output folder {}: {}", o.out.string(), ec.message()));
  }
  const fs::path manifestPath = o.out / "capture.json";
  fs::remove(manifestPath, ec);  // an earlier capture's manifest must not vouch for these frames
  CaptureManifest manifest;
  manifest.width = o.width;
  manifest.height = o.height;
  manifest.frames = o.frames;
  manifest.source = fmt::format("tsao capture of {}", source.name());
  manifest.guardBand = o.band;
  if (Status st = source.setGuardBand(o.band); !st) {
    return st;
  }
  manifest.secondLayer = o.layerSeparation > 0.0f;
  if (Status st = source.setSecondLayer(o.layerSeparation); !st) {
    return st;
  }
  Progress progress(fmt::format("tsao capture: {} {}x{}", source.name(), o.width, o.height), o.frames, o.progress);
  GBuffer gb;
  auto fail = [&](const Status& st, int framesWritten) {
    const nlohmann::json failed = {
        {"format", "tsao-capture"}, {"version", 1},       {"status", "failed"}, {"error", st.message()},
        {"width", o.width},         {"height", o.height}, {"frames", o.frames}, {"frames_written", framesWritten}};
    (void)writeFileText(manifestPath, failed.dump(2) + "\n");
    return st;
  };
  for (int f = 0; f < o.frames; ++f) {
    if (Status st = source.frame(f, o.width, o.height, gb); !st) {
      return fail(st, f);
    }
    // What the effect is handed: with a band, the band's whole inputs and their camera.
    const bool banded = o.band > 0;
    const std::vector<float>& depth = banded ? gb.band.depth : gb.depth;
    const std::vector<glm::vec2>& motion = banded ? gb.band.motion : gb.motion;
    const std::vector<glm::vec3>& normals = banded ? gb.band.normals : gb.normals;
    const std::vector<std::uint8_t>& moving = banded ? gb.band.moving : gb.moving;
    const std::vector<float>& second = banded ? gb.band.secondDepth : gb.secondDepth;
    const FrameCamera& cam = banded ? gb.band.camera : gb.camera;
    const int ew = banded ? gb.band.width : o.width;
    const int eh = banded ? gb.band.height : o.height;
    const std::size_t n = depth.size();
    std::vector<float> channels[6];
    for (auto& c : channels) {
      c.resize(n);
    }
    for (std::size_t i = 0; i < n; ++i) {
      channels[0][i] = motion[i].x;
      channels[1][i] = motion[i].y;
      channels[2][i] = normals[i].x;
      channels[3][i] = normals[i].y;
      channels[4][i] = normals[i].z;
      channels[5][i] = moving[i] != 0 ? 1.0f : 0.0f;
    }
    const CaptureConventions& c = manifest.conventions;
    std::vector<ExrChannel> exr = {
        {c.depth, depth.data()}, {c.motionX, channels[0].data()}, {c.motionY, channels[1].data()}};
    if (gb.hasNormals) {
      exr.push_back({c.normalX, channels[2].data()});
      exr.push_back({c.normalY, channels[3].data()});
      exr.push_back({c.normalZ, channels[4].data()});
    }
    if (gb.hasMovingMask) {
      exr.push_back({c.moving, channels[5].data()});
    }
    if (manifest.secondLayer) {
      exr.push_back({c.secondDepth, second.data()});
    }
    const std::string stem = captureFrameStem(f);
    if (Status st = writeExr(o.out / (stem + ".exr"), ew, eh, exr); !st) {
      return fail(st, f);
    }
    CaptureCamera camera;
    camera.view = cam.view;
    camera.projection = cam.projection;
    camera.depthRange = cam.depthRange;
    camera.frameIndex = cam.frameIndex;
    camera.cut = cam.resetHistory;
    if (Status st = writeFileText(o.out / (stem + ".json"), captureCameraJson(camera)); !st) {
      return fail(st, f);
    }
    progress.update(f + 1);
  }
  progress.finish();
  return writeFileText(manifestPath, captureManifestJson(manifest));
}

}  // namespace tsao::harness
