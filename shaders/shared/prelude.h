// Language glue for the per-pixel math that tsao compiles twice: as C++ (with glm) for the CPU
// backend and as GLSL 4.50 for the Vulkan backend. Files under shaders/shared/ use only the
// subset both languages share:
//   - no swizzles beyond single components (.x, .y, ...), no implicit int/float conversions;
//   - float literals carry an `f` suffix (GLSL 4.50 accepts it; glm needs float, not double);
//   - no out/inout parameters: functions return small structs, filled field by field;
//   - struct parameters are declared TSAO_IN(Type): by value in GLSL, by const reference in
//     C++ (TsaoConstants is too big to copy per call on a CPU);
//   - per-backend data access goes through accessor functions named tsao_load*, which the
//     GLSL entry point defines before including, and which the C++ side provides as members
//     of the struct that includes the file (see src/cpu/kernels.h).
#ifndef TSAO_SHARED_PRELUDE_H
#define TSAO_SHARED_PRELUDE_H

#ifdef __cplusplus
#include <bit>

#include <glm/glm.hpp>
#include <cmath>
namespace tsao::shader {
using namespace glm;  // GLSL's built-in types and functions, by their GLSL names
// GLSL's abs of a float clears the sign bit; glm's is x >= 0 ? x : -x, a branch that keeps g++
// from vectorizing the row loops that call it (and -0 stays -0). These hide glm's for scalars.
__attribute__((always_inline)) inline float abs(float x) { return std::fabs(x); }
__attribute__((always_inline)) inline int abs(int x) { return x < 0 ? -x : x; }
using glm::abs;  // the vector overloads
}
// Always inlined: the CPU backend's row loops vectorize only when the whole per-pixel step is
// visible to the vectorizer (docs/log/PERFORMANCE.md).
#define TSAO_FN __attribute__((always_inline)) inline
// Before a loop whose trip count is a small constant where the CPU backend inlines it (the
// accumulating filter's clamp window): g++ unrolls it whole, so that the row loop around it
// stays one straight-line body. clang unrolls it unasked (and an unroll pragma inside an `omp
// simd` loop stops its vectorizer); GLSL: nothing.
#if defined(__clang__)
#define TSAO_UNROLL
#else
#define TSAO_UNROLL _Pragma("GCC unroll 16")
#endif
#define TSAO_CONST inline constexpr
#define TSAO_IN(T) const T&
#define TSAO_BEGIN namespace tsao::shader {
#define TSAO_END }
#else
#define TSAO_FN
#define TSAO_UNROLL
#define TSAO_CONST const
#define TSAO_IN(T) T
#define TSAO_BEGIN
#define TSAO_END
#endif

TSAO_BEGIN

TSAO_CONST float TSAO_PI = 3.14159265358979f;

TSAO_FN float tsao_saturate(float x) { return clamp(x, 0.0f, 1.0f); }
TSAO_FN float tsao_lerp(float a, float b, float t) { return mix(a, b, t); }
TSAO_FN bool tsao_hasFlag(int flags, int flag) { return (flags & flag) != 0; }

// (cos a, sin a) from the same float operations on every backend: reduction to a quarter
// turn, then Taylor polynomials to degree 10 and 9 (error under 1e-7 on [-pi/4, pi/4]).
// GPU cos/sin are only specified to about 2^-11 absolute error, which moves far spiral taps
// across pixel boundaries; with this the CPU and GPU tap positions agree.
TSAO_FN vec2 tsao_cosSin(float a) {
  float q = floor(a * 0.636619772f + 0.5f);  // nearest multiple of pi/2
  float r = (a - q * 1.57079637f) + q * 4.37113883e-8f;  // two-part pi/2: r in [-pi/4, pi/4]
  float r2 = r * r;
  float s = r * (1.0f + r2 * (-1.0f / 6.0f + r2 * (1.0f / 120.0f + r2 * (-1.0f / 5040.0f + r2 * (1.0f / 362880.0f)))));
  float c = 1.0f + r2 * (-0.5f + r2 * (1.0f / 24.0f + r2 * (-1.0f / 720.0f + r2 * (1.0f / 40320.0f + r2 * (-1.0f / 3628800.0f)))));
  // Quarter turns q: (c, s), (-s, c), (-c, -s), (s, -c); scalar selects, so it vectorizes.
  int quadrant = int(q) & 3;
  bool swap = (quadrant & 1) != 0;
  float cc = swap ? s : c;
  float ss = swap ? c : s;
  return vec2((quadrant == 1 || quadrant == 2) ? -cc : cc, quadrant >= 2 ? -ss : ss);
}

// The bits of a float as an int: GLSL's floatBitsToInt. The lowest set bit of a non-zero uint:
// GLSL's findLSB.
#ifdef __cplusplus
TSAO_FN int tsao_floatBits(float v) { return std::bit_cast<int>(v); }
TSAO_FN int tsao_findLSB(uint x) { return std::countr_zero(x); }
#else
int tsao_floatBits(float v) { return floatBitsToInt(v); }
int tsao_findLSB(uint x) { return findLSB(x); }
#endif

TSAO_END

#endif
