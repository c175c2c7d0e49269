#!/usr/bin/env bash
# Measures the Vulkan backend on a real GPU in one call: installs what is missing (Debian/Ubuntu,
# as root), builds, lists the Vulkan devices and runs the timestamp bench at 1920x1080 and
# 1280x720 on the first discrete or integrated GPU (or --device N), then `tsao view` headless
# (raster G-buffer + tsao + composite) at 1920x1080 and 640x360 at every quality level (ultra, high,
# medium and low at half resolution). Prints per-pass GPU times and
# the viewer's frame time with the GPU's name; record them in docs/log/PERFORMANCE.md.
#   scripts/gpu-bench.sh [--device N] [--frames N]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
device=""
frames=30
while (($#)); do
  case $1 in
    --device) device=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    *) echo "usage: $0 [--device N] [--frames N]" >&2; exit 2 ;;
  esac
done
if ! command -v cmake >/dev/null || ! dpkg-query -W libembree-dev >/dev/null 2>&1; then
  "$root/scripts/setup.sh"
fi
cmake -S "$root" -B "$root/build/release" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$root/build/release" --target tsao_cli tsao_bench_vulkan
"$root/build/release/tsao" info || true
if [[ -z $device ]]; then
  # The first device that is not a CPU implementation.
  device=$("$root/build/release/tsao" info 2>/dev/null | sed -nE '/ CPU /d; /usable$/ { s/^[ *]*([0-9]+) .*/\1/p; q }')
fi
if [[ -z $device ]]; then
  echo "gpu-bench: no GPU found among the Vulkan devices (only CPU implementations); nothing measured" >&2
  exit 1
fi
"$root/build/release/tsao_bench_vulkan" --device "$device" --frames "$frames" --size 1920x1080 --size 1280x720
for size in 1920x1080 640x360; do
  for level in ultra high medium low; do
    echo "tsao view --headless, $size, quality level $level:"
    "$root/build/release/tsao" view --headless --device "$device" --frames 120 --size "$size" --no-frames -q \
      --preset "$level" --out "$root/build/gpu-bench-view-$size-$level"
  done
done
