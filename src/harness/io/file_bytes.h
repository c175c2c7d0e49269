// Whole-file reads with one clear message for each way they fail (missing, not a file, too
// large, unreadable), for every input file the harness reads; and the whole-file write every
// output goes through.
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

// Writes `bytes` to `path` (replacing it), and fails when any of it did not reach the file: the
// open, the write or the final flush at close. The message names the path.
Status writeFileText(const std::filesystem::path& path, const std::string& bytes);

}  // namespace tsao::harness

#endif
