#include "harness/run/run_outputs.h"
#include "harness/io/file_bytes.h"

#include <algorithm>
#include <system_error>

#include <fmt/format.h>
#include <tbb/task_group.h>

#include "harness/io/exr_io.h"
#include "harness/io/image_io.h"
#include "harness/run/report_html.h"

namespace tsao::harness {
namespace {

namespace fs = std::filesystem;

// The folders of per-frame images, and what each holds (also listed in report.json).
struct ImageFolder {
  const char* name;
  const char* meaning;
};
constexpr ImageFolder kFolders[] = {
    {"ao", "output AO (1 = unoccluded)"},
    {"raw", "raw single-frame AO, before temporal accumulation and blur"},
    {"reference", "converged screen-space reference"},
    {"sim_depth",
     "disocclusion term of the similarity (temporalFilter=accumulate: the history footprint's valid share)"},
    {"sim_velocity",
     "velocity term of the similarity (accumulate: the share of its half-width the clamp moved the history)"},
    {"sim_samples", "dangerous-samples term (smoothed)"},
    {"sim_combined", "combined similarity: the history weight (accumulate: n / (n + 1) for a history of n frames)"},
    {"moving", "moving bit"},
    {"mip", "mean mip level of the taps (black 0, white = last level)"},
    {"truth", "ray-traced obscurance (frames with ground truth only)"},
};
constexpr ImageFolder kExrFolder = {"ao_exr", "output AO as 32-bit float EXR, channel Y (1 = unoccluded)"};

// The reports a finished run writes; an earlier run's copies go at the start.
constexpr const char* kReports[] = {"report.json", "compare.json", "report.html"};

Status writeJson(const fs::path& path, const nlohmann::json& j) { return writeFileText(path, j.dump(2) + "\n"); }

// Lambert shading of the G-buffer's normals under one light, times the AO: what the effect
// looks like in a scene.
Image shade(const GBuffer& gb, const Image& ao) {
  Image out;
  out.resize(gb.width, gb.height);
  const glm::vec3 light = glm::normalize(glm::vec3(0.35f, 0.75f, 0.55f));  // view space
  for (std::size_t i = 0; i < out.pixels.size(); ++i) {
    if (gb.viewDepth[i] <= 0.0f) {
      out.pixels[i] = 0.85f;
      continue;
    }
    const float lambert = std::max(0.0f, glm::dot(gb.normals[i], light));
    out.pixels[i] = ao.pixels[i] * (0.3f + 0.6f * lambert);
  }
  return out;
}

// Mean screen speed (pixels a frame) of the static surfaces: how fast the camera moves the view.
double staticSpeed(const GBuffer& gb) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < gb.motion.size(); ++i) {
    if (gb.viewDepth[i] > 0.0f && gb.moving[i] == 0) {
      sum += glm::length(gb.motion[i] * glm::vec2(static_cast<float>(gb.width), static_cast<float>(gb.height)));
      ++count;
    }
  }
  return count == 0 ? 0.0 : sum / static_cast<double>(count);
}

// The window of `size` pixels, on a grid of half-window steps over a width x height image,
// whose sum of score(i) over its pixels i is the largest; (-1, -1) when every sum is 0.
template <class Score>
glm::ivec2 worstWindow(int width, int height, glm::ivec2 size, Score score) {
  glm::ivec2 best(-1);
  double bestSum = 0.0;
  const int stepX = std::max(1, size.x / 2);
  const int stepY = std::max(1, size.y / 2);
  for (int y0 = 0; y0 + size.y <= height; y0 += stepY) {
    for (int x0 = 0; x0 + size.x <= width; x0 += stepX) {
      double sum = 0.0;
      for (int y = y0; y < y0 + size.y; ++y) {
        for (int x = x0; x < x0 + size.x; ++x) {
          sum += score(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x));
        }
      }
      if (sum > bestSum) {
        bestSum = sum;
        best = glm::ivec2(x0, y0);
      }
    }
  }
  return best;
}

// The window of `src` at `at`, `size` pixels, scaled up kCropScale times (nearest texel).
constexpr int kCropScale = 4;
Image cropScaled(const Image& src, glm::ivec2 at, glm::ivec2 size) {
  Image out;
  out.resize(size.x * kCropScale, size.y * kCropScale);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      out.at(x, y) = src.at(at.x + x / kCropScale, at.y + y / kCropScale);
    }
  }
  return out;
}

}  // namespace

void RunOutputs::motionCrops() {
  MotionStills& m = motion_;
  const int w = m.ao.width;
  const int h = m.ao.height;
  const glm::ivec2 size(std::max(8, w / 8), std::max(8, h / 8));
  if (w < size.x || h < size.y) {
    return;
  }
  // The worst contact shadow: where the output is furthest from the reference, weighted by how
  // dark the reference is there. The thinnest rail: the most pixels behind thin occluders.
  m.contactAt = worstWindow(w, h, size, [&m](std::size_t i) {
    return static_cast<double>(std::abs(m.ao.pixels[i] - m.reference.pixels[i])) * (1.0 - m.reference.pixels[i]);
  });
  m.railAt = m.thin.size() == m.ao.pixels.size()
                 ? worstWindow(w, h, size, [&m](std::size_t i) { return static_cast<double>(m.thin[i]); })
                 : glm::ivec2(-1);
  for (auto [at, crops] : {std::pair{m.contactAt, &m.contactCrops}, std::pair{m.railAt, &m.railCrops}}) {
    if (at.x >= 0) {
      *crops = {cropScaled(m.ao, at, size), cropScaled(m.reference, at, size), cropScaled(m.truth, at, size)};
    }
  }
}

