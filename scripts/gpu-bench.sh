#!/usr/bin/env bash
# Measures the Vulkan backend on a real GPU in one call, a thin wrapper over `tsao bench`:
# installs what is missing (Debian/Ubuntu, as root), builds `tsao`, lists the Vulkan devices and
# runs `tsao bench` on every quality level at 1920x1080 and 1280x720 on the first GPU (or
# --device N), writing build/gpu-bench.json. Record the table, with the GPU's name, in
# docs/log/PERFORMANCE.md and the current state in docs/PERFORMANCE.md.
#   scripts/gpu-bench.sh [--device N] [--frames N]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
args=()
while (($#)); do
  case $1 in
    --device | --frames) args+=("$1" "$2"); shift 2 ;;
    *) echo "usage: $0 [--device N] [--frames N]" >&2; exit 2 ;;
  esac
done
if ! command -v cmake >/dev/null || ! dpkg-query -W libembree-dev >/dev/null 2>&1; then
  "$root/scripts/setup.sh"
fi
cmake -S "$root" -B "$root/build/release" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$root/build/release" --target tsao_cli
"$root/build/release/tsao" info || true
exec "$root/build/release/tsao" bench --backend vulkan --size 1920x1080 --size 1280x720 \
  --json "$root/build/gpu-bench.json" "${args[@]}"
