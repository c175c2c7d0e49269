#include "harness/io/exr_io.h"

#include <cstring>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCheckFile.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <fmt/format.h>

#include "harness/io/file_bytes.h"

namespace tsao::harness {
namespace {

constexpr int kMaxSide = 16384;
constexpr std::size_t kMaxChannels = 64;
// A capture frame of 16384 x 16384 with a few float channels stays well under this.
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{4} << 30;

// An OpenEXR input stream over bytes in memory.
class MemoryStream : public Imf::IStream {
 public:
  MemoryStream(const std::uint8_t* data, std::size_t size, const std::string& name)
      : Imf::IStream(name.c_str()), data_(data), size_(size) {}

  bool read(char c[], int n) override {
    if (n < 0 || static_cast<std::uint64_t>(n) > size_ - pos_) {
      throw std::runtime_error("unexpected end of file");
    }
    std::memcpy(c, data_ + pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::uint64_t>(n);
    return pos_ < size_;
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override {
    if (pos > size_) {
      throw std::runtime_error("seek past the end of the file");
    }
    pos_ = pos;
  }
  void clear() override {}

 private:
  const std::uint8_t* data_;
  std::uint64_t size_;
  std::uint64_t pos_ = 0;
};

}  // namespace

Status writeExr(const std::filesystem::path& path, int width, int height, const std::vector<ExrChannel>& channels) {
  if (width <= 0 || height <= 0 || width > kMaxSide || height > kMaxSide) {
    return Status::error(ErrorCode::Io,
                         fmt::format("{}: cannot write a {}x{} EXR image", path.string(), width, height));
  }
  try {
    Imf::Header header(width, height);
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::FrameBuffer fb;
    for (const ExrChannel& c : channels) {
      header.channels().insert(c.name, Imf::Channel(Imf::FLOAT));
      fb.insert(c.name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(c.data)), sizeof(float),
                                   sizeof(float) * static_cast<std::size_t>(width)));
    }
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(fb);
    file.writePixels(height);
  } catch (const std::exception& e) {
    return Status::error(ErrorCode::Io, fmt::format("{}: cannot write the EXR file: {}", path.string(), e.what()));
  }
  return {};
}

Status readExrFromMemory(const std::uint8_t* data, std::size_t size, const std::string& name, ExrImage& out) {
  out = ExrImage();
  if (size < 8) {
    return Status::error(ErrorCode::MalformedData, fmt::format("{}: not an OpenEXR file ({} bytes)", name, size));
  }
  const std::uint8_t magic[4] = {0x76, 0x2f, 0x31, 0x01};
  if (std::memcmp(data, magic, 4) != 0) {
    return Status::error(ErrorCode::MalformedData, fmt::format("{}: not an OpenEXR file (no EXR signature)", name));
  }
  // OpenEXR's own checker reads the whole file with its bounds and memory limits; only a file it
  // passes is read for real.
  if (Imf::checkOpenEXRFile(reinterpret_cast<const char*>(data), size, true, true, false)) {
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: the EXR file is corrupt or truncated (OpenEXR's check failed)", name));
  }
  try {
    MemoryStream stream(data, size, name);
    Imf::InputFile file(stream);
    const Imath::Box2i dw = file.header().dataWindow();
    const long long w = static_cast<long long>(dw.max.x) - dw.min.x + 1;
    const long long h = static_cast<long long>(dw.max.y) - dw.min.y + 1;
    if (w < 1 || h < 1 || w > kMaxSide || h > kMaxSide) {
      return Status::error(ErrorCode::MalformedData, fmt::format("{}: data window {}x{} is empty or larger than {}x{}",
                                                                 name, w, h, kMaxSide, kMaxSide));
    }
    out.width = static_cast<int>(w);
    out.height = static_cast<int>(h);
    const Imf::ChannelList& list = file.header().channels();
    std::size_t count = 0;
    for (auto it = list.begin(); it != list.end(); ++it) {
      if (++count > kMaxChannels) {
        return Status::error(ErrorCode::Unsupported, fmt::format("{}: more than {} channels", name, kMaxChannels));
      }
      if (it.channel().xSampling != 1 || it.channel().ySampling != 1) {
        return Status::error(
            ErrorCode::Unsupported,
            fmt::format("{}: channel {} is subsampled; tsao reads full-resolution channels only", name, it.name()));
      }
    }
    Imf::FrameBuffer fb;
    const auto pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    for (auto it = list.begin(); it != list.end(); ++it) {
      std::vector<float>& v = out.channels[it.name()];
      v.assign(pixels, 0.0f);
      // OpenEXR addresses a slice by absolute data-window coordinates: shift the base pointer.
      char* base = reinterpret_cast<char*>(v.data()) -
                   (static_cast<std::ptrdiff_t>(dw.min.x) + static_cast<std::ptrdiff_t>(dw.min.y) * w) *
                       static_cast<std::ptrdiff_t>(sizeof(float));
      fb.insert(it.name(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * static_cast<std::size_t>(w)));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
  } catch (const std::exception& e) {
    out = ExrImage();
    return Status::error(ErrorCode::MalformedData, fmt::format("{}: cannot read the EXR file: {}", name, e.what()));
  }
  return {};
}

Status readExr(const std::filesystem::path& path, ExrImage& out) {
  std::vector<std::uint8_t> bytes;
  if (Status st = readFileBytes(path, kMaxFileBytes, bytes); !st) {
    return st;
  }
  return readExrFromMemory(bytes.data(), bytes.size(), path.string(), out);
}

}  // namespace tsao::harness
