#!/usr/bin/env bash
# Builds and runs the integration example as an outside project would consume tsao:
#   consume.sh find_package   SOURCE_DIR BUILD_DIR WORK_DIR  -- after `cmake --install BUILD_DIR`
#   consume.sh add_subdirectory SOURCE_DIR BUILD_DIR WORK_DIR -- with tsao's source as a subdirectory
set -euo pipefail
mode=$1 src=$2 build=$3 work=$4
rm -rf "$work"
mkdir -p "$work"
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
case $mode in
  find_package)
    cmake --install "$build" --prefix "$work/prefix" >/dev/null
    cmake -S "$src/examples/vulkan_integration" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$work/prefix" "${launcher[@]}" >/dev/null
    ;;
  add_subdirectory)
    cmake -S "$src/examples/vulkan_integration" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DTSAO_SOURCE_DIR="$src" "${launcher[@]}" >/dev/null
    ;;
  *) echo "unknown mode $mode" >&2; exit 2 ;;
esac
cmake --build "$work/build" >/dev/null
"$work/build/tsao_vulkan_integration"
