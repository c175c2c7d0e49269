#include "harness/run/bench.h"

#include <algorithm>
#include <memory>

#include <fmt/format.h>

#ifdef TSAO_HAS_VULKAN
#include "harness/vulkan/vulkan_device.h"
#endif

namespace tsao::harness {
namespace {

constexpr int kMaxBenchSize = 16384;

// The compiler that built this binary: the CPU backend's row loops depend on it.
std::string compilerName() {
#if defined(__clang__)
  return fmt::format("clang {}.{}.{}", __clang_major__, __clang_minor__, __clang_patchlevel__);
#elif defined(__GNUC__)
  return fmt::format("g++ {}.{}.{}", __GNUC__, __GNUC_MINOR__, __GNUC_PATCHLEVEL__);
#else
  return "unknown";
#endif
}

// The passes of PassTimes by name, in the table's order.
struct PassField {
  const char* name;
  double PassTimes::*field;
};
constexpr PassField kPasses[] = {{"csz", &PassTimes::csz},    {"mips", &PassTimes::mips},
                                 {"ao", &PassTimes::ao},      {"temporal", &PassTimes::temporal},
                                 {"blur", &PassTimes::blur},  {"resample", &PassTimes::resample},
                                 {"total", &PassTimes::total}};

double median(std::vector<double> v) {
  if (v.empty()) {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// One configuration at one size: its effect and the timed frames.
struct Entry {
  const NamedConfig* config = nullptr;
  int band = 0;
  bool layer = false;  // reads the second depth layer
  ConfigEffect effect;
  std::vector<PassTimes> times;
  double taps = 0.0;
  int dispatches = 0;
  std::uint64_t memory = 0;
};

nlohmann::json summarize(const Entry& e, glm::ivec2 size) {
  nlohmann::json med = nlohmann::json::object();
  nlohmann::json lo = nlohmann::json::object();
  nlohmann::json hi = nlohmann::json::object();
  for (const PassField& p : kPasses) {
    std::vector<double> v;
    for (const PassTimes& t : e.times) {
      v.push_back(t.*p.field);
    }
    med[p.name] = median(v);
    lo[p.name] = v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
    hi[p.name] = v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  }
  const double pixels = static_cast<double>(size.x) * size.y;
  // What the engine renders for it: the G-buffer over the guard band too, and a second depth
  // pass where the configuration reads the layer.
  const double inputPixels = static_cast<double>(size.x + 2 * e.band) * (size.y + 2 * e.band);
  return {{"config", e.config->name},
          {"width", size.x},
          {"height", size.y},
          {"guard_band", e.band},
          {"input_pixels_per_pixel", inputPixels / pixels},
          {"depth_layers", e.layer ? 2 : 1},
          {"timed_frames", e.times.size()},
          {"ms_median", med},
          {"ms_min", lo},
          {"ms_max", hi},
          {"taps_per_pixel", e.taps},
          {"dispatches", e.dispatches > 0 ? nlohmann::json(e.dispatches) : nlohmann::json(nullptr)},
          {"memory_bytes_per_pixel", static_cast<double>(e.memory) / pixels}};
}

}  // namespace

Status checkBenchOptions(const BenchOptions& o) {
  if (o.sizes.empty()) {
    return Status::error(ErrorCode::InvalidArgument, "--size: no size given");
  }
  for (glm::ivec2 s : o.sizes) {
    if (s.x < 1 || s.y < 1 || s.x > kMaxBenchSize || s.y > kMaxBenchSize) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("--size {}x{}: each side must be in [1, {}]", s.x, s.y, kMaxBenchSize));
    }
  }
  if (o.frames < 1 || o.frames > 100000) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("--frames {}: must be in [1, 100000]", o.frames));
  }
  if (o.warmup < 0 || o.warmup > 100000) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("--warmup {}: must be in [0, 100000]", o.warmup));
  }
  if (o.configs.empty()) {
    return Status::error(ErrorCode::InvalidArgument, "no level or preset to measure");
  }
  for (const NamedConfig& c : o.configs) {
    if (Status st = c.settings.validate(); !st) {
      return st.within(fmt::format("configuration '{}'", c.name));
    }
  }
  return {};
}

nlohmann::json benchEnvironment(const BenchOptions& o, const std::string& deviceName) {
  nlohmann::json device = {{"name", deviceName}, {"type", "CPU"}, {"driver", "tsao's CPU backend"}};
#ifdef TSAO_HAS_VULKAN
  std::vector<VulkanDeviceInfo> devices;
  if (o.backend.backend == "vulkan" && listVulkanDevices(devices)) {
    // The device the effect runs on: the index asked for, else the one named.
    for (std::size_t i = 0; i < devices.size(); ++i) {
      const bool chosen =
          o.backend.device >= 0 ? static_cast<int>(i) == o.backend.device : devices[i].name == deviceName;
      if (chosen) {
        device = {{"name", devices[i].name},
                  {"type", devices[i].type},
                  {"driver", devices[i].driver},
                  {"api", fmt::format("{}.{}.{}", VK_API_VERSION_MAJOR(devices[i].apiVersion),
                                      VK_API_VERSION_MINOR(devices[i].apiVersion),
                                      VK_API_VERSION_PATCH(devices[i].apiVersion))}};
        break;
      }
    }
  }
#endif
  return {{"backend", o.backend.backend},
          {"timing", o.backend.backend == "cpu" ? "cpu wall clock" : "gpu timestamps"},
          {"device", device},
          {"software_device", device["type"] == "CPU"},
          {"compiler", compilerName()},
          {"warmup_frames", o.warmup},
          {"timed_frames", o.frames}};
}

