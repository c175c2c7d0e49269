// `tsao bench`: per-pass cost of each quality level or preset on one backend and device.
#ifndef TSAO_APPS_BENCH_COMMAND_H
#define TSAO_APPS_BENCH_COMMAND_H

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "run_command.h"

namespace tsao::cli {

struct BenchArgs {
  CommonArgs source;  // scene, shot, capture
  std::string backend = "vulkan";
  int device = -1;
  std::vector<std::string> sizes;
  std::string levels;
  std::string presets;
  int frames = 30;
  int warmup = 8;
  std::string json;
  bool quiet = false;
};

CLI::App* addBenchCommand(CLI::App& app, BenchArgs& a);
int runBenchCommand(BenchArgs& a);

}  // namespace tsao::cli

#endif
