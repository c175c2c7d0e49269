// OpenEXR in and out (Debian's libopenexr): float channels by name, for engine captures and the
// `--exr` AO frames. Reading goes through OpenEXR's own file checker first, so a corrupt or
// hostile file ends in a message, not in a crash or an unbounded allocation.
#ifndef TSAO_HARNESS_EXR_IO_H
#define TSAO_HARNESS_EXR_IO_H

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "tsao/tsao.h"

namespace tsao::harness {

struct ExrImage {
  int width = 0;
  int height = 0;
  std::map<std::string, std::vector<float>> channels;  // every channel of the file, as float, row by row
};

// A named float channel of width * height values, row by row (row 0 at the top).
struct ExrChannel {
  std::string name;
  const float* data = nullptr;
};

// Writes the channels as 32-bit float (lossless ZIP compression).
Status writeExr(const std::filesystem::path& path, int width, int height, const std::vector<ExrChannel>& channels);

// Reads a scan-line or tiled EXR, every channel converted to float. Images larger than
// 16384 x 16384 or with more than 64 channels are refused.
Status readExr(const std::filesystem::path& path, ExrImage& out);
// The same from bytes in memory; `name` starts every message.
Status readExrFromMemory(const std::uint8_t* data, std::size_t size, const std::string& name, ExrImage& out);

}  // namespace tsao::harness

#endif
