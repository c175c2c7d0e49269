#include "harness/sequence_runner.h"

#include <algorithm>
#include <fstream>
#include <system_error>

#include <fmt/format.h>
#include <tbb/task_group.h>

#include "harness/image_io.h"
#include "harness/metrics.h"
#include "harness/progress.h"
#include "harness/scene.h"
#include "tsao/cpu.h"
#ifdef TSAO_HAS_VULKAN
#include "harness/vulkan_device.h"
#include "harness/vulkan_effect.h"
#endif

namespace tsao::harness {
namespace {

// Runs the chosen backend on a G-buffer; result() has the CPU result's shape for either.
class BackendRunner {
 public:
  Status init(const RunOptions& o) {
    options_ = &o;
    if (o.backend == "cpu") {
      return {};
    }
#ifdef TSAO_HAS_VULKAN
    VulkanDeviceOptions vo;
    vo.validation = o.validation;
    vo.deviceIndex = o.device;
    if (Status st = VulkanDevice::create(vo, device_); !st) {
      return st;
    }
    deviceName_ = device_->deviceName();
    return VulkanEffect::create(*device_, vulkan_);
#else
    return Status::error("this build of tsao has no Vulkan backend (configure with -DTSAO_VULKAN=ON)");
#endif
  }

  // Renders one frame; `timed` tells whether result().times holds measured times.
  Status render(const GBuffer& gb, bool& timed) {
    const RunOptions& o = *options_;
    if (o.backend == "cpu") {
      timed = true;
      return cpu_.render(o.settings, gb.inputs(o.inputNormals, o.movingMask));
    }
#ifdef TSAO_HAS_VULKAN
    if (Status st = vulkan_->render(o.settings, gb, o.inputNormals, o.movingMask, vk_); !st) {
      return st;
    }
    if (o.validation && !device_->validationMessages().empty()) {
      return Status::error("Vulkan validation: " + device_->validationMessages().front());
    }
    CpuFrameResult& r = asCpu_;
    r.ao = vk_.ao;
    r.rawAo = vk_.rawAo;
    r.depthSimilarity = vk_.depthSimilarity;
    r.velocitySimilarity = vk_.velocitySimilarity;
    r.samplesSimilarity = vk_.samplesSimilarity;
    r.similarity = vk_.similarity;
    r.movingTaps = vk_.movingTaps;
    r.mipLevel = vk_.mipLevel;
    r.moving = vk_.csz;
    for (float& v : r.moving.pixels) {
      v = v < 0.0f ? 1.0f : 0.0f;
    }
    r.historyUsed = !gb.camera.resetHistory;
    // GPU times and counted taps arrive a frame late; the newest ready frame's are reported.
    timed = vk_.haveTimes && vk_.times.frameIndex != lastTimed_;
    if (timed) {
      lastTimed_ = vk_.times.frameIndex;
      r.times = vk_.times.passes;
      r.tapsPerPixel = vk_.times.tapsPerPixel;
    }
    return {};
#else
    return Status::error("no Vulkan backend in this build");
#endif
  }

  const CpuFrameResult& result() const { return options_->backend == "cpu" ? cpu_.result() : asCpu_; }
  const std::string& deviceName() const { return deviceName_; }

