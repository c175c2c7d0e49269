// The spatiotemporal blue-noise table of the stbn and r2-blue sample sequences
// (shaders/shared/noise.h), generated at build time by tools/make_blue_noise.cpp.
#include "shared/noise.h"

namespace tsao::shader {

const unsigned char tsao_blueNoiseTable[TSAO_BLUE_NOISE_SIZE * TSAO_BLUE_NOISE_SIZE * TSAO_BLUE_NOISE_SLICES] = {
#include "blue_noise.inc"
};

}  // namespace tsao::shader
