// Image output of the harness: PNG files and in-memory PNG and GIF encodings (stb_image_write
// from Debian's libstb, giflib), and the small image operations the report uses.
#ifndef TSAO_HARNESS_IMAGE_IO_H
#define TSAO_HARNESS_IMAGE_IO_H

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "tsao/cpu.h"

namespace tsao::harness {

// Writes `image` as 8-bit grey, mapping [lo, hi] to [0, 255]. Fails with a message naming the path.
Status writeGreyPng(const std::filesystem::path& path, const Image& image, float lo = 0.0f, float hi = 1.0f);

// [lo, hi] mapped to 0-255, rounded and clamped.
std::vector<std::uint8_t> toGrey8(const Image& image, float lo = 0.0f, float hi = 1.0f);

// A PNG file's bytes: 8-bit grey (channels 1) or RGB (channels 3) pixels, row by row.
std::string encodePng(const std::vector<std::uint8_t>& pixels, int width, int height, int channels);

// An animated, looping GIF of 8-bit grey frames (all width x height), `delayCs` hundredths of a
// second each, with a 256-level grey palette (giflib). Empty if giflib fails (out of memory).
std::string encodeGreyGif(const std::vector<std::vector<std::uint8_t>>& frames, int width, int height, int delayCs);

// Images (same size) side by side, separated by `gap` white columns.
Image sideBySide(const std::vector<const Image*>& parts, int gap);

// The same as 8-bit grey, each part shrunk by `step` (box filter); sets the strip's size.
// Parts with no pixels are left white.
std::vector<std::uint8_t> greyStrip(const std::vector<const Image*>& parts, int step, int& width, int& height);

// Standard base64 (RFC 4648, with padding) of `bytes`: data URIs.
std::string base64(const std::string& bytes);

// |a - b| per pixel.
Image absoluteDifference(const Image& a, const Image& b);

}  // namespace tsao::harness

#endif
