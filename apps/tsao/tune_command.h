// `tsao tune`: the search of src/harness/run/tune.h from the command line.
#ifndef TSAO_APPS_TUNE_COMMAND_H
#define TSAO_APPS_TUNE_COMMAND_H

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace tsao::cli {

struct TuneArgs {
  std::string train = "hall,rolling-ball,close-pass";
  std::string heldOut = "disocclusion,corner";
  std::string preset = "seed";
  std::vector<std::string> sets;
  std::string params;
  std::string size = "320x180";
  int frames = 48;
  int truthEvery = 8;
  int rounds = 2;
  std::string weights = "error=1,flicker=0.5,ghosting=0.5";
  std::string out = "tsao-tune";
  bool quiet = false;
};

CLI::App* addTuneCommand(CLI::App& app, TuneArgs& args);
int runTuneCommand(const TuneArgs& args);

}  // namespace tsao::cli

#endif
