// Real files no one here wrote: every glTF file in Debian's assimp-testmodels (valid ones and
// deliberately malformed ones) either renders or fails with one message naming the file and
// the problem. Nothing crashes, hangs or reads out of bounds (the ASan build runs this too).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "harness/sources/frame_source.h"
#include "tsao/cpu.h"

namespace {

namespace fs = std::filesystem;

const fs::path kModels = "/usr/share/assimp/models";

std::vector<fs::path> gltfFiles() {
  std::vector<fs::path> files;
  for (const char* dir : {"glTF", "glTF2"}) {
    if (!fs::is_directory(kModels / dir)) {
      continue;
    }
    for (const auto& e : fs::recursive_directory_iterator(kModels / dir)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".gltf" || ext == ".glb")) {
        files.push_back(e.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Opens the file with the default shot and runs the effect on two small frames.
tsao::Status renderFile(const fs::path& file) {
  tsao::harness::SourceSpec spec;
  spec.sceneFile = file;
  std::unique_ptr<tsao::harness::FrameSource> source;
  if (tsao::Status st = tsao::harness::openFrameSource(spec, source); !st) {
    return st;
  }
  tsao::CpuEffect effect;
  tsao::harness::GBuffer gb;
  for (int f = 0; f < 2; ++f) {
    if (tsao::Status st = source->frame(f, 40, 24, gb); !st) {
      return st;
    }
    if (tsao::Status st = effect.render(tsao::Settings{}, gb.inputs(false)); !st) {
      return st;
    }
  }
  return {};
}

TEST(RealFiles, EveryAssimpTestModelRendersOrFailsWithOneClearMessage) {
  const std::vector<fs::path> files = gltfFiles();
  if (files.empty()) {
    GTEST_SKIP() << "assimp-testmodels is not installed (scripts/setup.sh installs it)";
  }
  // What some files must give: "" renders; anything else is a part of the expected message.
  const std::map<std::string, std::string> expected = {
      {"glTF2/BoxTextured-glTF/BoxTextured.gltf", ""},
      {"glTF2/BoxTextured-glTF-Binary/BoxTextured.glb", ""},
      {"glTF2/BoxTextured-glTF-Embedded/BoxTextured.gltf", ""},
      {"glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb", ""},
      {"glTF2/cameras/Cameras.gltf", ""},
      {"glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_04.gltf", ""},
      {"glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf", ""},
      {"glTF2/simple_skin/simple_skin.gltf", ""},
      {"glTF2/IndexOutOfRange/IndexOutOfRange.gltf", "out of range"},
      {"glTF2/IndexOutOfRange/AllIndicesOutOfRange.gltf", "out of range"},
      {"glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "NaN or infinite"},
      {"glTF2/RecursiveNodes/RecursiveNodes.gltf", "cycle in the node hierarchy"},
      {"glTF2/MissingBin/BoxTextured.gltf", "BoxTextured0.bin"},
      {"glTF2/TestNoRootNode/NoScene.gltf", "no scene to draw"},
      {"glTF2/TestNoRootNode/SceneWithoutNodes.gltf", "no triangles to draw"},
      {"glTF2/draco/2CylinderEngine.gltf", "KHR_draco_mesh_compression"},
      {"glTF2/IncorrectVertexArrays/Cube.gltf", "not a multiple of 3"},
      {"glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf", "points or lines only"},
      {"glTF/TwoBoxes/TwoBoxes.gltf", "is not 2.x"},
  };
  int rendered = 0;
  int failed = 0;
  for (const fs::path& file : files) {
    const std::string key = fs::relative(file, kModels).string();
    const tsao::Status st = renderFile(file);
    if (st) {
      ++rendered;
    } else {
      ++failed;
      // One line that names the file.
      EXPECT_EQ(st.message().find('\n'), std::string::npos) << key << ": " << st.message();
      EXPECT_NE(st.message().find(file.string()), std::string::npos) << key << ": " << st.message();
    }
    if (const auto it = expected.find(key); it != expected.end()) {
      if (it->second.empty()) {
        EXPECT_TRUE(st) << key << " should render: " << st.message();
      } else {
        EXPECT_NE(st.message().find(it->second), std::string::npos) << key << ": " << st.message();
      }
    }
  }
  EXPECT_GE(rendered, 20) << "of " << files.size();
  EXPECT_GE(failed, 10) << "of " << files.size();
}

}  // namespace
