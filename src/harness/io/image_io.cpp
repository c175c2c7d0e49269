#include "harness/io/image_io.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>
#include <gif_lib.h>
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
    return Status::error(ErrorCode::Io, fmt::format("cannot write {}", path.string()));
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

// giflib writes through this: appends to the std::string in UserData.
int appendToString(GifFileType* gif, const GifByteType* bytes, int count) {
  static_cast<std::string*>(gif->UserData)
      ->append(reinterpret_cast<const char*>(bytes), static_cast<std::size_t>(count));
  return count;
}

}  // namespace

std::string encodeGreyGif(const std::vector<std::vector<std::uint8_t>>& frames, int width, int height, int delayCs) {
  std::string out;
  int error = 0;
  GifFileType* gif = EGifOpen(&out, appendToString, &error);
  if (gif == nullptr) {
    return {};
  }
  EGifSetGifVersion(gif, true);  // GIF89a: delays and the loop extension
  std::vector<GifColorType> grey(256);
  for (int i = 0; i < 256; ++i) {
    const auto v = static_cast<GifByteType>(i);
    grey[static_cast<std::size_t>(i)] = {v, v, v};
  }
  ColorMapObject* palette = GifMakeMapObject(256, grey.data());
  bool ok = palette != nullptr && EGifPutScreenDesc(gif, width, height, 8, 0, palette) == GIF_OK;
  GifFreeMapObject(palette);  // the screen descriptor keeps its own copy
  // The Netscape application extension: loop forever.
  static const GifByteType kNetscape[] = {'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0'};
  static const GifByteType kLoop[] = {1, 0, 0};
  ok = ok && EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE) == GIF_OK &&
       EGifPutExtensionBlock(gif, sizeof(kNetscape), kNetscape) == GIF_OK &&
       EGifPutExtensionBlock(gif, sizeof(kLoop), kLoop) == GIF_OK && EGifPutExtensionTrailer(gif) == GIF_OK;
  GraphicsControlBlock gcb{};
  gcb.DisposalMode = DISPOSAL_UNSPECIFIED;
  gcb.DelayTime = delayCs;
  gcb.TransparentColor = NO_TRANSPARENT_COLOR;
  GifByteType control[4];
  const std::size_t controlSize = EGifGCBToExtension(&gcb, control);
  std::vector<GifPixelType> line;
  for (const auto& frame : frames) {
    if (!ok) {
      break;
    }
    line.assign(frame.begin(), frame.end());
    ok = EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(controlSize), control) == GIF_OK &&
         EGifPutImageDesc(gif, 0, 0, width, height, false, nullptr) == GIF_OK &&
         EGifPutLine(gif, line.data(), static_cast<int>(line.size())) == GIF_OK;
  }
  ok = EGifCloseFile(gif, &error) == GIF_OK && ok;
  return ok ? out : std::string();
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
