// Inside the glTF loader (src/harness/formats/ only): the step from tinygltf's model to a
// checked GltfDocument, and the extension rules both steps apply.
#ifndef TSAO_HARNESS_FORMATS_GLTF_BUILDER_H
#define TSAO_HARNESS_FORMATS_GLTF_BUILDER_H

#include <string>
#include <vector>

#include "harness/formats/gltf_accessor.h"
#include "harness/formats/gltf_document.h"

namespace tsao::harness {

// Checks tinygltf's model and converts it: meshes, cameras, the node tree (instancing
// included) and animations. Every message names the element (accessor, node, key, ...).
Status buildGltfDocument(const tinygltf::Model& model, GltfDocument& doc);

// An error naming the first of `required` (a file's extensionsRequired) that tsao cannot
// honour: compressed geometry, or an extension it does not know; ok when there is none.
Status unsupportedExtension(const std::vector<std::string>& required);

}  // namespace tsao::harness

#endif  // TSAO_HARNESS_FORMATS_GLTF_BUILDER_H
