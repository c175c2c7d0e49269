// tsao demo, run and compare: the subcommands that run configurations on a source's frames, and
// the arguments they (and tsao capture) share.
#ifndef TSAO_APPS_RUN_COMMAND_H
#define TSAO_APPS_RUN_COMMAND_H

#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "harness/sources/frame_source.h"
#include "tsao/tsao.h"

namespace tsao::cli {

struct CommonArgs {
  std::string size;
  int frames = 0;
  std::string backend = "cpu";
  std::vector<std::string> sets;
  std::string preset;  // --preset (run, capture): a preset's settings (or its band and layer), --set after it
  std::string out;
  std::string depth = "standard";
  int referenceTaps = 256;
  int referenceEvery = 1;
  bool noImages = false;
  bool quiet = false;
  bool inputNormals = false;
  bool noMask = false;
  int device = -1;
  bool validation = false;
  int truthRays = 256;
  int truthEvery = 8;
  bool noHtml = false;
  bool exr = false;
  int band = -1;                  // --band: every configuration's guard band (-1: each preset's own)
  float layerSeparation = 0.02f;  // --layer-separation
  std::string scene;              // built-in name or .gltf/.glb file
  std::string shot;               // shot file
  std::string capture;            // capture folder
  // Which options were given (their defaults depend on the source).
  const CLI::Option* sizeOption = nullptr;
  const CLI::Option* framesOption = nullptr;
  const CLI::Option* depthOption = nullptr;
  const CLI::Option* bandOption = nullptr;   // capture
  const CLI::Option* layerOption = nullptr;  // capture
};

// The options every running subcommand has, with its own defaults.
void addCommon(CLI::App* app, CommonArgs& a, const std::string& defaultSize, int defaultFrames,
               const std::string& defaultOut, int defaultTruthEvery);
// --scene, --shot and (withCapture) --capture: where a run's frames come from.
void addSource(CLI::App* app, CommonArgs& a, bool withCapture);
// Opens the source the arguments name; the error names it.
Status openSource(const CommonArgs& a, std::unique_ptr<harness::FrameSource>& source);

// demo, run and compare, registered on `app` by addRunCommands.
struct RunCommands {
  CommonArgs demoArgs, runArgs, compareArgs;
  bool demoFull = false;
  std::string presets;
  bool listPresets = false;
  CLI::App* demo = nullptr;
  CLI::App* run = nullptr;
  CLI::App* compare = nullptr;
  bool parsed() const { return demo->parsed() || run->parsed() || compare->parsed(); }
};
void addRunCommands(CLI::App& app, RunCommands& c);
// Runs whichever of them was parsed; the exit status.
int runRunCommands(RunCommands& c);

}  // namespace tsao::cli

#endif
