// Bounded reads of glTF accessors: every offset, stride and count is checked against the
// buffer view and the buffer before a byte is read, sparse substitutions included. Internal to
// the glTF loader (gltf_document.cpp).
#ifndef TSAO_HARNESS_GLTF_ACCESSOR_H
#define TSAO_HARNESS_GLTF_ACCESSOR_H

#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "tsao/tsao.h"

namespace tsao::harness::gltf {

// Reads accessor `index` as `components` floats per element (glTF type SCALAR, VEC2, VEC3 or
// VEC4 with that many components). FLOAT is read as is; integer types are converted by the
// spec's normalization rule when `normalized` is set, else as plain integers (as
// KHR_mesh_quantization allows). Fails naming `what` and the problem.
Status readFloats(const tinygltf::Model& model, int index, int components, const std::string& what,
                  std::vector<float>& out);

// Reads accessor `index` as unsigned integer scalars (UNSIGNED_BYTE, UNSIGNED_SHORT or
// UNSIGNED_INT), as index buffers are.
Status readIndices(const tinygltf::Model& model, int index, const std::string& what, std::vector<std::uint32_t>& out);

// The element count of accessor `index` (checked to exist).
Status accessorCount(const tinygltf::Model& model, int index, const std::string& what, std::size_t& count);

}  // namespace tsao::harness::gltf

#endif
