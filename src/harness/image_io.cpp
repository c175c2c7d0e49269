#include "harness/image_io.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <stb/stb_image_write.h>

namespace tsao::harness {

Status writeGreyPng(const std::filesystem::path& path, const Image& image, float lo, float hi) {
  std::vector<std::uint8_t> bytes(image.pixels.size());
  const float scale = hi > lo ? 255.0f / (hi - lo) : 0.0f;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    float v = (image.pixels[i] - lo) * scale;
    bytes[i] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
  }
  if (stbi_write_png(path.c_str(), image.width, image.height, 1, bytes.data(), image.width) == 0) {
    return Status::error(fmt::format("cannot write {}", path.string()));
  }
  return {};
}

}  // namespace tsao::harness
