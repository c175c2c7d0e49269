#!/usr/bin/env bash
# Quick start (b): set up, build everything, and run the whole test suite with ctest.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh"
cd "$root/build/release"
ctest --output-on-failure -j"$(nproc)" "$@"
