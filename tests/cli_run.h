// Running the tsao command as a user would, for the CLI tests (test_cli.cpp: the commands'
// outputs; test_cli_inputs.cpp: their inputs and errors).
#ifndef TSAO_TESTS_CLI_RUN_H
#define TSAO_TESTS_CLI_RUN_H

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "sanitizer.h"

namespace tsao::test {

struct CliRun {
  int code;
  std::string output;
};

inline CliRun runCommand(const std::string& cmd) {
  CliRun r{0, {}};
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) {
    r.output += buf;
  }
  int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// In the ASan build, runs on the Vulkan backend do not check for leaks: lavapipe and the
// validation layer leak small blocks and are unloaded before LeakSanitizer reports, so their
// leaks cannot be told from ours by name (the validation layer reports any Vulkan object we
// leak).
inline CliRun runTsao(const std::string& args) {
  const bool vulkan = args.find("--backend vulkan") != std::string::npos || args.rfind("view", 0) == 0;
  const std::string env = TSAO_TEST_ASAN && vulkan ? "ASAN_OPTIONS=detect_leaks=0 " : "";
  return runCommand(env + std::string(TSAO_CLI_PATH) + " " + args + " 2>&1");
}

inline nlohmann::json readJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace tsao::test

#endif  // TSAO_TESTS_CLI_RUN_H
