#include "harness/formats/gltf_accessor.h"

#include <algorithm>
#include <cstring>

#include <fmt/format.h>

namespace tsao::harness::gltf {
namespace {

// More elements than any scene tsao renders; an accessor without a buffer view (zeros) could
// otherwise ask for any amount of memory.
constexpr std::uint64_t kMaxElements = std::uint64_t{1} << 26;

int componentSize(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;  // INT and DOUBLE are not glTF 2.0 accessor component types
  }
}

int componentsOf(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    default:
      return 0;  // matrices: no geometry or animation data tsao reads uses them
  }
}

const char* typeName(int components) {
  switch (components) {
    case 1:
      return "SCALAR";
    case 2:
      return "VEC2";
    case 3:
      return "VEC3";
    case 4:
      return "VEC4";
    default:
      return "a matrix or unknown type";
  }
}

// One component at `p` as a float (normalization per the glTF 2.0 spec, section 3.11).
float componentAt(const unsigned char* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<std::int8_t>(*p);
      return normalized ? std::max(static_cast<float>(v) / 127.0f, -1.0f) : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? static_cast<float>(*p) / 255.0f : static_cast<float>(*p);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(static_cast<float>(v) / 32767.0f, -1.0f) : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? static_cast<float>(v) / 65535.0f : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? static_cast<float>(static_cast<double>(v) / 4294967295.0) : static_cast<float>(v);
    }
    default:
      return 0.0f;
  }
}

std::uint32_t indexAt(const unsigned char* p, int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// The bytes of buffer view `viewIndex` from `offset` that hold `count` elements of
// `elementSize` bytes, `stride` apart (0: tightly packed); checked against view and buffer.
Status viewBytes(const tinygltf::Model& model, int viewIndex, std::uint64_t offset, std::uint64_t count,
                 std::uint64_t elementSize, int strideOverride, const std::string& what, const unsigned char*& data,
                 std::uint64_t& stride) {
  if (viewIndex < 0 || static_cast<std::size_t>(viewIndex) >= model.bufferViews.size()) {
    return Status::error(ErrorCode::MalformedData, fmt::format("{}: buffer view {} does not exist (the file has {})",
                                                               what, viewIndex, model.bufferViews.size()));
  }
  const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(viewIndex)];
  if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size()) {
    return Status::error(
        ErrorCode::MalformedData,
        fmt::format("{}: buffer view {} names buffer {}, which does not exist", what, viewIndex, view.buffer));
  }
  const tinygltf::Buffer& buffer = model.buffers[static_cast<std::size_t>(view.buffer)];
  const std::uint64_t bufferSize = buffer.data.size();
  if (view.byteOffset > bufferSize || view.byteLength > bufferSize - view.byteOffset) {
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: buffer view {} (bytes {} to {}) lies outside buffer {} ({} bytes{})", what,
                                     viewIndex, view.byteOffset, view.byteOffset + view.byteLength, view.buffer,
                                     bufferSize, bufferSize == 0 ? ": missing or empty" : ""));
  }
  const int viewStride = strideOverride >= 0 ? strideOverride : view.byteStride;
  if (viewStride < 0 || viewStride > 4096) {
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: buffer view {} has byte stride {}", what, viewIndex, viewStride));
  }
  stride = viewStride == 0 ? elementSize : static_cast<std::uint64_t>(viewStride);
  if (stride < elementSize) {
    return Status::error(
        ErrorCode::MalformedData,
        fmt::format("{}: byte stride {} is smaller than an element ({} bytes)", what, stride, elementSize));
  }
  if (count > 0) {
    const std::uint64_t end = offset + stride * (count - 1) + elementSize;
    if (offset > view.byteLength || end > view.byteLength) {
      return Status::error(ErrorCode::MalformedData,
                           fmt::format("{}: {} elements from byte {} need {} bytes, but buffer view {} has {}", what,
                                       count, offset, end, viewIndex, view.byteLength));
    }
  }
  data = buffer.data.data() + view.byteOffset + offset;
  return {};
}

Status checkedAccessor(const tinygltf::Model& model, int index, const std::string& what,
                       const tinygltf::Accessor*& out) {
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size()) {
    return Status::error(ErrorCode::MalformedData, fmt::format("{}: accessor {} does not exist (the file has {})", what,
                                                               index, model.accessors.size()));
  }
  out = &model.accessors[static_cast<std::size_t>(index)];
  if (out->count > kMaxElements) {
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: accessor {} has {} elements, more than tsao reads ({})", what, index,
                                     out->count, kMaxElements));
  }
  return {};
}

