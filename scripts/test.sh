#!/usr/bin/env bash
# Quick start (b): set up, build everything, and run the whole test suite with ctest:
#   1. the release build (clang, the supported build): every test;
#   2. the gcc preset (g++, what a plain `cmake -B build` gives users): every test, so that a
#      change that breaks g++ fails here and in CI rather than for a user;
#   3. the asan preset (clang, AddressSanitizer + UBSan): every test again, then each libFuzzer
#      target for TSAO_FUZZ_SECONDS seconds (default 30) from its seed corpus (fuzz/corpus/).
# `scripts/test.sh --quick` runs step 1 only. Extra arguments go to every ctest run.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
quick=0
args=()
for a in "$@"; do
  if [[ $a == --quick ]]; then quick=1; else args+=("$a"); fi
done
jobs=$(nproc)
"$root/scripts/build.sh"
cd "$root"
echo "== release build: all tests" >&2
ctest --test-dir build/release --output-on-failure -j"$jobs" "${args[@]}"
if ((quick)); then
  exit 0
fi
echo "== gcc build (g++): all tests" >&2
if [[ ! -f build/gcc/build.ninja ]]; then
  cmake --preset gcc >/dev/null
fi
cmake --build --preset gcc
ctest --test-dir build/gcc --output-on-failure -j"$jobs" "${args[@]}"
echo "== asan build (AddressSanitizer + UBSan): all tests and the fuzz targets" >&2
if [[ ! -f build/asan/build.ninja ]]; then
  cmake --preset asan >/dev/null
fi
cmake -S . -B build/asan -DTSAO_FUZZ_SECONDS="${TSAO_FUZZ_SECONDS:-30}" >/dev/null
cmake --build --preset asan
ctest --test-dir build/asan --output-on-failure -j"$jobs" "${args[@]}"
