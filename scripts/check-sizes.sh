#!/usr/bin/env bash
# Checks the house rule on size (CONTRIBUTING.md, "Size"): no C++ file over about 600 lines and
# no function over about 100, unless the file says why. Fails past 650 lines a file or 110 a
# function (the margin is the "about"); names each one.
#   - a file is exempt when a comment in it mentions "the 600-line guide";
#   - a function is exempt when a comment in the 4 lines above it mentions "the 100-line guide".
# A function is a brace block opened at namespace or class level after a ')'. Clang-formatted
# code (Format.ClangFormatClean) keeps that simple test reliable.
# Usage: scripts/check-sizes.sh [SOURCE_DIR]   (ctest runs it as Sizes.FilesAndFunctions)
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.h' | grep -v '^shaders/')
else
  mapfile -t files < <(find apps bench examples fuzz include src tests tools -name '*.cpp' -o -name '*.h' 2>/dev/null | sort)
fi
awk -v maxFile=650 -v maxFn=110 '
  FNR == 1 {
    if (prev != "") finishFile()
    prev = FILENAME; depth = 0; exemptFile = 0; delete kind; delete start; delete text
  }
  {
    text[FNR] = $0
    if ($0 ~ /the 600-line guide/) exemptFile = 1
    line = $0
    gsub(/"([^"\\]|\\.)*"/, "\"\"", line)
    gsub(/'\''([^'\''\\]|\\.)'\''/, "x", line)
    sub(/\/\/.*/, "", line)
    for (i = 1; i <= length(line); i++) {
      c = substr(line, i, 1)
      if (c == "{") {
        k = "other"
        outer = 1
        for (d = 1; d <= depth; d++) if (kind[d] != "ns" && kind[d] != "cls") outer = 0
        if (line ~ /^[ \t]*(namespace|extern)/) k = "ns"
        else if (line ~ /^[ \t]*(struct|class|enum|union)[ \t]/) k = "cls"
        else if (outer && (index(line, ")") || index(text[FNR - 1], ")")) && line !~ /=[^=]*\{/) k = "fn"
        depth++; kind[depth] = k; start[depth] = FNR
      } else if (c == "}" && depth > 0) {
        if (kind[depth] == "fn") {
          n = FNR - start[depth] + 1
          s = start[depth]
          exempt = 0
          for (j = s - 4; j < s; j++) if (j > 0 && text[j] ~ /the 100-line guide/) exempt = 1
          if (n > maxFn && !exempt) {
            printf "%s:%d: a function of %d lines (at most about 100; split it, or say why above it with \"the 100-line guide\")\n", FILENAME, s, n > "/dev/stderr"
            bad++
          }
        }
        depth--
      }
    }
  }
  function finishFile() {
    if (FNR_last > maxFile && !exemptFile) {
      printf "%s: %d lines (at most about 600; split it, or say why in it with \"the 600-line guide\")\n", prev, FNR_last > "/dev/stderr"
      bad++
    }
  }
  { FNR_last = FNR }
  END {
    finishFile()
    if (bad > 0) { printf "%d size rule breaks\n", bad > "/dev/stderr"; exit 1 }
    printf "%d files within the size rule\n", ARGC - 1
  }
' "${files[@]}"
