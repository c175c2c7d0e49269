// Writes tsao's spatiotemporal blue-noise table as a C array initializer (to argv[1]), at build
// time: a 32 x 32 x 16 scalar mask, one byte a texel, by the void-and-cluster algorithm
// (Ulichney, "The void-and-cluster method for dither array generation", 1993) with the
// spatiotemporal energy of Wolfe, Morrical, Ramamoorthi, "Spatiotemporal Blue Noise Masks"
// (EGSR 2022): two texels interact only within one slice (a 2D Gaussian of their toroidal
// distance) or at one pixel across slices (a 1D Gaussian of their toroidal time distance), so
// every slice is 2D blue noise and every pixel's sequence over time is blue noise too.
// Deterministic: the same table on every machine (fixed seed, ties broken by index).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace {

constexpr int kW = 32;
constexpr int kH = 32;
constexpr int kD = 16;
constexpr int kN = kW * kH * kD;
// Ulichney's energy width (pixels), used in space and in time alike.
constexpr double kSigma = 1.9;

int index(int x, int y, int t) { return (t * kH + y) * kW + x; }

struct Field {
  std::vector<double> spatial;   // by (dx, dy), toroidal
  std::vector<double> temporal;  // by dt, toroidal
  std::vector<double> energy;
  std::vector<std::uint8_t> on;

  Field() : spatial(kW * kH), temporal(kD), energy(kN, 0.0), on(kN, 0) {
    for (int dy = 0; dy < kH; ++dy) {
      for (int dx = 0; dx < kW; ++dx) {
        const int ddx = std::min(dx, kW - dx);
        const int ddy = std::min(dy, kH - dy);
        spatial[dy * kW + dx] = std::exp(-(ddx * ddx + ddy * ddy) / (2.0 * kSigma * kSigma));
      }
    }
    for (int dt = 0; dt < kD; ++dt) {
      const int d = std::min(dt, kD - dt);
      temporal[dt] = std::exp(-(d * d) / (2.0 * kSigma * kSigma));
    }
  }

  // Adds (sign 1) or removes (-1) the texel's energy everywhere it reaches.
  void splat(int i, double sign) {
    const int x = i % kW;
    const int y = (i / kW) % kH;
    const int t = i / (kW * kH);
    for (int yy = 0; yy < kH; ++yy) {
      for (int xx = 0; xx < kW; ++xx) {
        const int dx = (xx - x + kW) % kW;
        const int dy = (yy - y + kH) % kH;
        energy[index(xx, yy, t)] += sign * spatial[dy * kW + dx];
      }
    }
    for (int tt = 0; tt < kD; ++tt) {
      if (tt != t) {
        energy[index(x, y, tt)] += sign * temporal[(tt - t + kD) % kD];
      }
    }
  }

  void set(int i, bool value) {
    if ((on[i] != 0) == value) {
      return;
    }
    on[i] = value ? 1 : 0;
    splat(i, value ? 1.0 : -1.0);
  }

  // The set texel with the most energy (tightest cluster), or the empty one with the least
  // (largest void).
  int extreme(bool ofSet) const {
    int best = -1;
    for (int i = 0; i < kN; ++i) {
      if ((on[i] != 0) != ofSet) {
        continue;
      }
      if (best < 0 || (ofSet ? energy[i] > energy[best] : energy[i] < energy[best])) {
        best = i;
      }
    }
    return best;
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTPUT.inc\n", argv[0]);
    return 2;
  }
  // 1. An initial pattern of a tenth of the texels, from a fixed linear congruential stream.
  Field f;
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  int placed = 0;
  while (placed < kN / 10) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const int i = static_cast<int>((state >> 33) % kN);
    if (f.on[i] == 0) {
      f.set(i, true);
      ++placed;
    }
  }
  // 2. Relax it: move the tightest cluster into the largest void until that changes nothing.
  for (int iteration = 0; iteration < kN; ++iteration) {
    const int cluster = f.extreme(true);
    f.set(cluster, false);
    const int gap = f.extreme(false);
    f.set(gap, true);
    if (gap == cluster) {
      break;
    }
  }
  std::vector<int> rank(kN, -1);
  // 3. Ranks below the initial count: take the tightest clusters out one by one.
  Field down = f;
  for (int r = placed - 1; r >= 0; --r) {
    const int cluster = down.extreme(true);
    down.set(cluster, false);
    rank[cluster] = r;
  }
  // 4. Ranks from the initial count up: fill the largest voids one by one (for the second half
  //    this is the same as taking the tightest clusters of the empty texels: on a torus their
  //    energies add up to a constant).
  for (int r = placed; r < kN; ++r) {
    const int gap = f.extreme(false);
    f.set(gap, true);
    rank[gap] = r;
  }
  std::FILE* out = std::fopen(argv[1], "w");
  if (out == nullptr) {
    std::fprintf(stderr, "cannot write %s\n", argv[1]);
    return 1;
  }
  std::fprintf(out, "// Generated at build time by tools/make_blue_noise.cpp: %dx%dx%d, one byte a texel,\n", kW, kH,
               kD);
  std::fprintf(out, "// texel (x, y, t) at (t * %d + y) * %d + x, value = rank * 256 / %d.\n", kH, kW, kN);
  for (int i = 0; i < kN; ++i) {
    std::fprintf(out, "%d,%s", rank[i] * 256 / kN, i % 32 == 31 ? "\n" : "");
  }
  return std::fclose(out) == 0 ? 0 : 1;
}
