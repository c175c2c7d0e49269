#include "harness/formats/capture_format.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include "harness/io/json_reader.h"

namespace tsao::harness {
namespace {

using nlohmann::json;

// Motion vectors longer than this (UV units: screen widths) are not motion but garbage.
constexpr float kMaxMotion = 8.0f;

const char* unitsName(CaptureConventions::MotionUnits u) {
  switch (u) {
    case CaptureConventions::MotionUnits::Pixels:
      return "pixels";
    case CaptureConventions::MotionUnits::Ndc:
      return "ndc";
    default:
      return "uv";
  }
}

json matrixJson(const glm::mat4& m) {
  json a = json::array();
  for (int i = 0; i < 16; ++i) {
    a.push_back(m[i / 4][i % 4]);
  }
  return a;
}

// The projection's far value and its distance function (as the effect derives them).
struct DepthModel {
  double c0 = 0, c1 = 1, c2 = 0;
  float farDepth = 1.0f;
  double distance(double d) const {
    const double den = c1 * d + c2;
    const double z = den == 0.0 ? std::numeric_limits<double>::infinity() : c0 / den;
    return z > 0.0 ? z : std::numeric_limits<double>::infinity();
  }
};

DepthModel depthModelOf(const glm::mat4& p, DepthRange range) {
  DepthModel m;
  const bool gl = range == DepthRange::MinusOneToOne;
  m.c0 = p[3][2];
  m.c1 = gl ? 2.0 : 1.0;
  m.c2 = static_cast<double>(p[2][2]) + (gl ? -1.0 : 0.0);
  m.farDepth = m.distance(1.0) >= m.distance(0.0) ? 1.0f : 0.0f;
  return m;
}

// The camera in tsao's conventions: column-major, right-handed, the top row at NDC y = -1.
Status convertCamera(const CaptureConventions& c, const CaptureCamera& in, const std::string& name, glm::mat4& view,
                     glm::mat4& proj) {
  view = c.rowMajor ? glm::transpose(in.view) : in.view;
  proj = c.rowMajor ? glm::transpose(in.projection) : in.projection;
  if (proj[2][3] == 1.0f) {
    // Left-handed (D3D style, looking down +Z): flip z in view space. P * S * S * V = P * V, so
    // clip coordinates, depth and motion stay exactly as the engine wrote them.
    const glm::mat4 flip = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 1.0f, -1.0f));
    view = flip * view;
    proj = proj * flip;
  }
  if (!c.ndcYDown) {
    proj = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, -1.0f, 1.0f)) * proj;
  }
  if (Status st = checkProjection(proj, "projection"); !st) {
    return st.within(name);
  }
  if (Status st = checkView(view, "view"); !st) {
    return st.within(name);
  }
  const bool reversed = depthModelOf(proj, in.depthRange).farDepth == 0.0f;
  if (in.reversedZ && *in.reversedZ != reversed) {
    return Status::error(
        ErrorCode::MalformedData,
        fmt::format("{}: reversed_z is {}, but the projection maps the far plane to depth {} ({} Z)", name,
                    *in.reversedZ ? "true" : "false", reversed ? 0 : 1, reversed ? "reversed" : "standard"));
  }
  return {};
}

// The first pixel of `values` (row by row) failing `ok`, or -1.
template <class Ok>
long long firstBad(const std::vector<float>& values, Ok ok) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!ok(values[i])) {
      return static_cast<long long>(i);
    }
  }
  return -1;
}

Status channelOf(const ExrImage& exr, const std::string& channel, const std::string& role, const std::string& name,
                 const std::vector<float>*& out) {
  const auto it = exr.channels.find(channel);
  if (it != exr.channels.end()) {
    out = &it->second;
    return {};
  }
  std::vector<std::string> present;
  for (const auto& [n, v] : exr.channels) {
    present.push_back(n);
  }
  return Status::error(
      ErrorCode::MalformedData,
      fmt::format("{}: no channel '{}' ({}); the file has: {} (capture.json's \"channels\" maps other names)", name,
                  channel, role, present.empty() ? std::string("none") : fmt::format("{}", fmt::join(present, ", "))));
}

}  // namespace

std::string captureFrameStem(int index) { return fmt::format("frame_{:04d}", index); }

