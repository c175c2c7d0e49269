// Soak on the CPU backend: 2,000 frames of a still camera on the static corner, then 2,000
// frames of the moving hall (tests/soak.h says what is checked and why).
#include "soak.h"

namespace {

TEST(Soak, CpuBackendTwoThousandFramesNoNanNoDriftBoundedMemory) {
  tsao::CpuEffect effect;
  const tsao::Settings settings;
  tsao::test::soak(
      [&](const tsao::harness::GBuffer& gb, tsao::Image& ao) {
        if (tsao::Status st = effect.render(settings, gb.inputs(false)); !st) {
          return st;
        }
        ao = effect.result().ao;
        return tsao::Status();
      },
      2000, 2000);
}

}  // namespace
