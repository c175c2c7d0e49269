// Small pieces the tsao command's subcommands share: errors, sizes, --set, lists.
#ifndef TSAO_APPS_CLI_UTIL_H
#define TSAO_APPS_CLI_UTIL_H

#include <string>
#include <vector>

#include "harness/sources/frame_source.h"
#include "tsao/tsao.h"

namespace tsao::cli {

// Prints "tsao: error: MESSAGE" to stderr; returns the exit status 1.
int fail(const std::string& message);

// WIDTHxHEIGHT.
Status parseSize(const std::string& text, int& w, int& h);

// Applies each --set NAME=VALUE to `settings`, in order.
Status applySets(const std::vector<std::string>& sets, Settings& settings);

// --depth's text: standard, reversed, reversed-infinite.
Status parseDepthOption(const std::string& text, harness::DepthConvention& out);

// What a scene argument names: a glTF file by its extension (.gltf, .glb), else a built-in
// scene; empty: the hall. Sets `spec`'s sceneFile or builtin.
void setSceneArgument(const std::string& scene, harness::SourceSpec& spec);

// "a,b,c" -> {"a", "b", "c"}; "" -> {}.
std::vector<std::string> splitList(const std::string& text);

}  // namespace tsao::cli

#endif
