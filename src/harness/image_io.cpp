#include "harness/image_io.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>
#include <stb/stb_image_write.h>

namespace tsao::harness {

std::vector<std::uint8_t> toGrey8(const Image& image, float lo, float hi) {
  std::vector<std::uint8_t> bytes(image.pixels.size());
  const float scale = hi > lo ? 255.0f / (hi - lo) : 0.0f;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    const float v = (image.pixels[i] - lo) * scale;
    bytes[i] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
  }
  return bytes;
}

Status writeGreyPng(const std::filesystem::path& path, const Image& image, float lo, float hi) {
  const std::vector<std::uint8_t> bytes = toGrey8(image, lo, hi);
  if (stbi_write_png(path.c_str(), image.width, image.height, 1, bytes.data(), image.width) == 0) {
    return Status::error(fmt::format("cannot write {}", path.string()));
  }
  return {};
}

std::string encodePng(const std::vector<std::uint8_t>& pixels, int width, int height, int channels) {
  std::string out;
  auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
  };
  stbi_write_png_to_func(append, &out, width, height, channels, pixels.data(), width * channels);
  return out;
}

namespace {

// GIF's variable-width LZW codes, packed least significant bit first into sub-blocks of at
// most 255 bytes.
class GifBitWriter {
 public:
  explicit GifBitWriter(std::string& out) : out_(out) {}
  void write(std::uint32_t code, int bits) {
    acc_ |= code << count_;
    count_ += bits;
    while (count_ >= 8) {
      push(static_cast<char>(acc_ & 0xffu));
      acc_ >>= 8;
      count_ -= 8;
    }
  }
  void finish() {
    if (count_ > 0) {
      push(static_cast<char>(acc_ & 0xffu));
    }
    flushBlock();
    out_.push_back('\0');  // block terminator
  }

 private:
  void push(char byte) {
    block_.push_back(byte);
    if (block_.size() == 255) {
      flushBlock();
    }
  }
  void flushBlock() {
    if (!block_.empty()) {
      out_.push_back(static_cast<char>(block_.size()));
      out_ += block_;
      block_.clear();
    }
  }
  std::string& out_;
  std::string block_;
  std::uint32_t acc_ = 0;
  int count_ = 0;
};

void putLe16(std::string& out, int v) {
  out.push_back(static_cast<char>(v & 0xff));
  out.push_back(static_cast<char>((v >> 8) & 0xff));
}

void lzwEncode(const std::vector<std::uint8_t>& pixels, std::string& out) {
  constexpr int kMinCodeSize = 8;
  constexpr std::uint32_t kClear = 256;
  constexpr std::uint32_t kEnd = 257;
  constexpr std::uint32_t kMaxCode = 4095;
  out.push_back(static_cast<char>(kMinCodeSize));
  GifBitWriter bits(out);
  // next[code * 256 + byte]: the code of that string plus that byte, 0 when not yet defined.
  std::vector<std::uint16_t> next(4096u * 256u, 0);
  int codeSize = kMinCodeSize + 1;
  std::uint32_t lastCode = kEnd;
  bits.write(kClear, codeSize);
  std::uint32_t current = pixels.empty() ? 0 : pixels[0];
  for (std::size_t i = 1; i < pixels.size(); ++i) {
    const std::uint32_t byte = pixels[i];
    const std::uint16_t known = next[current * 256u + byte];
    if (known != 0) {
      current = known;
      continue;
    }
    bits.write(current, codeSize);
    ++lastCode;
    next[current * 256u + byte] = static_cast<std::uint16_t>(lastCode);
    if (lastCode >= (1u << codeSize)) {
      ++codeSize;
    }
    if (lastCode == kMaxCode) {
      bits.write(kClear, codeSize);
      std::fill(next.begin(), next.end(), 0);
      codeSize = kMinCodeSize + 1;
      lastCode = kEnd;
    }
    current = byte;
  }
  bits.write(current, codeSize);
  bits.write(kEnd, codeSize);
  bits.finish();
}

}  // namespace

std::string encodeGreyGif(const std::vector<std::vector<std::uint8_t>>& frames, int width, int height, int delayCs) {
  std::string out = "GIF89a";
  putLe16(out, width);
  putLe16(out, height);
  out.push_back(static_cast<char>(0xf7));  // global colour table of 256 entries, 8-bit colour
  out.push_back('\0');                     // background colour index
  out.push_back('\0');                     // square pixels
  for (int i = 0; i < 256; ++i) {
    out.append(3, static_cast<char>(i));
  }
  out += std::string("\x21\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00", 19);  // loop forever
  for (const auto& frame : frames) {
    out += std::string("\x21\xf9\x04\x00", 4);  // graphic control: no transparency
    putLe16(out, delayCs);
    out += std::string("\x00\x00", 2);
    out.push_back(',');  // image descriptor at (0, 0), full size, no local palette
    putLe16(out, 0);
    putLe16(out, 0);
    putLe16(out, width);
    putLe16(out, height);
    out.push_back('\0');
    lzwEncode(frame, out);
  }
  out.push_back(';');
  return out;
}

Image sideBySide(const std::vector<const Image*>& parts, int gap) {
  const int w = parts.front()->width;
  const int h = parts.front()->height;
  const int n = static_cast<int>(parts.size());
  Image sheet;
  sheet.resize(n * w + (n - 1) * gap, h);
  std::fill(sheet.pixels.begin(), sheet.pixels.end(), 1.0f);
  for (int p = 0; p < n; ++p) {
    const Image& part = *parts[static_cast<std::size_t>(p)];
    if (part.width != w || part.height != h) {
      continue;  // an image this frame does not have stays white
    }
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        sheet.at(p * (w + gap) + x, y) = part.at(x, y);
      }
    }
  }
  return sheet;
}

std::vector<std::uint8_t> greyStrip(const std::vector<const Image*>& parts, int step, int& width, int& height) {
  const int gap = 2;
  const int w = parts.front()->width / step;
  const int h = parts.front()->height / step;
  const int n = static_cast<int>(parts.size());
  width = n * w + (n - 1) * gap;
  height = h;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 255);
  for (int p = 0; p < n; ++p) {
    const Image& im = *parts[static_cast<std::size_t>(p)];
    if (im.width / step != w || im.height / step != h) {
      continue;
    }
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        float sum = 0.0f;
        for (int dy = 0; dy < step; ++dy) {
          for (int dx = 0; dx < step; ++dx) {
            sum += im.at(x * step + dx, y * step + dy);
          }
        }
        const float v = std::clamp(sum / static_cast<float>(step * step), 0.0f, 1.0f);
        out[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
            static_cast<std::size_t>(p * (w + gap) + x)] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
      }
    }
  }
  return out;
}

Image absoluteDifference(const Image& a, const Image& b) {
  Image d;
  d.resize(a.width, a.height);
  for (std::size_t i = 0; i < d.pixels.size() && i < b.pixels.size(); ++i) {
    d.pixels[i] = std::abs(a.pixels[i] - b.pixels[i]);
  }
  return d;
}

std::string base64(const std::string& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto v = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16 |
                   static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8 |
                   static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 2]));
    out += kDigits[v >> 18];
    out += kDigits[(v >> 12) & 63];
    out += kDigits[(v >> 6) & 63];
    out += kDigits[v & 63];
  }
  if (i < bytes.size()) {
    auto v = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (i + 1 < bytes.size()) {
      v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    }
    out += kDigits[v >> 18];
    out += kDigits[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kDigits[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace tsao::harness