 private:
  const RunOptions* options_ = nullptr;
  CpuEffect cpu_;
  CpuFrameResult asCpu_;
  std::string deviceName_ = "cpu";
  std::uint64_t lastTimed_ = ~0ull;
#ifdef TSAO_HAS_VULKAN
  std::unique_ptr<VulkanDevice> device_;
  std::unique_ptr<VulkanEffect> vulkan_;
  VulkanFrameResult vk_;
#endif
};

// The folders of per-frame images, and what each holds (also listed in report.json).
struct ImageFolder {
  const char* name;
  const char* meaning;
};
constexpr ImageFolder kFolders[] = {
    {"ao", "output AO (1 = unoccluded)"},
    {"raw", "raw single-frame AO, before temporal accumulation and blur"},
    {"reference", "converged screen-space reference"},
    {"sim_depth", "disocclusion term of the similarity"},
    {"sim_velocity", "velocity term of the similarity"},
    {"sim_samples", "dangerous-samples term (smoothed)"},
    {"sim_combined", "combined similarity: the history weight"},
    {"moving", "moving bit"},
    {"mip", "mean mip level of the taps (black 0, white = last level)"},
};

double mean(const std::vector<double>& v) {
  if (v.empty()) {
    return 0.0;
  }
  double s = 0.0;
  for (double x : v) {
    s += x;
  }
  return s / static_cast<double>(v.size());
}

nlohmann::json passTimes(const PassTimes& t) {
  return {{"validate", t.validate}, {"csz", t.csz}, {"mips", t.mips}, {"ao", t.ao},
          {"temporal", t.temporal}, {"blur", t.blur}};
}

// Side-by-side preview: raw | output | reference, grey, with white gaps.
Status writePreview(const std::filesystem::path& path, const Image& raw, const Image& ao, const Image& ref) {
  const int gap = 4;
  Image sheet;
  sheet.resize(3 * ao.width + 2 * gap, ao.height);
  std::fill(sheet.pixels.begin(), sheet.pixels.end(), 1.0f);
  const Image* parts[] = {&raw, &ao, &ref};
  for (int p = 0; p < 3; ++p) {
    for (int y = 0; y < ao.height; ++y) {
      for (int x = 0; x < ao.width; ++x) {
        sheet.at(p * (ao.width + gap) + x, y) = parts[p]->at(x, y);
      }
    }
  }
  return writeGreyPng(path, sheet);
}

}  // namespace

nlohmann::json settingsJson(const Settings& settings) {
  nlohmann::json j = nlohmann::json::object();
  for (const SettingInfo& info : settingsTable()) {
    std::string v = getSetting(settings, info.name);
    if (info.isBool) {
      j[std::string(info.name)] = v == "true";
    } else if (!info.choices.empty()) {
      j[std::string(info.name)] = v;
    } else {
      j[std::string(info.name)] = std::stod(v);
    }
  }
  return j;
}

Status checkRunOptions(const RunOptions& o) {
  auto names = builtinSceneNames();
  if (std::find(names.begin(), names.end(), o.scene) == names.end()) {
    return Status::error(fmt::format("scene '{}' is not a built-in scene (known: {})", o.scene, fmt::join(names, ", ")));
  }
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192) {
    return Status::error(fmt::format("size {}x{}: width and height must be in [16, 8192]", o.width, o.height));
  }
  if (o.frames < 1 || o.frames > 100000) {
    return Status::error(fmt::format("frames {}: must be in [1, 100000]", o.frames));
  }
#ifdef TSAO_HAS_VULKAN
  const char* available = "cpu, vulkan";
  const bool known = o.backend == "cpu" || o.backend == "vulkan";
#else
  const char* available = "cpu";
  const bool known = o.backend == "cpu";
#endif
  if (!known) {
    return Status::error(fmt::format("backend '{}' is not available (available: {})", o.backend, available));
  }
  if (o.referenceTaps < 16 || o.referenceTaps > 4096) {
    return Status::error(fmt::format("reference taps {}: must be in [16, 4096]", o.referenceTaps));
  }
  if (o.referenceEvery < 1 || o.referenceEvery > 1000) {
    return Status::error(fmt::format("reference every {} frames: must be in [1, 1000]", o.referenceEvery));
  }
  if (o.out.empty()) {
    return Status::error("no output folder given");
  }
  return o.settings.validate();
}