Status parseCaptureManifest(std::string_view text, const std::string& name, CaptureManifest& out) {
  out = CaptureManifest();
  json j;
  if (Status st = parseJsonText(text, name, j); !st) {
    return st;
  }
  Status st;
  ObjectReader r(j, "", st);
  r.require("format");
  r.require("width");
  r.require("height");
  r.require("frames");
  const std::optional<std::string> format = r.string("format");
  if (st && *format != "tsao-capture") {
    r.fail("format", fmt::format("'{}' is not 'tsao-capture'", *format));
  }
  const long long version = r.integer("version", 1, 1).value_or(1);
  (void)version;
  const std::string status = r.string("status").value_or("complete");
  const std::string error = r.string("error").value_or("");
  (void)r.integer("frames_written", 0, 100000000);
  out.width = static_cast<int>(r.integer("width", 1, 16384).value_or(0));
  out.height = static_cast<int>(r.integer("height", 1, 16384).value_or(0));
  out.frames = static_cast<int>(r.integer("frames", 1, 1000000).value_or(0));
  out.fps = r.number("fps", 0.0, 1000.0, true).value_or(30.0);
  out.source = r.string("source").value_or("");
  out.guardBand = static_cast<int>(r.integer("guard_band", 0, 4096).value_or(0));
  out.secondLayer = r.boolean("second_layer").value_or(false);
  CaptureConventions& c = out.conventions;
  if (const json* motion = r.raw("motion"); motion != nullptr && st) {
    ObjectReader m(*motion, "motion", st);
    const std::string units = m.choice("units", {"uv", "pixels", "ndc"}).value_or("uv");
    c.motionUnits = units == "pixels" ? CaptureConventions::MotionUnits::Pixels
                    : units == "ndc"  ? CaptureConventions::MotionUnits::Ndc
                                      : CaptureConventions::MotionUnits::Uv;
    c.motionToPrevious = m.choice("points_to", {"previous", "current"}).value_or("previous") == "previous";
    c.motionYDown = m.choice("y", {"down", "up"}).value_or("down") == "down";
    c.motionHasJitter = m.boolean("includes_jitter").value_or(true);
    m.finish({"units", "points_to", "y", "includes_jitter"});
  }
  if (const json* matrices = r.raw("matrices"); matrices != nullptr && st) {
    ObjectReader m(*matrices, "matrices", st);
    c.rowMajor = m.choice("layout", {"column-major", "row-major"}).value_or("column-major") == "row-major";
    c.ndcYDown = m.choice("ndc_y_of_top_row", {"-1", "+1"}).value_or("-1") == "-1";
    m.finish({"layout", "ndc_y_of_top_row"});
  }
  c.worldNormals = r.choice("normals", {"view", "world"}).value_or("view") == "world";
  if (const json* channels = r.raw("channels"); channels != nullptr && st) {
    ObjectReader m(*channels, "channels", st);
    std::pair<const char*, std::string*> names[] = {
        {"depth", &c.depth},      {"motion_x", &c.motionX}, {"motion_y", &c.motionY}, {"normal_x", &c.normalX},
        {"normal_y", &c.normalY}, {"normal_z", &c.normalZ}, {"moving", &c.moving},    {"second_depth", &c.secondDepth}};
    for (auto& [key, slot] : names) {
      if (auto v = m.string(key)) {
        if (v->empty()) {
          m.fail(m.where(key), "a channel name must not be empty");
        }
        *slot = *v;
      }
    }
    m.finish({"depth", "motion_x", "motion_y", "normal_x", "normal_y", "normal_z", "moving", "second_depth"});
  }
  r.finish({"format", "version", "status", "error", "frames_written", "width", "height", "guard_band", "second_layer",
            "frames", "fps", "source", "motion", "matrices", "normals", "channels"});
  if (!st) {
    return st.within(name);
  }
  if (status != "complete") {
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: the capture is not complete (status '{}'{}); re-run `tsao capture`", name,
                                     status, error.empty() ? "" : ": " + error));
  }
  return {};
}

std::string captureManifestJson(const CaptureManifest& m) {
  const CaptureConventions& c = m.conventions;
  json j = {{"format", "tsao-capture"},
            {"version", 1},
            {"status", "complete"},
            {"source", m.source},
            {"width", m.width},
            {"height", m.height},
            {"frames", m.frames},
            {"guard_band", m.guardBand},
            {"second_layer", m.secondLayer},
            {"fps", m.fps},
            {"motion",
             {{"units", unitsName(c.motionUnits)},
              {"points_to", c.motionToPrevious ? "previous" : "current"},
              {"y", c.motionYDown ? "down" : "up"},
              {"includes_jitter", c.motionHasJitter}}},
            {"matrices",
             {{"layout", c.rowMajor ? "row-major" : "column-major"}, {"ndc_y_of_top_row", c.ndcYDown ? "-1" : "+1"}}},
            {"normals", c.worldNormals ? "world" : "view"},
            {"channels",
             {{"depth", c.depth},
              {"motion_x", c.motionX},
              {"motion_y", c.motionY},
              {"normal_x", c.normalX},
              {"normal_y", c.normalY},
              {"normal_z", c.normalZ},
              {"moving", c.moving},
              {"second_depth", c.secondDepth}}}};
  return j.dump(2) + "\n";
}

