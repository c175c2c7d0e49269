#!/usr/bin/env bash
# Checks that every C++ file outside shaders/ is as clang-format (the repository's .clang-format,
# Debian 12's clang-format 14) would write it; names each file that is not. The shared shader
# headers are left out: they are also GLSL, which clang-format does not know.
# Usage: scripts/check-format.sh [SOURCE_DIR]   (ctest runs it as Format.ClangFormatClean)
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"
command -v clang-format >/dev/null || { echo "clang-format is missing (scripts/setup.sh installs it)" >&2; exit 1; }
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.h' | grep -v '^shaders/')
else
  mapfile -t files < <(find apps bench examples fuzz include src tests tools -name '*.cpp' -o -name '*.h' | sort)
fi
bad=0
for f in "${files[@]}"; do
  if ! clang-format --dry-run -Werror "$f" >/dev/null 2>&1; then
    echo "$f: not clang-formatted (run: clang-format -i $f)" >&2
    bad=$((bad + 1))
  fi
done
[[ $bad -eq 0 ]] || { echo "$bad of ${#files[@]} files are not clang-formatted" >&2; exit 1; }
echo "${#files[@]} files clang-formatted"
