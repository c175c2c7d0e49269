#!/usr/bin/env bash
# Checks that g++ vectorizes the CPU backend's row loops: each loop marked TSAO_ROW_LOOP (the
# first `for` after the mark) must have at least one instance that g++ reports as vectorized,
# unless the mark's line says why not with a comment starting "// g++: scalar".
# clang checks its own at build time (-Wpass-failed); g++ has no such warning.
# Usage: check-row-loops-vectorize.sh CXX SOURCE_DIR "FLAGS" FILE[:EXTRA FLAGS]...
# (run by ctest as CpuRows.VectorizeUnderGxx, with the flags CMakeLists.txt gives the library)
set -euo pipefail
cxx=$1
src=$2
read -r -a flags <<<"$3"
shift 3
status=0
for spec in "$@"; do
  file=${spec%%:*}
  extra=()
  [[ $spec == *:* ]] && read -r -a extra <<<"${spec#*:}"
  report=$("$cxx" "${flags[@]}" "${extra[@]}" -fopt-info-vec-optimized -c "$src/$file" -o /dev/null 2>&1) || {
    echo "$file: g++ failed to compile it:" >&2
    echo "$report" | head -20 >&2
    exit 1
  }
  lines=$(awk '/^[[:space:]]*TSAO_ROW_LOOP[[:space:]]*$/ {want = 1; next}
               /^[[:space:]]*TSAO_ROW_LOOP[[:space:]]*\/\/ g\+\+: scalar/ {want = 0; next}
               want && /^[[:space:]]*for \(/ {print NR; want = 0}' "$src/$file")
  [[ -n $lines ]] || { echo "$file: no TSAO_ROW_LOOP loops found" >&2; exit 1; }
  for line in $lines; do
    if grep -q "$file:$line:[0-9]*: optimized: loop vectorized" <<<"$report"; then
      echo "$file:$line vectorized"
    else
      echo "$file:$line: g++ does not vectorize this row loop (see -fopt-info-vec-missed)" >&2
      status=1
    fi
  done
done
exit $status