Status runSequence(const RunOptions& o, nlohmann::json& report) {
  if (Status st = checkRunOptions(o); !st) {
    return st;
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) {
    return Status::error(fmt::format("cannot create output folder {}: {}", o.out.string(), ec.message()));
  }
  if (o.writeImages) {
    for (const ImageFolder& f : kFolders) {
      std::filesystem::create_directories(o.out / f.name, ec);
      if (ec) {
        return Status::error(fmt::format("cannot create {}: {}", (o.out / f.name).string(), ec.message()));
      }
    }
  }

  const Scene scene = builtinScene();
  GBufferSource source(scene, o.depth);
  BackendRunner effect;
  if (Status st = effect.init(o); !st) {
    return st;
  }
  GBuffer gb;
  Image reference;
  Progress progress(fmt::format("tsao: {} {}x{}", o.scene, o.width, o.height), o.frames, o.progress);

  nlohmann::json perFrame = nlohmann::json::array();
  std::vector<double> rmseOut, rmseRaw, msFrame, taps;
  PassTimes passSum;
  int timedFrames = 0;
  const int firstScored = o.frames > 8 ? 8 : 0;
  for (int f = 0; f < o.frames; ++f) {
    source.render(f, o.width, o.height, gb);
    CpuFrameInputs in = gb.inputs(o.inputNormals, o.movingMask);
    bool timed = false;
    if (Status st = effect.render(gb, timed); !st) {
      return Status::error(fmt::format("frame {}: {}", f, st.message()));
    }
    const bool scored = f % o.referenceEvery == 0 || f == o.frames - 1;
    if (scored) {
      if (Status st = convergedReference(o.settings, in, o.referenceTaps, reference); !st) {
        return Status::error(fmt::format("frame {}: {}", f, st.message()));
      }
    }
    const CpuFrameResult& r = effect.result();
    const float farDepth = o.depth == DepthConvention::Standard ? 1.0f : 0.0f;
    const auto mask = geometryMask(gb.depth, farDepth);
    nlohmann::json eOut = nullptr;
    nlohmann::json eRaw = nullptr;
    if (scored) {
      eOut = rmse(r.ao, reference, mask);
      eRaw = rmse(r.rawAo, reference, mask);
      if (f >= firstScored) {
        rmseOut.push_back(eOut.get<double>());
        rmseRaw.push_back(eRaw.get<double>());
      }
    }
    if (timed) {
      msFrame.push_back(r.times.total);
      taps.push_back(r.tapsPerPixel);
      passSum += r.times;
      ++timedFrames;
    }
    perFrame.push_back({{"frame", f},
                        {"cut", gb.camera.resetHistory},
                        {"history_used", r.historyUsed},
                        {"rmse_converged", eOut},
                        {"rmse_raw_converged", eRaw},
                        {"taps_per_pixel", timed ? nlohmann::json(r.tapsPerPixel) : nlohmann::json(nullptr)},
                        {"ms", timed ? nlohmann::json(r.times.total) : nlohmann::json(nullptr)},
                        {"ms_per_pass", timed ? passTimes(r.times) : nlohmann::json(nullptr)}});

    if (o.writeImages) {
      const std::string file = fmt::format("frame_{:04d}.png", f);
      const float mipMax = static_cast<float>(std::max(1, o.settings.mipLevels - 1));
      const std::pair<const Image*, float> images[] = {
          {&r.ao, 1.0f},         {&r.rawAo, 1.0f},  {scored ? &reference : nullptr, 1.0f},
          {&r.depthSimilarity, 1.0f}, {&r.velocitySimilarity, 1.0f}, {&r.samplesSimilarity, 1.0f},
          {&r.similarity, 1.0f}, {&r.moving, 1.0f}, {&r.mipLevel, mipMax}};
      std::vector<Status> results(std::size(images));
      tbb::task_group tasks;
      for (std::size_t i = 0; i < std::size(images); ++i) {
        if (images[i].first == nullptr) {
          continue;
        }
        tasks.run([&, i] {
          results[i] = writeGreyPng(o.out / kFolders[i].name / file, *images[i].first, 0.0f, images[i].second);
        });
      }
      tasks.wait();
      for (const Status& st : results) {
        if (!st) {
          return st;
        }
      }
      if (f == o.frames - 1) {
        if (Status st = writePreview(o.out / "preview.png", r.rawAo, r.ao, reference); !st) {
          return st;
        }
      }
    }
    progress.update(f + 1);
  }
  progress.finish();

  const double n = std::max(1, timedFrames);
  nlohmann::json folders = nlohmann::json::object();
  for (const ImageFolder& f : kFolders) {
    folders[f.name] = f.meaning;
  }
  report = {
      {"scene", o.scene},
      {"width", o.width},
      {"height", o.height},
      {"frames", o.frames},
      {"backend", o.backend},
      {"device", effect.deviceName()},
      {"timing", o.backend == "cpu" ? "cpu wall clock" : "gpu timestamps"},
      {"depth_convention", depthConventionName(o.depth)},
      {"reference_taps", o.referenceTaps},
      {"reference_every", o.referenceEvery},
      {"settings", settingsJson(o.settings)},
      {"summary",
       {{"rmse_converged", mean(rmseOut)},
        {"rmse_raw_converged", mean(rmseRaw)},
        {"rmse_first_frame", firstScored},
        {"taps_per_pixel", mean(taps)},
        {"ms_per_frame", mean(msFrame)},
        {"ms_per_pass", passTimes(passSum / n)}}},
      {"images", o.writeImages ? folders : nlohmann::json::object()},
      {"per_frame", perFrame},
  };
  const auto path = o.out / "report.json";
  std::ofstream file(path);
  file << report.dump(2) << "\n";
  file.close();
  if (!file) {
    return Status::error(fmt::format("cannot write {}", path.string()));
  }
  return {};
}

}  // namespace tsao::harness
