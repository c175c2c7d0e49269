// libFuzzer target: the shot-file parser (harness/formats/shot.h) on arbitrary bytes. Every input must
// end in a parsed shot or one error message; a parsed shot's paths must evaluate to finite
// transforms.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "harness/formats/shot.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  tsao::harness::Shot shot;
  const tsao::Status st =
      tsao::harness::parseShot(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json", shot);
  if (!st) {
    if (st.message().empty()) {
      std::abort();  // an error must say what is wrong
    }
    return 0;
  }
  for (const auto& prop : shot.props) {
    const glm::mat4 m = prop.path.transform(1.5, shot.fps.value_or(30.0), prop.sphere ? prop.size.x : 0.0f);
    if (!std::isfinite(m[3].x) || !std::isfinite(m[3].y) || !std::isfinite(m[3].z)) {
      std::abort();
    }
  }
  return 0;
}