Status parseCaptureCamera(std::string_view text, const std::string& name, CaptureCamera& out) {
  out = CaptureCamera();
  json j;
  if (Status st = parseJsonText(text, name, j); !st) {
    return st;
  }
  Status st;
  ObjectReader r(j, "", st);
  r.require("frame");
  r.require("view");
  r.require("projection");
  out.frameIndex = static_cast<std::uint64_t>(r.integer("frame", 0, std::numeric_limits<long long>::max()).value_or(0));
  out.view = r.mat4("view").value_or(out.view);
  out.projection = r.mat4("projection").value_or(out.projection);
  out.depthRange = r.choice("depth_range", {"zero-to-one", "minus-one-to-one"}).value_or("zero-to-one") == "zero-to-one"
                       ? DepthRange::ZeroToOne
                       : DepthRange::MinusOneToOne;
  out.reversedZ = r.boolean("reversed_z");
  out.cut = r.boolean("cut").value_or(false);
  out.jitterPixels = r.vec2("jitter_pixels", 64.0).value_or(glm::vec2(0.0f));
  r.finish({"frame", "view", "projection", "depth_range", "reversed_z", "cut", "jitter_pixels"});
  if (!st) {
    return st.within(name);
  }
  return {};
}

std::string captureCameraJson(const CaptureCamera& c) {
  json j = {{"frame", c.frameIndex},
            {"view", matrixJson(c.view)},
            {"projection", matrixJson(c.projection)},
            {"depth_range", c.depthRange == DepthRange::ZeroToOne ? "zero-to-one" : "minus-one-to-one"},
            {"cut", c.cut},
            {"jitter_pixels", {c.jitterPixels.x, c.jitterPixels.y}}};
  if (c.reversedZ) {
    j["reversed_z"] = *c.reversedZ;
  }
  return j.dump(2) + "\n";
}

namespace {

// Pixel `i` of a `w`-wide image, as "(x, y)" for messages.
std::string pixelName(long long i, int w) { return fmt::format("({}, {})", i % w, i / w); }

// Motion in tsao's convention: UV units, to the previous frame, +y down, jitter included.
Status decodeMotion(const CaptureConventions& c, const std::vector<float>& mxs, const std::vector<float>& mys,
                    const std::string& name, const CaptureCamera& camera, const CaptureCamera* previous, GBuffer& out) {
  const int w = out.width;
  const int h = out.height;
  const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const std::vector<float>* mx = &mxs;
  const std::vector<float>* my = &mys;
  const glm::vec2 unit = c.motionUnits == CaptureConventions::MotionUnits::Pixels
                             ? glm::vec2(1.0f / static_cast<float>(w), 1.0f / static_cast<float>(h))
                         : c.motionUnits == CaptureConventions::MotionUnits::Ndc ? glm::vec2(0.5f)
                                                                                 : glm::vec2(1.0f);
  const glm::vec2 sign((c.motionToPrevious ? 1.0f : -1.0f),
                       (c.motionToPrevious ? 1.0f : -1.0f) * (c.motionYDown ? 1.0f : -1.0f));
  glm::vec2 jitter(0.0f);
  if (!c.motionHasJitter && previous != nullptr) {
    jitter = (previous->jitterPixels - camera.jitterPixels) / glm::vec2(static_cast<float>(w), static_cast<float>(h));
  }
  out.motion.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec2 m = glm::vec2((*mx)[i], (*my)[i]) * unit * sign + jitter;
    if (!std::isfinite(m.x) || !std::isfinite(m.y) || std::abs(m.x) > kMaxMotion || std::abs(m.y) > kMaxMotion) {
      return Status::error(
          ErrorCode::MalformedData,
          fmt::format(
              "{}: channels {}/{}, pixel {} hold ({}, {}): motion must be finite and within {} screens (as {} units)",
              name, c.motionX, c.motionY, pixelName(static_cast<long long>(i), w), (*mx)[i], (*my)[i], kMaxMotion,
              unitsName(c.motionUnits)));
    }
    out.motion[i] = m;
  }

  return {};
}

