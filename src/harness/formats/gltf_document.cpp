// The glTF loader: tinygltf reads the bytes (no files from memory, no image decoding, no URI
// expansion), gltf_builder.cpp checks and converts them; and the document's queries (tracks,
// node transforms, triangle counts).
#include "harness/formats/gltf_document.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <system_error>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

#include "harness/formats/gltf_accessor.h"
#include "harness/formats/gltf_builder.h"
#include "harness/io/file_bytes.h"

namespace tsao::harness {
namespace {

namespace fs = std::filesystem;

// Larger files than this are refused before reading (the largest classic scene is ~300 MB).
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{2} << 30;

// File-system callbacks for tinygltf: no shell-style expansion of URIs (tinygltf's default runs
// wordexp on them), sizes bounded, and optionally no file access at all (parsing from memory).
struct FileAccess {
  bool allowed = true;
};

bool fileExists(const std::string& path, void* user) {
  if (!static_cast<FileAccess*>(user)->allowed) {
    return false;
  }
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::string expandNothing(const std::string& path, void*) { return path; }

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  if (!static_cast<FileAccess*>(user)->allowed) {
    if (err != nullptr) {
      *err += fmt::format("external file '{}' is not read when parsing from memory\n", path);
    }
    return false;
  }
  if (Status st = readFileBytes(path, kMaxFileBytes, *out); !st) {
    if (err != nullptr) {
      *err += st.message() + "\n";
    }
    return false;
  }
  return true;
}

bool writeNothing(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err != nullptr) {
    *err += "tsao does not write glTF files\n";
  }
  return false;
}

// Images are not needed for geometry: accept and skip them (no decoding of untrusted images).
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

// The first line of tinygltf's error text.
std::string firstLine(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  return line.empty() ? std::string("tinygltf could not load it") : line;
}

// extensionsRequired read straight from the JSON (.gltf text, or a .glb's JSON chunk), so
// that a file tinygltf cannot load because of one (Draco, meshopt) gets a message naming it.
std::vector<std::string> requiredExtensions(const std::uint8_t* data, std::size_t size, bool binary) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  if (binary) {
    if (size < 20) {
      return {};
    }
    std::uint32_t chunkLength = 0;
    std::memcpy(&chunkLength, data + 12, 4);
    if (chunkLength > size - 20) {
      return {};
    }
    text = std::string_view(reinterpret_cast<const char*>(data + 20), chunkLength);
  }
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  std::vector<std::string> names;
  if (j.is_object() && j.contains("extensionsRequired") && j["extensionsRequired"].is_array()) {
    for (const auto& e : j["extensionsRequired"]) {
      if (e.is_string()) {
        names.push_back(e.get<std::string>());
      }
    }
  }
  return names;
}

}  // namespace

glm::vec4 GltfTrack::sample(double seconds) const {
  const auto t = static_cast<float>(seconds);
  const bool cubic = interpolation == Interpolation::CubicSpline;
  auto value = [&](std::size_t key) { return cubic ? values[3 * key + 1] : values[key]; };
  if (times.size() == 1 || t <= times.front()) {
    return value(0);
  }
  if (t >= times.back()) {
    return value(times.size() - 1);
  }
  const auto after = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin());
  const std::size_t k = after - 1;
  const float span = times[after] - times[k];
  if (interpolation == Interpolation::Step || span <= 0.0f) {
    return value(k);
  }
  const float s = (t - times[k]) / span;
  if (interpolation == Interpolation::Linear) {
    if (rotation) {
      const glm::vec4 a = values[k];
      const glm::vec4 b = values[after];
      const glm::quat qa(a.w, a.x, a.y, a.z);
      const glm::quat qb(b.w, b.x, b.y, b.z);
      const glm::quat q = glm::slerp(qa, glm::dot(qa, qb) < 0.0f ? -qb : qb, s);
      return {q.x, q.y, q.z, q.w};
    }
    return glm::mix(values[k], values[after], s);
  }
  // Cubic Hermite spline (glTF 2.0 spec, appendix C).
  const float s2 = s * s;
  const float s3 = s2 * s;
  const glm::vec4 v0 = values[3 * k + 1];
  const glm::vec4 b0 = values[3 * k + 2];
  const glm::vec4 a1 = values[3 * after];
  const glm::vec4 v1 = values[3 * after + 1];
  glm::vec4 v = (2.0f * s3 - 3.0f * s2 + 1.0f) * v0 + span * (s3 - 2.0f * s2 + s) * b0 + (-2.0f * s3 + 3.0f * s2) * v1 +
                span * (s3 - s2) * a1;
  if (rotation) {
    const float len = glm::length(v);
    v = len > 0.0f ? v / len : glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
  }
  return v;
}

