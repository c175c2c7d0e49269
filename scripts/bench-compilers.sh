#!/usr/bin/env bash
# The CPU backend under both compilers, in one sitting: builds tsao_bench_cpu with the clang
# preset (build/release) and the g++ preset (build/gcc), then runs the two in turns, twice, so
# that their figures can be compared (docs/log/PERFORMANCE.md, "2026-12-18 (g++)").
# Usage: scripts/bench-compilers.sh [BENCHMARK_FILTER]   (default: the defaults, medium and the
# accumulating preset at 1080p, and the first frame)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
filter=${1:-'BM_(Article|Medium|Accumulate|FirstFrame)/1920'}
"$root/scripts/setup.sh"
cd "$root"
for preset in release gcc; do
  if [[ ! -f build/$preset/build.ninja ]]; then
    cmake --preset "$preset" >/dev/null
  fi
  echo "building tsao_bench_cpu ($preset)" >&2
  cmake --build --preset "$preset" --target tsao_bench_cpu >/dev/null
done
for round in 1 2; do
  for preset in release gcc; do
    echo "== build/$preset, round $round"
    "build/$preset/tsao_bench_cpu" --benchmark_filter="$filter" --benchmark_min_time=1 2>&1 |
      grep -E '^(compiler|BM_)'
  done
done
