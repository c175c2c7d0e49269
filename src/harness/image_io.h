// PNG output of single-channel images (stb_image_write, from Debian's libstb).
#ifndef TSAO_HARNESS_IMAGE_IO_H
#define TSAO_HARNESS_IMAGE_IO_H

#include <filesystem>

#include "tsao/cpu.h"

namespace tsao::harness {

// Writes `image` as 8-bit grey, mapping [lo, hi] to [0, 255]. Fails with a message naming the path.
Status writeGreyPng(const std::filesystem::path& path, const Image& image, float lo = 0.0f, float hi = 1.0f);

}  // namespace tsao::harness

#endif