int benchDevice(const BenchOptions& o) {
  if (o.backend.backend != "vulkan" || o.backend.device >= 0) {
    return o.backend.device;
  }
#ifdef TSAO_HAS_VULKAN
  std::vector<VulkanDeviceInfo> devices;
  if (listVulkanDevices(devices)) {
    for (std::size_t i = 0; i < devices.size(); ++i) {
      if (devices[i].suitable && devices[i].type != "CPU") {
        return static_cast<int>(i);
      }
    }
  }
#endif
  return -1;
}

Status runBench(const BenchOptions& options, FrameSource& source, nlohmann::json& out,
                const std::function<void(int, int)>& progress) {
  if (Status st = checkBenchOptions(options); !st) {
    return st;
  }
  BenchOptions o = options;
  o.backend.device = benchDevice(options);
  bool layer = false;
  for (const NamedConfig& c : o.configs) {
    layer = layer || ConfigEffect::usesLayer(c.settings);
  }
  if (Status st = source.setSecondLayer(layer ? o.layerSeparation : 0.0f); !st) {
    return st;
  }
  nlohmann::json results = nlohmann::json::array();
  std::string deviceName = o.backend.backend;
  const int perSize = o.warmup + o.frames;
  const int total = perSize * static_cast<int>(o.sizes.size());
  int done = 0;
  for (glm::ivec2 size : o.sizes) {
    std::vector<std::unique_ptr<Entry>> entries;
    int widest = 0;
    for (const NamedConfig& c : o.configs) {
      auto e = std::make_unique<Entry>();
      e->config = &c;
      e->band = bandFor(c.bandShare, size.y);
      e->layer = ConfigEffect::usesLayer(c.settings);
      if (Status st = checkGuardBand(e->band, size.x, size.y, fmt::format("configuration '{}'", c.name)); !st) {
        return st;
      }
      widest = std::max(widest, e->band);
      if (Status st = e->effect.init(o.backend, c.settings, e->band); !st) {
        return st;
      }
      deviceName = e->effect.deviceName();
      entries.push_back(std::move(e));
    }
    if (Status st = source.setGuardBand(widest); !st) {
      return st;
    }
    // The configurations take turns frame by frame, so that a change of the machine's load
    // reaches all of them alike.
    GBuffer gb;
    const int available = source.maxFrameCount();
    for (int f = 0; f < perSize; ++f) {
      const int index = available > 0 ? f % available : f;
      if (Status st = source.frame(index, size.x, size.y, gb); !st) {
        return st;
      }
      for (auto& e : entries) {
        bool timed = false;
        if (Status st = e->effect.render(gb, timed); !st) {
          return st.within(fmt::format("{} at {}x{}, frame {}", e->config->name, size.x, size.y, f));
        }
        if (f >= o.warmup && timed) {
          e->times.push_back(e->effect.result().times);
          e->taps = e->effect.result().tapsPerPixel;
        }
        e->dispatches = e->effect.dispatches();
        e->memory = e->effect.memoryBytes();
      }
      ++done;
      if (progress) {
        progress(done, total);
      }
    }
    for (const auto& e : entries) {
      results.push_back(summarize(*e, size));
    }
  }
  out = {{"environment", benchEnvironment(o, deviceName)}, {"scene", source.name()}, {"results", results}};
  return {};
}

std::string benchTable(const nlohmann::json& bench) {
  std::string t =
      fmt::format("{:<18} {:>10} {:>7} {:>7} {:>7} {:>8} {:>7} {:>8} {:>8} {:>13} {:>7} {:>6} {:>6} {:>6} {:>6}\n",
                  "configuration", "size", "csz", "mips", "ao", "temporal", "blur", "resample", "total", "spread",
                  "taps/px", "disp", "B/px", "in/px", "layers");
  for (const auto& r : bench["results"]) {
    const auto& m = r["ms_median"];
    const std::string size = fmt::format("{}x{}", r["width"].get<int>(), r["height"].get<int>());
    const std::string spread =
        fmt::format("{:.2f}-{:.2f}", r["ms_min"]["total"].get<double>(), r["ms_max"]["total"].get<double>());
    t += fmt::format(
        "{:<18} {:>10} {:>7.3f} {:>7.3f} {:>7.3f} {:>8.3f} {:>7.3f} {:>8.3f} {:>8.3f} {:>13} {:>7.2f} {:>6} "
        "{:>6.1f} {:>6.2f} {:>6}\n",
        r["config"].get<std::string>(), size, m["csz"].get<double>(), m["mips"].get<double>(), m["ao"].get<double>(),
        m["temporal"].get<double>(), m["blur"].get<double>(), m["resample"].get<double>(), m["total"].get<double>(),
        spread, r["taps_per_pixel"].get<double>(),
        r["dispatches"].is_number() ? std::to_string(r["dispatches"].get<int>()) : std::string("-"),
        r["memory_bytes_per_pixel"].get<double>(), r["input_pixels_per_pixel"].get<double>(),
        r["depth_layers"].get<int>());
  }
  t += "the engine's side, not in these times: in/px G-buffer pixels rendered per output pixel (the guard band), "
       "layers 2 a second depth pass (`tsao view --layer-separation` times both raster passes)\n";
  return t;
}

}  // namespace tsao::harness
