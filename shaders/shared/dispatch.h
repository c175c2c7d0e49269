// The numbers of the GPU boundary that both sides use: the shaders' workgroup and the fused
// blur's shared-memory apron (shaders/vk/), and the Vulkan backend's dispatch and its choice of
// the fused blur (src/vulkan/context_record.cpp). Written once here; the binding and push-constant
// tables live with the pipelines (src/vulkan/pipelines.cpp, passLayouts()), and the test
// SpirvReflection.EveryPassMatchesItsTable checks both against the built SPIR-V.
#ifndef TSAO_SHARED_DISPATCH_H
#define TSAO_SHARED_DISPATCH_H

#include "prelude.h"

TSAO_BEGIN

// Every compute pass runs TSAO_GROUP_SIZE x TSAO_GROUP_SIZE invocations a workgroup.
TSAO_CONST int TSAO_GROUP_SIZE = 8;
TSAO_CONST int TSAO_GROUP_INVOCATIONS = TSAO_GROUP_SIZE * TSAO_GROUP_SIZE;
// The fused blur (blur2d.comp) holds a tile and an apron of radius * stride texels a side in
// shared memory; a wider blur runs as two passes.
TSAO_CONST int TSAO_APRON_MAX = 8;
TSAO_CONST int TSAO_TILE_MAX = TSAO_GROUP_SIZE + 2 * TSAO_APRON_MAX;
// The blur radius the blur passes are also built for with the radius compiled in (specialization
// constant 8 of blur.comp and blur2d.comp), so that compilers unroll the taps' loop: the
// defaults' (Settings::blurRadius; a test holds the two equal). Any other radius runs the
// pipelines that read it from the push constant.
TSAO_CONST int TSAO_BLUR_FOLDED_RADIUS = 2;
// The AO pass's tap counter (ao.comp): each subgroup adds its sum to one of TSAO_TAP_LANES
// counters, chosen by its workgroup, TSAO_TAP_STRIDE words (64 bytes) apart, and the host adds
// the lanes up. With one counter for the frame every subgroup's atomic contended for one cache
// line, and the pass was no faster than with the barriers it replaced; with the lanes, SAO's
// and GTAO's AO passes took 6-10% less on lavapipe (docs/log/PERFORMANCE.md, 2026-12-25).
TSAO_CONST int TSAO_TAP_LANES = 32;
TSAO_CONST int TSAO_TAP_STRIDE = 16;

TSAO_END

#endif
