// Whole-file reads with one clear message for each way they fail (missing, not a file, too
// large, unreadable), for every input file the harness reads.
#ifndef TSAO_HARNESS_FILE_BYTES_H
#define TSAO_HARNESS_FILE_BYTES_H

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "tsao/tsao.h"

namespace tsao::harness {

// Reads `path` into `out`; files over `limit` bytes are refused before reading.
Status readFileBytes(const std::filesystem::path& path, std::uintmax_t limit, std::vector<std::uint8_t>& out);

// The same as text.
Status readFileText(const std::filesystem::path& path, std::uintmax_t limit, std::string& out);

}  // namespace tsao::harness

#endif
