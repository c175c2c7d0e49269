#include "cli_util.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

namespace tsao::cli {

Status parseDepthOption(const std::string& text, harness::DepthConvention& out) {
  if (!harness::parseDepthConvention(text, out)) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("--depth '{}': expected one of standard, reversed, reversed-infinite", text));
  }
  return {};
}

void setSceneArgument(const std::string& scene, harness::SourceSpec& spec) {
  const std::filesystem::path path(scene.empty() ? "hall" : scene);
  const std::string ext = path.extension().string();
  if (ext == ".gltf" || ext == ".glb" || ext == ".GLTF" || ext == ".GLB") {
    spec.sceneFile = path;
  } else {
    spec.builtin = path.string();
  }
}

int fail(const std::string& message) {
  fmt::print(stderr, "tsao: error: {}\n", message);
  return 1;
}

Status parseSize(const std::string& text, int& w, int& h) {
  auto x = text.find('x');
  try {
    if (x == std::string::npos) {
      throw std::invalid_argument("no x");
    }
    std::size_t used = 0;
    w = std::stoi(text.substr(0, x), &used);
    if (used != x) {
      throw std::invalid_argument("junk");
    }
    std::string rest = text.substr(x + 1);
    h = std::stoi(rest, &used);
    if (used != rest.size()) {
      throw std::invalid_argument("junk");
    }
  } catch (const std::exception&) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("--size '{}': expected WIDTHxHEIGHT, for example 1280x720", text));
  }
  return {};
}

// Applies each --set NAME=VALUE to `settings`, in order.
Status applySets(const std::vector<std::string>& sets, tsao::Settings& settings) {
  for (const std::string& kv : sets) {
    auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      return Status::error(ErrorCode::InvalidArgument, fmt::format("--set '{}': expected NAME=VALUE", kv));
    }
    if (Status st = tsao::setSetting(settings, kv.substr(0, eq), kv.substr(eq + 1)); !st) {
      return st.within("--set");
    }
  }
  return {};
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::string rest = text;
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    items.push_back(rest.substr(0, comma));
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
  }
  return items;
}

}  // namespace tsao::cli