RunOutputs::RunOutputs(const RunOptions& options) : o_(options) {}

nlohmann::json RunOutputs::folders() const {
  nlohmann::json folders = nlohmann::json::object();
  if (o_.writeImages) {
    for (const ImageFolder& f : kFolders) {
      folders[f.name] = f.meaning;
    }
  }
  if (o_.writeExr) {
    folders[kExrFolder.name] = kExrFolder.meaning;
  }
  return folders;
}

Status RunOutputs::begin() {
  std::error_code ec;
  fs::create_directories(o_.out, ec);
  if (ec) {
    return Status::error(ErrorCode::Io,
                         fmt::format("cannot create output folder {}: {}", o_.out.string(), ec.message()));
  }
  for (const char* name : kReports) {
    fs::remove(o_.out / name, ec);
    if (ec) {
      return Status::error(ErrorCode::Io, fmt::format("cannot replace {}: {}", (o_.out / name).string(), ec.message()));
    }
  }
  std::vector<const char*> names;
  if (o_.writeImages) {
    for (const ImageFolder& f : kFolders) {
      names.push_back(f.name);
    }
  }
  if (o_.writeExr) {
    names.push_back(kExrFolder.name);
  }
  for (const char* name : names) {
    fs::create_directories(o_.out / name, ec);
    if (ec) {
      return Status::error(ErrorCode::Io, fmt::format("cannot create {}: {}", (o_.out / name).string(), ec.message()));
    }
  }
  return {};
}

Status RunOutputs::frame(const GBuffer& gb, const CpuFrameResult& r, const RunMetrics& metrics) {
  const int f = metrics.frame();
  const Image& reference = metrics.reference();
  const int animStep = std::max(1, (o_.width + 319) / 320);  // strips of at most 320 px a panel
  animation_.push_back(greyStrip({&r.rawAo, &r.ao, &reference}, animStep, animationWidth_, animationHeight_));
  // Stills: of the frames with history (not a cut, so the similarity views show something), a
  // reference and ground truth (or the last, without truth), from the first scored frame on,
  // the one that shows the most of the moving objects.
  std::size_t movingPixels = 0;
  for (std::uint8_t m : gb.moving) {
    movingPixels += m;
  }
  const bool last = f == o_.frames - 1;
  const bool withHistory = !gb.camera.resetHistory;
  const bool candidate = metrics.scored() && (metrics.tracesTruth() ? metrics.traced() : last) &&
                         (f >= metrics.firstScored() || last) && (withHistory || stills_.frame < 0);
  const bool better = stills_.frame < 0 || (withHistory && !stills_.withHistory) ||
                      (withHistory == stills_.withHistory && movingPixels > stills_.moving);
  if (candidate && better) {
    stills_.withHistory = withHistory;
    stills_.frame = f;
    stills_.moving = movingPixels;
    stills_.shaded = shade(gb, r.ao);
    stills_.raw = r.rawAo;
    stills_.ao = r.ao;
    stills_.reference = reference;
    stills_.truth = metrics.traced() ? metrics.truth().obscurance : Image();
    stills_.truthVisibility = metrics.traced() ? metrics.truth().visibility : Image();
    stills_.error = absoluteDifference(r.ao, reference);
    stills_.simDepth = r.depthSimilarity;
    stills_.simVelocity = r.velocitySimilarity;
    stills_.simSamples = r.samplesSimilarity;
    stills_.simCombined = r.similarity;
    stills_.moving_ = r.moving;
    stills_.historyLength = r.historyFrames;
    for (float& v : stills_.historyLength.pixels) {
      v = std::clamp((v - 1.0f) / 16.0f, 0.0f, 1.0f);  // the count includes this frame
    }
  }
  if (metrics.scored() && metrics.traced() && withHistory && f >= metrics.firstScored()) {
    const double speed = staticSpeed(gb);
    if (speed > motion_.speed) {
      motion_.frame = f;
      motion_.speed = speed;
      motion_.ao = r.ao;
      motion_.reference = reference;
      motion_.truth = metrics.truth().obscurance;
      motion_.error = absoluteDifference(r.ao, reference);
      motion_.thin = metrics.truth().behindThin;
    }
  }
  const std::string stem = fmt::format("frame_{:04d}", f);
  if (o_.writeExr) {
    if (Status st =
            writeExr(o_.out / kExrFolder.name / (stem + ".exr"), r.ao.width, r.ao.height, {{"Y", r.ao.pixels.data()}});
        !st) {
      return st;
    }
  }
  if (!o_.writeImages) {
    return {};
  }
  const float mipMax = static_cast<float>(std::max(1, runConfigs(o_).front().settings.mipLevels - 1));
  const std::pair<const Image*, float> images[] = {{&r.ao, 1.0f},
                                                   {&r.rawAo, 1.0f},
                                                   {metrics.scored() ? &reference : nullptr, 1.0f},
                                                   {&r.depthSimilarity, 1.0f},
                                                   {&r.velocitySimilarity, 1.0f},
                                                   {&r.samplesSimilarity, 1.0f},
                                                   {&r.similarity, 1.0f},
                                                   {&r.moving, 1.0f},
                                                   {&r.mipLevel, mipMax},
                                                   {metrics.traced() ? &metrics.truth().obscurance : nullptr, 1.0f}};
  std::vector<Status> results(std::size(images));
  tbb::task_group tasks;
  for (std::size_t i = 0; i < std::size(images); ++i) {
    if (images[i].first == nullptr) {
      continue;
    }
    tasks.run([&, i] {
      results[i] = writeGreyPng(o_.out / kFolders[i].name / (stem + ".png"), *images[i].first, 0.0f, images[i].second);
    });
  }
  tasks.wait();
  for (const Status& st : results) {
    if (!st) {
      return st;
    }
  }
  if (last) {
    return writeGreyPng(o_.out / "preview.png", sideBySide({&r.rawAo, &r.ao, &reference}, 4));
  }
  return {};
}

