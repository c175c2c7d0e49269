// tsao capture: renders a scene or glTF file into an engine-capture folder.
#ifndef TSAO_APPS_CAPTURE_COMMAND_H
#define TSAO_APPS_CAPTURE_COMMAND_H

#include <CLI/CLI.hpp>

#include "run_command.h"

namespace tsao::cli {

CLI::App* addCaptureCommand(CLI::App& app, CommonArgs& a);
int runCaptureCommand(const CommonArgs& a);

}  // namespace tsao::cli

#endif