glm::mat4 GltfNode::local(double seconds, bool animate) const {
  if (matrix && !(animate && animated())) {
    return *matrix;
  }
  glm::vec3 t = translation;
  glm::quat r = rotation;
  glm::vec3 s = scale;
  if (animate) {
    if (animTranslation) {
      t = glm::vec3(animTranslation->sample(seconds));
    }
    if (animRotation) {
      const glm::vec4 q = animRotation->sample(seconds);
      r = glm::normalize(glm::quat(q.w, q.x, q.y, q.z));
    }
    if (animScale) {
      s = glm::vec3(animScale->sample(seconds));
    }
  }
  return glm::translate(glm::mat4(1.0f), t) * glm::mat4_cast(r) * glm::scale(glm::mat4(1.0f), s);
}

std::size_t GltfDocument::triangleCount() const {
  std::size_t n = 0;
  std::vector<int> stack(roots_.begin(), roots_.end());
  while (!stack.empty()) {
    const GltfNode& node = nodes_[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    if (node.mesh >= 0) {
      n += meshes_[static_cast<std::size_t>(node.mesh)].triangles.size() *
           std::max<std::size_t>(1, node.instances.size());
    }
    stack.insert(stack.end(), node.children.begin(), node.children.end());
  }
  return n;
}

glm::mat4 GltfDocument::world(int node, double seconds, bool animate) const {
  glm::mat4 m(1.0f);
  for (int n = node; n >= 0; n = nodes_[static_cast<std::size_t>(n)].parent) {
    m = nodes_[static_cast<std::size_t>(n)].local(seconds, animate) * m;
  }
  return m;
}

bool GltfDocument::animatedFromRoot(int node) const {
  for (int n = node; n >= 0; n = nodes_[static_cast<std::size_t>(n)].parent) {
    if (nodes_[static_cast<std::size_t>(n)].animated()) {
      return true;
    }
  }
  return false;
}

int GltfDocument::findNode(const std::string& key) const {
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].name == key) {
      return static_cast<int>(i);
    }
  }
  if (!key.empty() && std::all_of(key.begin(), key.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
      key.size() < 9) {
    const int i = std::stoi(key);
    return static_cast<std::size_t>(i) < nodes_.size() ? i : -1;
  }
  return -1;
}

namespace {

// tinygltf parses the bytes (external files beside `baseDir` only when `allowFiles`), then
// buildGltfDocument checks and converts; every message starts with `who`.
Status parseModel(const std::uint8_t* data, std::size_t size, const std::string& who, bool binary,
                  const std::string& baseDir, bool allowFiles, tinygltf::Model& model) {
  if (size > std::numeric_limits<unsigned>::max()) {
    return Status::error(ErrorCode::Unsupported, fmt::format("{}: too large for the glTF parser", who));
  }
  FileAccess access{allowFiles};
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skipImage, nullptr);
  loader.SetFsCallbacks({fileExists, expandNothing, readWholeFile, writeNothing, &access});
  std::string err;
  std::string warn;
  const auto n = static_cast<unsigned>(size);
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, n, baseDir)
             : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(data), n, baseDir);
  if (!ok) {
    if (Status st = unsupportedExtension(requiredExtensions(data, size, binary)); !st) {
      return st.within(who);
    }
    return Status::error(ErrorCode::MalformedData, fmt::format("{}: {}", who, firstLine(err)));
  }
  return {};
}

}  // namespace

Status GltfDocument::parse(const std::uint8_t* data, std::size_t size, const std::string& name, bool binary,
                           GltfDocument& out) {
  out = GltfDocument();
  out.name_ = name;
  tinygltf::Model model;
  if (Status st = parseModel(data, size, name, binary, "", false, model); !st) {
    return st;
  }
  if (Status st = buildGltfDocument(model, out); !st) {
    return st.within(name);
  }
  return {};
}

Status GltfDocument::load(const fs::path& file, GltfDocument& out) {
  const std::string ext = file.extension().string();
  const bool binary = ext == ".glb" || ext == ".GLB";
  if (!binary && ext != ".gltf" && ext != ".GLTF") {
    return Status::error(ErrorCode::Unsupported, fmt::format("{}: not a .gltf or .glb file", file.string()));
  }
  std::vector<std::uint8_t> bytes;
  if (Status st = readFileBytes(file, kMaxFileBytes, bytes); !st) {
    return st;
  }
  out = GltfDocument();
  out.name_ = file.filename().string();
  tinygltf::Model model;
  if (Status st =
          parseModel(bytes.data(), bytes.size(), file.string(), binary, file.parent_path().string(), true, model);
      !st) {
    return st;
  }
  if (Status st = buildGltfDocument(model, out); !st) {
    return st.within(file.string());
  }
  return {};
}

}  // namespace tsao::harness