// The moving mask, where the capture has one (> 0.5: moving).
Status decodeMovingMask(const CaptureConventions& c, const ExrImage& exr, const std::string& name, GBuffer& out) {
  const int w = out.width;
  const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(out.height);
  const std::vector<float>* moving = nullptr;
  out.hasMovingMask = exr.channels.count(c.moving) > 0;
  out.moving.assign(n, 0);
  if (out.hasMovingMask) {
    moving = &exr.channels.at(c.moving);
    if (long long i = firstBad(*moving, [](float v) { return std::isfinite(v); }); i >= 0) {
      return Status::error(ErrorCode::MalformedData,
                           fmt::format("{}: channel {}, pixel {} is not finite", name, c.moving, pixelName(i, w)));
    }
    for (std::size_t i = 0; i < n; ++i) {
      out.moving[i] = (*moving)[i] > 0.5f ? 1 : 0;
    }
  }

  return {};
}

// Camera distance and world position of every pixel, for the metrics' masks.
void reconstructPositions(const glm::mat4& view, const glm::mat4& proj, DepthRange depthRange, GBuffer& out) {
  const int w = out.width;
  const int h = out.height;
  const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const DepthModel model = depthModelOf(proj, depthRange);
  const glm::mat4 invView = glm::inverse(view);
  out.viewDepth.assign(n, 0.0f);
  out.position.assign(n, glm::vec3(0.0f));
  out.object.assign(n, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      const double z = model.distance(out.depth[i]);
      if (out.depth[i] == model.farDepth || !std::isfinite(z)) {
        continue;
      }
      const glm::vec2 ndc((static_cast<float>(x) + 0.5f) / static_cast<float>(w) * 2.0f - 1.0f,
                          (static_cast<float>(y) + 0.5f) / static_cast<float>(h) * 2.0f - 1.0f);
      out.viewDepth[i] = static_cast<float>(z);
      out.position[i] = glm::vec3(invView * glm::vec4(viewDirection(ndc, proj) * static_cast<float>(z), 1.0f));
      out.object[i] = out.moving[i];
    }
  }
}

// Normals in view space, where the capture has all three channels (world-space ones turned).
Status decodeNormals(const CaptureConventions& c, const ExrImage& exr, const std::string& name, const glm::mat4& view,
                     GBuffer& out) {
  const int w = out.width;
  const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(out.height);
  const int normalChannels =
      static_cast<int>(exr.channels.count(c.normalX) + exr.channels.count(c.normalY) + exr.channels.count(c.normalZ));
  if (normalChannels != 0 && normalChannels != 3) {
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: normals need all three channels {}, {}, {}; the file has {} of them", name,
                                     c.normalX, c.normalY, c.normalZ, normalChannels));
  }
  out.hasNormals = normalChannels == 3;
  out.normals.assign(n, glm::vec3(0.0f, 0.0f, 1.0f));
  if (out.hasNormals) {
    const auto& nx = exr.channels.at(c.normalX);
    const auto& ny = exr.channels.at(c.normalY);
    const auto& nz = exr.channels.at(c.normalZ);
    const glm::mat3 toView(view);
    for (std::size_t i = 0; i < n; ++i) {
      if (out.viewDepth[i] <= 0.0f) {
        continue;  // background: engines often write zeros there
      }
      glm::vec3 v(nx[i], ny[i], nz[i]);
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
        return Status::error(ErrorCode::MalformedData, fmt::format("{}: normal channels, pixel {} are not finite", name,
                                                                   pixelName(static_cast<long long>(i), w)));
      }
      if (c.worldNormals) {
        v = toView * v;
      }
      // Unit normals pass through bit for bit; others (quantized, world-space) are normalized.
      const float len = glm::length(v);
      if (!(len > 0.0f)) {
        return Status::error(ErrorCode::MalformedData, fmt::format("{}: normal channels, pixel {} hold a zero vector",
                                                                   name, pixelName(static_cast<long long>(i), w)));
      }
      out.normals[i] = std::abs(len - 1.0f) <= 1e-4f ? v : v / len;
    }
  }

  return {};
}

}  // namespace