Status RunOutputs::finish(const nlohmann::json& report, const nlohmann::json& comparison) {
  // compare.json and report.html first: report.json, written last, marks the run complete.
  if (Status st = writeJson(o_.out / "compare.json", comparison); !st) {
    return st;
  }
  if (o_.writeHtml) {
    ReportPage page;
    page.comparison = &comparison;
    const bool truth = !stills_.truth.pixels.empty();
    page.stills = {{"shaded scene (AO applied)", &stills_.shaded, false},
                   {"raw AO (this frame)", &stills_.raw, false},
                   {"output AO", &stills_.ao, false},
                   {"converged reference", &stills_.reference, false},
                   {"ray-traced obscurance", truth ? &stills_.truth : nullptr, false},
                   {"ray-traced visibility", truth ? &stills_.truthVisibility : nullptr, false},
                   {"|output - reference| (0 to 0.25)", &stills_.error, true}};
    const bool accumulate = runConfigs(o_).front().settings.temporalFilter == TemporalFilter::Accumulate;
    page.debugViews = {{accumulate ? "history footprint (valid share of its bilinear weights)" : "disocclusion term",
                        &stills_.simDepth, false},
                       {accumulate ? "clamp (share of its half-width the clamp moved the history)" : "velocity term",
                        &stills_.simVelocity, false},
                       {"dangerous-samples term", &stills_.simSamples, false},
                       {accumulate ? "history weight n / (n + 1)" : "combined similarity (history weight)",
                        &stills_.simCombined, false},
                       {"moving bit", &stills_.moving_, false},
                       {"history length (0 to 16 frames: where it is short, historyFixStride widens the blur)",
                        &stills_.historyLength, false}};
    page.stillFrame = stills_.frame;
    if (motion_.frame >= 0 && motion_.speed >= 0.5) {  // a still camera has no such frame
      page.motionFrame = motion_.frame;
      page.motionSpeed = motion_.speed;
      page.motionStills = {{"output AO", &motion_.ao, false},
                           {"converged reference", &motion_.reference, false},
                           {"ray-traced obscurance", &motion_.truth, false},
                           {"|output - reference| (0 to 0.25)", &motion_.error, true}};
      motionCrops();
      const char* what[] = {"output", "converged reference", "ray-traced obscurance"};
      for (auto [at, crops, name] : {std::tuple{motion_.contactAt, &motion_.contactCrops, "worst contact shadow"},
                                     std::tuple{motion_.railAt, &motion_.railCrops, "thinnest rail"}}) {
        for (std::size_t c = 0; at.x >= 0 && c < crops->size(); ++c) {
          page.motionStills.push_back(
              {fmt::format("{} at ({}, {}), {}x: {}", name, at.x, at.y, kCropScale, what[c]), &(*crops)[c], false});
        }
      }
    }
    page.animation = &animation_;
    page.animationWidth = animationWidth_;
    page.animationHeight = animationHeight_;
    page.animationCaption = "raw AO | output AO | converged reference, every frame, 30 fps";
    if (Status st = writeReportHtml(o_.out / "report.html", page); !st) {
      return st;
    }
  }
  return writeJson(o_.out / "report.json", report);
}

void RunOutputs::failed(const Status& error, int framesDone, const nlohmann::json& runFields) {
  std::error_code ec;
  for (const char* name : kReports) {
    fs::remove(o_.out / name, ec);
  }
  nlohmann::json j = runFields;
  j["status"] = "failed";
  j["error"] = error.message();
  j["error_code"] = errorCodeName(error.code());
  j["frames_completed"] = framesDone;
  (void)writeJson(o_.out / "report.json", j);
}

}  // namespace tsao::harness