// Reads every element of `a` through `readElement(bytes, element)`, then applies its sparse
// substitution, if any.
template <class ReadElement>
Status forEachElement(const tinygltf::Model& model, const tinygltf::Accessor& a, std::uint64_t elementSize,
                      const std::string& what, ReadElement readElement) {
  const unsigned char* data = nullptr;
  std::uint64_t stride = 0;
  if (a.bufferView >= 0) {
    if (Status st = viewBytes(model, a.bufferView, a.byteOffset, a.count, elementSize, -1, what, data, stride); !st) {
      return st;
    }
    for (std::uint64_t i = 0; i < a.count; ++i) {
      readElement(data + i * stride, i);
    }
  }  // else: zeros (the caller's initial values), as the spec says
  if (!a.sparse.isSparse) {
    return {};
  }
  const auto& sp = a.sparse;
  if (sp.count < 1 || static_cast<std::uint64_t>(sp.count) > a.count) {
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: sparse count {} is not in [1, {}]", what, sp.count, a.count));
  }
  const int indexSize = componentSize(sp.indices.componentType);
  if (indexSize == 0 || sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
      sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
      sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT) {
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: sparse indices have component type {}, not an unsigned integer type", what,
                                     sp.indices.componentType));
  }
  if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0) {
    return Status::error(ErrorCode::MalformedData, fmt::format("{}: sparse byte offsets must not be negative", what));
  }
  const unsigned char* indices = nullptr;
  const unsigned char* values = nullptr;
  std::uint64_t indexStride = 0;
  std::uint64_t valueStride = 0;
  const auto n = static_cast<std::uint64_t>(sp.count);
  if (Status st = viewBytes(model, sp.indices.bufferView, static_cast<std::uint64_t>(sp.indices.byteOffset), n,
                            static_cast<std::uint64_t>(indexSize), 0, what + " (sparse indices)", indices, indexStride);
      !st) {
    return st;
  }
  if (Status st = viewBytes(model, sp.values.bufferView, static_cast<std::uint64_t>(sp.values.byteOffset), n,
                            elementSize, 0, what + " (sparse values)", values, valueStride);
      !st) {
    return st;
  }
  for (std::uint64_t k = 0; k < n; ++k) {
    const std::uint32_t target = indexAt(indices + k * indexStride, sp.indices.componentType);
    if (target >= a.count) {
      return Status::error(ErrorCode::MalformedData,
                           fmt::format("{}: sparse index {} (entry {}) is out of range (the accessor has {} elements)",
                                       what, target, k, a.count));
    }
    readElement(values + k * valueStride, target);
  }
  return {};
}

}  // namespace

Status accessorCount(const tinygltf::Model& model, int index, const std::string& what, std::size_t& count) {
  const tinygltf::Accessor* a = nullptr;
  if (Status st = checkedAccessor(model, index, what, a); !st) {
    return st;
  }
  count = a->count;
  return {};
}

Status readFloats(const tinygltf::Model& model, int index, int components, const std::string& what,
                  std::vector<float>& out) {
  const tinygltf::Accessor* a = nullptr;
  if (Status st = checkedAccessor(model, index, what, a); !st) {
    return st;
  }
  const std::string where = fmt::format("{} (accessor {})", what, index);
  if (componentsOf(a->type) != components) {
    return Status::error(ErrorCode::MalformedData, fmt::format("{}: type is {}, expected {}", where,
                                                               typeName(componentsOf(a->type)), typeName(components)));
  }
  const int size = componentSize(a->componentType);
  if (size == 0) {
    return Status::error(ErrorCode::MalformedData, fmt::format("{}: component type {} is not a glTF 2.0 component type",
                                                               where, a->componentType));
  }
  if (a->componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT && !a->normalized) {
    // Allowed for indices only; as floats it would lose precision silently.
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: component type UNSIGNED_INT is not allowed here", where));
  }
  out.assign(a->count * static_cast<std::size_t>(components), 0.0f);
  const int type = a->componentType;
  const bool normalized = a->normalized;
  return forEachElement(model, *a, static_cast<std::uint64_t>(size) * static_cast<std::uint64_t>(components), where,
                        [&](const unsigned char* p, std::uint64_t element) {
                          for (int c = 0; c < components; ++c) {
                            out[element * static_cast<std::uint64_t>(components) + static_cast<std::uint64_t>(c)] =
                                componentAt(p + c * size, type, normalized);
                          }
                        });
}

Status readIndices(const tinygltf::Model& model, int index, const std::string& what, std::vector<std::uint32_t>& out) {
  const tinygltf::Accessor* a = nullptr;
  if (Status st = checkedAccessor(model, index, what, a); !st) {
    return st;
  }
  const std::string where = fmt::format("{} (accessor {})", what, index);
  if (a->type != TINYGLTF_TYPE_SCALAR) {
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: type is {}, expected SCALAR", where, typeName(componentsOf(a->type))));
  }
  const int type = a->componentType;
  if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
    return Status::error(
        ErrorCode::MalformedData,
        fmt::format("{}: component type {} is not UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT", where, type));
  }
  out.assign(a->count, 0u);
  return forEachElement(model, *a, static_cast<std::uint64_t>(componentSize(type)), where,
                        [&](const unsigned char* p, std::uint64_t element) { out[element] = indexAt(p, type); });
}

}  // namespace tsao::harness::gltf
