// tsao settings and tsao info: what the effect can be told, and which Vulkan device it would use.
#ifndef TSAO_APPS_INFO_COMMAND_H
#define TSAO_APPS_INFO_COMMAND_H

#include <CLI/CLI.hpp>

namespace tsao::cli {

struct InfoCommands {
  int device = -1;
  CLI::App* settings = nullptr;
  CLI::App* info = nullptr;
};
void addInfoCommands(CLI::App& app, InfoCommands& c);
// Runs settings or info if parsed (the exit status), else returns -1.
int runInfoCommands(const InfoCommands& c);

}  // namespace tsao::cli

#endif
