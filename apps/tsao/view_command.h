// `tsao view`: the viewer (src/viewer/) from the command line, in a window or headless.
#ifndef TSAO_APPS_VIEW_COMMAND_H
#define TSAO_APPS_VIEW_COMMAND_H

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace tsao::cli {

struct ViewArgs {
  std::string scene;
  std::string shot;
  std::string size = "640x360";
  int frames = 0;
  std::string out = "tsao-view";
  std::string preset;
  std::vector<std::string> sets;
  std::string compare;
  std::vector<std::string> setsB;
  float split = 0.5f;
  std::string view = "shaded";
  std::string depthFormat = "d32";
  std::string depth = "standard";
  bool noNormals = false;
  int band = 0;                  // --band: the G-buffer's guard band
  float layerSeparation = 0.0f;  // --layer-separation: the second depth layer's pass (0: none)
  bool validation = false;
  int device = -1;
  bool headless = false;
  bool noFrames = false;
  bool quiet = false;
  int closeAfter = 0;
};

CLI::App* addViewCommand(CLI::App& app, ViewArgs& args);
int runViewCommand(const ViewArgs& args);

}  // namespace tsao::cli

#endif
