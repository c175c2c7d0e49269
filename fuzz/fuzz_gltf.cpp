// libFuzzer target: the glTF loading path (tinygltf's parser, then tsao's checks and the
// conversion to a scene) on arbitrary bytes, as .glb when they start with the GLB magic and as
// .gltf text otherwise. External files are never read from memory.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "harness/formats/gltf_document.h"
#include "harness/sources/gltf_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  auto doc = std::make_shared<tsao::harness::GltfDocument>();
  const tsao::Status st = tsao::harness::GltfDocument::parse(data, size, "fuzz", binary, *doc);
  if (!st) {
    if (st.message().empty()) {
      std::abort();
    }
    return 0;
  }
  tsao::harness::Scene scene;
  nlohmann::json info;
  if (tsao::harness::buildGltfScene(doc, {}, scene, info)) {
    for (const auto& mover : scene.movers) {  // animation sampling at a few times
      for (double t : {0.0, 0.37, 5.0}) {
        (void)mover.transform(t);
      }
    }
    for (const auto& cam : tsao::harness::fileCameras(*doc)) {
      (void)tsao::harness::fileCameraPose(*doc, cam, 0.5, 1.0f, true);
    }
  }
  return 0;
}