void splitGuardBand(GBuffer& padded, int band, GBuffer& out) {
  const int w = padded.width - 2 * band;
  const int h = padded.height - 2 * band;
  auto crop = [&](const auto& from, auto& to) {
    to.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y) {
      const auto row = from.begin() + static_cast<std::ptrdiff_t>(y + band) * padded.width + band;
      std::copy(row, row + w, to.begin() + static_cast<std::ptrdiff_t>(y) * w);
    }
  };
  out = GBuffer();
  out.width = w;
  out.height = h;
  out.hasNormals = padded.hasNormals;
  out.hasMovingMask = padded.hasMovingMask;
  crop(padded.depth, out.depth);
  crop(padded.motion, out.motion);
  crop(padded.moving, out.moving);
  crop(padded.normals, out.normals);
  crop(padded.viewDepth, out.viewDepth);
  crop(padded.position, out.position);
  crop(padded.object, out.object);
  if (!padded.secondDepth.empty()) {
    crop(padded.secondDepth, out.secondDepth);
  }
  const glm::vec2 toOutputUv(static_cast<float>(padded.width) / static_cast<float>(w),
                             static_cast<float>(padded.height) / static_cast<float>(h));
  for (glm::vec2& m : out.motion) {
    m *= toOutputUv;
  }
  GBuffer::Band& b = out.band;
  b.width = padded.width;
  b.height = padded.height;
  b.rect = guardBandRect(w, h, band);
  b.camera = padded.camera;
  out.camera = padded.camera;
  out.camera.projection = outputProjection(padded.camera.projection, b.rect, b.width, b.height);
  out.camera.prevProjection = outputProjection(padded.camera.prevProjection, b.rect, b.width, b.height);
  b.depth = std::move(padded.depth);
  b.motion = std::move(padded.motion);
  b.moving = std::move(padded.moving);
  b.normals = std::move(padded.normals);
  b.secondDepth = std::move(padded.secondDepth);
}

Status decodeCaptureFrame(const CaptureManifest& manifest, const ExrImage& exr, const std::string& name,
                          const CaptureCamera& camera, const std::string& cameraName, const CaptureCamera* previous,
                          GBuffer& out) {
  const CaptureConventions& c = manifest.conventions;
  if (exr.width != manifest.width || exr.height != manifest.height) {
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: the image is {}x{}, but the capture is {}x{} (every frame must have the "
                                     "capture's size)",
                                     name, exr.width, exr.height, manifest.width, manifest.height));
  }
  const int w = exr.width;
  const int h = exr.height;

  glm::mat4 view;
  glm::mat4 proj;
  if (Status st = convertCamera(c, camera, cameraName, view, proj); !st) {
    return st;
  }
  glm::mat4 prevView = view;
  glm::mat4 prevProj = proj;
  if (previous != nullptr) {
    if (Status st = convertCamera(c, *previous, cameraName + " (previous frame's camera)", prevView, prevProj); !st) {
      return st;
    }
  }

  const std::vector<float>* depth = nullptr;
  const std::vector<float>* mx = nullptr;
  const std::vector<float>* my = nullptr;
  if (Status st = channelOf(exr, c.depth, "hardware depth", name, depth); !st) {
    return st;
  }
  if (Status st = channelOf(exr, c.motionX, "motion x", name, mx); !st) {
    return st;
  }
  if (Status st = channelOf(exr, c.motionY, "motion y", name, my); !st) {
    return st;
  }
  if (long long i = firstBad(*depth, [](float d) { return d >= 0.0f && d <= 1.0f; }); i >= 0) {
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: channel {}, pixel {} holds {}; hardware depth must be finite and in [0, 1]",
                                     name, c.depth, pixelName(i, w), (*depth)[static_cast<std::size_t>(i)]));
  }

  out = GBuffer();
  out.width = w;
  out.height = h;
  out.camera.view = view;
  out.camera.projection = proj;
  out.camera.prevView = prevView;
  out.camera.prevProjection = prevProj;
  out.camera.frameIndex = camera.frameIndex;
  out.camera.resetHistory = previous == nullptr;
  out.camera.depthRange = camera.depthRange;
  out.depth = *depth;

  if (Status st = decodeMotion(c, *mx, *my, name, camera, previous, out); !st) {
    return st;
  }
  if (Status st = decodeMovingMask(c, exr, name, out); !st) {
    return st;
  }
  if (manifest.secondLayer) {  // the second depth layer, checked as the depth is
    const std::vector<float>* second = nullptr;
    if (Status st = channelOf(exr, c.secondDepth, "second depth layer", name, second); !st) {
      return st;
    }
    if (long long i = firstBad(*second, [](float d) { return d >= 0.0f && d <= 1.0f; }); i >= 0) {
      return Status::error(ErrorCode::MalformedData,
                           fmt::format("{}: channel {}, pixel {} holds {}; hardware depth must be finite and in [0, 1]",
                                       name, c.secondDepth, pixelName(i, w), (*second)[static_cast<std::size_t>(i)]));
    }
    out.secondDepth = *second;
  }
  reconstructPositions(view, proj, camera.depthRange, out);
  if (Status st = decodeNormals(c, exr, name, view, out); !st) {
    return st;
  }
  return {};
}

}  // namespace tsao::harness
