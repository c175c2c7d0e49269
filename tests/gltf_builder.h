// Writes small glTF 2.0 files for tests: binary data goes into one buffer, accessors and buffer
// views are made on request, and the result is .gltf text (buffer as a data URI or a file
// beside it) or .glb bytes. Tests then edit the JSON to make it broken in one exact way.
#ifndef TSAO_TESTS_GLTF_BUILDER_H
#define TSAO_TESTS_GLTF_BUILDER_H

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/io/image_io.h"

namespace tsao::test {

class GltfBuilder {
 public:
  GltfBuilder() {
    json_ = {{"asset", {{"version", "2.0"}}},
             {"scene", 0},
             {"scenes", nlohmann::json::array({{{"nodes", nlohmann::json::array()}}})},
             {"nodes", nlohmann::json::array()},
             {"meshes", nlohmann::json::array()},
             {"accessors", nlohmann::json::array()},
             {"bufferViews", nlohmann::json::array()}};
  }

  nlohmann::json& json() { return json_; }

  // Appends raw bytes (4-byte aligned) as a buffer view; returns its index.
  int view(const void* data, std::size_t size, int stride = 0) {
    while (bytes_.size() % 4 != 0) {
      bytes_.push_back(0);
    }
    nlohmann::json v = {{"buffer", 0}, {"byteOffset", bytes_.size()}, {"byteLength", size}};
    if (stride > 0) {
      v["byteStride"] = stride;
    }
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
    json_["bufferViews"].push_back(v);
    return static_cast<int>(json_["bufferViews"].size() - 1);
  }

  int accessor(int view, int componentType, std::size_t count, const char* type, std::size_t offset = 0) {
    json_["accessors"].push_back({{"bufferView", view},
                                  {"componentType", componentType},
                                  {"count", count},
                                  {"type", type},
                                  {"byteOffset", offset}});
    return static_cast<int>(json_["accessors"].size() - 1);
  }

  int positions(const std::vector<float>& xyz) {
    return accessor(view(xyz.data(), xyz.size() * 4), 5126, xyz.size() / 3, "VEC3");
  }

  template <class T>
  int indices(const std::vector<T>& idx) {
    const int type = sizeof(T) == 1 ? 5121 : sizeof(T) == 2 ? 5123 : 5125;
    return accessor(view(idx.data(), idx.size() * sizeof(T)), type, idx.size(), "SCALAR");
  }

  int floats(const std::vector<float>& v, const char* type, std::size_t components) {
    return accessor(view(v.data(), v.size() * 4), 5126, v.size() / components, type);
  }

  // A mesh with one primitive; returns the mesh index.
  int mesh(int positionAccessor, int indexAccessor = -1, int mode = 4) {
    nlohmann::json prim = {{"attributes", {{"POSITION", positionAccessor}}}, {"mode", mode}};
    if (indexAccessor >= 0) {
      prim["indices"] = indexAccessor;
    }
    json_["meshes"].push_back({{"primitives", nlohmann::json::array({prim})}});
    return static_cast<int>(json_["meshes"].size() - 1);
  }

  // A node; `root` puts it in the scene's root list.
  int node(nlohmann::json n, bool root = true) {
    json_["nodes"].push_back(std::move(n));
    const int i = static_cast<int>(json_["nodes"].size() - 1);
    if (root) {
      json_["scenes"][0]["nodes"].push_back(i);
    }
    return i;
  }

  // The 12 triangles of the unit cube [0, 1]^3 (positions accessor, indices accessor).
  std::pair<int, int> cube() {
    std::vector<float> p;
    for (int i = 0; i < 8; ++i) {
      p.push_back(static_cast<float>(i & 1));
      p.push_back(static_cast<float>((i >> 1) & 1));
      p.push_back(static_cast<float>((i >> 2) & 1));
    }
    const std::vector<std::uint16_t> idx = {0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5, 0, 1, 5, 0, 5, 4,
                                            2, 6, 7, 2, 7, 3, 0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6};
    return {positions(p), indices(idx)};
  }

  // .gltf text with the buffer as a base64 data URI.
  std::string gltfText() const {
    nlohmann::json j = json_;
    j["buffers"] = nlohmann::json::array({{{"byteLength", bytes_.size()}, {"uri", dataUri()}}});
    return j.dump();
  }

  // Writes name.gltf and name.bin into `dir`; returns the .gltf path.
  std::filesystem::path writeWithBin(const std::filesystem::path& dir, const std::string& name) const {
    std::filesystem::create_directories(dir);
    nlohmann::json j = json_;
    j["buffers"] = nlohmann::json::array({{{"byteLength", bytes_.size()}, {"uri", name + ".bin"}}});
    std::ofstream(dir / (name + ".bin"), std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes_.data()), static_cast<std::streamsize>(bytes_.size()));
    std::ofstream(dir / (name + ".gltf")) << j.dump();
    return dir / (name + ".gltf");
  }

  std::filesystem::path writeText(const std::filesystem::path& path) const {
    std::filesystem::create_directories(path.parent_path());
    std::ofstream(path) << gltfText();
    return path;
  }

  // .glb bytes: header, JSON chunk, BIN chunk.
  std::vector<std::uint8_t> glb() const {
    nlohmann::json j = json_;
    std::vector<std::uint8_t> bin = bytes_;
    while (bin.size() % 4 != 0) {
      bin.push_back(0);
    }
    j["buffers"] = nlohmann::json::array({{{"byteLength", bytes_.size()}}});
    std::string text = j.dump();
    while (text.size() % 4 != 0) {
      text.push_back(' ');
    }
    std::vector<std::uint8_t> out;
    auto u32 = [&out](std::uint32_t v) {
      for (int i = 0; i < 4; ++i) {
        out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
      }
    };
    u32(0x46546C67u);  // "glTF"
    u32(2);
    u32(static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
    u32(static_cast<std::uint32_t>(text.size()));
    u32(0x4E4F534Au);  // "JSON"
    out.insert(out.end(), text.begin(), text.end());
    u32(static_cast<std::uint32_t>(bin.size()));
    u32(0x004E4942u);  // "BIN"
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
  }

 private:
  std::string dataUri() const {
    return "data:application/octet-stream;base64," + harness::base64(std::string(bytes_.begin(), bytes_.end()));
  }

  nlohmann::json json_;
  std::vector<std::uint8_t> bytes_;
};

}  // namespace tsao::test

#endif
