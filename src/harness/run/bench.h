// `tsao bench`: what each quality level or preset costs on one backend and device, per pass,
// at the sizes asked for, on frames of a scene or capture. The JSON it writes: README.md,
// "tsao bench".
#ifndef TSAO_HARNESS_RUN_BENCH_H
#define TSAO_HARNESS_RUN_BENCH_H

#include <functional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <nlohmann/json.hpp>

#include "harness/run/configurations.h"
#include "harness/sources/frame_source.h"

namespace tsao::harness {

struct BenchOptions {
  BackendOptions backend;
  std::vector<glm::ivec2> sizes;     // each in [1, 16384]
  std::vector<NamedConfig> configs;  // the levels or presets, each with its guard band share
  int warmup = 8;                    // frames rendered before the timed ones
  int frames = 30;                   // timed frames per configuration and size
  float layerSeparation = 0.02f;     // the second layer rendered for settings that read one
};

// Checks the options: sizes, frame counts, at least one configuration.
Status checkBenchOptions(const BenchOptions& o);

// What the device and build are, for the table's header and the JSON: the backend, the
// device's name, type ("discrete GPU", "CPU", ...) and driver, and the compiler.
nlohmann::json benchEnvironment(const BenchOptions& o, const std::string& deviceName);

// The Vulkan device a bench runs on: the one asked for, else the first GPU tsao can use (not a
// CPU implementation such as lavapipe), else -1 (the device's own choice).
int benchDevice(const BenchOptions& o);

// Runs every configuration at every size on `source`'s frames: `warmup` frames, then `frames`
// timed ones (GPU timestamps on Vulkan, wall clock on the CPU); each configuration keeps its
// own history. `progress(done, total)` after each frame. The JSON: {"environment", "results":
// one object per configuration and size, with per-pass medians and spread}.
Status runBench(const BenchOptions& o, FrameSource& source, nlohmann::json& out,
                const std::function<void(int, int)>& progress = {});

// The results as a table, one row per configuration and size.
std::string benchTable(const nlohmann::json& bench);

}  // namespace tsao::harness

#endif
