// libFuzzer target: the engine-capture loader (harness/formats/capture_format.h, harness/io/exr_io.h) on
// arbitrary bytes. The first byte picks what the rest is: 0, a capture.json; otherwise a frame,
// as a 2-byte length, that many bytes of camera JSON, then the frame's EXR bytes, decoded
// against a manifest of the EXR's own size with the conventions the first byte's bits choose.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "harness/formats/capture_format.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tsao::harness;
  if (size < 1) {
    return 0;
  }
  const std::uint8_t mode = data[0];
  ++data;
  --size;
  if (mode == 0) {
    CaptureManifest m;
    const tsao::Status st =
        parseCaptureManifest(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz", m);
    if (!st && st.message().empty()) {
      std::abort();
    }
    return 0;
  }
  if (size < 2) {
    return 0;
  }
  const std::size_t jsonSize = std::min<std::size_t>(size - 2, data[0] | (data[1] << 8));
  CaptureCamera camera;
  if (!parseCaptureCamera(std::string_view(reinterpret_cast<const char*>(data + 2), jsonSize), "fuzz.json", camera)) {
    return 0;
  }
  ExrImage exr;
  if (!readExrFromMemory(data + 2 + jsonSize, size - 2 - jsonSize, "fuzz.exr", exr)) {
    return 0;
  }
  CaptureManifest manifest;
  manifest.width = exr.width;
  manifest.height = exr.height;
  manifest.frames = 2;
  CaptureConventions& c = manifest.conventions;
  c.motionUnits = static_cast<CaptureConventions::MotionUnits>(mode % 3);
  c.motionToPrevious = (mode & 4) != 0;
  c.motionYDown = (mode & 8) != 0;
  c.motionHasJitter = (mode & 16) != 0;
  c.ndcYDown = (mode & 32) != 0;
  c.rowMajor = (mode & 64) != 0;
  c.worldNormals = (mode & 128) != 0;
  GBuffer gb;
  const tsao::Status st = decodeCaptureFrame(manifest, exr, "fuzz.exr", camera, "fuzz.json", &camera, gb);
  if (!st && st.message().empty()) {
    std::abort();
  }
  return 0;
}
