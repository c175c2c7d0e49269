// The tsao command: `tsao demo` runs the main job on the built-in scene (or a glTF file);
// `tsao run` runs a chosen scene, glTF file or engine capture and configuration; `tsao compare`
// runs several configurations on the same frames; `tsao capture` writes a capture folder from a
// scene; `tsao tune` searches the temporal constants on training scenes and scores them on
// held-out ones; `tsao bench` times the quality levels on a device; `tsao settings` lists every
// setting with its default and range.
#include <CLI/CLI.hpp>

#include "bench_command.h"
#include "capture_command.h"
#include "info_command.h"
#include "run_command.h"
#include "tune_command.h"
#if TSAO_HAS_VIEWER
#include "view_command.h"
#endif

int main(int argc, char** argv) {
  CLI::App app{"tsao: Scalable Ambient Obscurance with temporal reprojection, and its evaluation harness."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "tsao 0.1.0");

  tsao::cli::RunCommands runs;
  tsao::cli::addRunCommands(app, runs);
  tsao::cli::CommonArgs captureArgs;
  CLI::App* captureCmd = tsao::cli::addCaptureCommand(app, captureArgs);
  tsao::cli::BenchArgs benchArgs;
  CLI::App* benchCmd = tsao::cli::addBenchCommand(app, benchArgs);
  tsao::cli::TuneArgs tuneArgs;
  CLI::App* tuneCmd = tsao::cli::addTuneCommand(app, tuneArgs);
#if TSAO_HAS_VIEWER
  tsao::cli::ViewArgs viewArgs;
  CLI::App* viewCmd = tsao::cli::addViewCommand(app, viewArgs);
#endif
  tsao::cli::InfoCommands info;
  tsao::cli::addInfoCommands(app, info);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  if (const int code = tsao::cli::runInfoCommands(info); code >= 0) {
    return code;
  }
  if (benchCmd->parsed()) {
    return tsao::cli::runBenchCommand(benchArgs);
  }
  if (tuneCmd->parsed()) {
    return tsao::cli::runTuneCommand(tuneArgs);
  }
#if TSAO_HAS_VIEWER
  if (viewCmd->parsed()) {
    return tsao::cli::runViewCommand(viewArgs);
  }
#endif
  if (captureCmd->parsed()) {
    return tsao::cli::runCaptureCommand(captureArgs);
  }
  return tsao::cli::runRunCommands(runs);
}
