#include "harness/io/file_bytes.h"

#include <fstream>
#include <system_error>

#include <fmt/format.h>

namespace tsao::harness {

Status readFileBytes(const std::filesystem::path& path, std::uintmax_t limit, std::vector<std::uint8_t>& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {
    return Status::error(ErrorCode::Io, fmt::format("{}: no such file", path.string()));
  }
  if (!fs::is_regular_file(status)) {
    return Status::error(ErrorCode::Io, fmt::format("{}: not a regular file", path.string()));
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) {
    return Status::error(ErrorCode::Io, fmt::format("{}: cannot read its size: {}", path.string(), ec.message()));
  }
  if (size > limit) {
    return Status::error(ErrorCode::Unsupported,
                         fmt::format("{}: {} bytes is more than tsao reads here ({})", path.string(), size, limit));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Status::error(ErrorCode::Io, fmt::format("{}: cannot open it for reading", path.string()));
  }
  out.resize(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) {
    return Status::error(ErrorCode::Io,
                         fmt::format("{}: read failed after {} of {} bytes", path.string(), in.gcount(), size));
  }
  return {};
}

Status readFileText(const std::filesystem::path& path, std::uintmax_t limit, std::string& out) {
  std::vector<std::uint8_t> bytes;
  if (Status st = readFileBytes(path, limit, bytes); !st) {
    return st;
  }
  out.assign(bytes.begin(), bytes.end());
  return {};
}

Status writeFileText(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) {
    return Status::error(ErrorCode::Io, fmt::format("{}: cannot open it for writing", path.string()));
  }
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.close();  // the final flush: a full disk shows here
  if (!file) {
    return Status::error(ErrorCode::Io,
                         fmt::format("{}: cannot write it (disk full, or the file went away?)", path.string()));
  }
  return {};
}

}  // namespace tsao::harness
