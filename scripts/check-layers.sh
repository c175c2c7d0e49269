#!/usr/bin/env bash
# Checks which way the includes under src/ point (docs/ARCHITECTURE.md, "Layers"):
#   - the library (src/core, src/cpu, src/vulkan) includes no harness or viewer header, src/core
#     neither backend, and neither backend the other;
#   - the harness and the viewer include no private library header (only include/tsao/);
#   - the harness includes no viewer header, and every harness file sits in a layer folder;
#   - each harness layer includes only itself and the layers the table below puts under it;
#   - no file includes itself through any chain of includes (tsort finds the loops).
# Usage: scripts/check-layers.sh [SOURCE_DIR]   (ctest runs it as Layers.IncludesPointDown)
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root/src"
declare -A below=(
  [io]=""
  [scene]="io"
  [formats]="io scene"
  [sources]="io scene formats"
  [metrics]="io scene"
  [vulkan]="io scene"
  [run]="io scene formats sources metrics vulkan"
)
status=0
fail() {
  echo "$1" >&2
  status=1
}
for f in harness/*; do
  [[ -d $f ]] || fail "$f: every harness file belongs in a layer folder (${!below[*]})"
  [[ ! -d $f || -v below[${f#harness/}] ]] || fail "$f: not a layer this script knows; add it to the table"
done
# "file included" for each quoted include that names a file under src/.
edges=$(grep -rHo '^#include "[^"]*"' core cpu vulkan harness viewer | sed 's/:#include "/ /; s/"$//')
pairs=""
while read -r file inc; do
  [[ -f $inc ]] || continue  # tsao/..., shared/..., generated files: not under src/
  pairs+="$inc $file"$'\n'
  from=${file%%/*}
  to=${inc%%/*}
  case $from in
  core | cpu | vulkan)
    [[ $to != harness && $to != viewer ]] || fail "$file includes $inc: the library includes no harness or viewer header"
    [[ $from == "$to" || $to == core || ! -d $to ]] ||
      fail "$file includes $inc: src/$from may include only src/core among the library's folders"
    ;;
  harness | viewer)
    [[ $to != core && $to != cpu && $to != vulkan ]] ||
      fail "$file includes $inc: only the library includes its own private headers (use include/tsao/)"
    ;;
  esac
  [[ ! ($from == harness && $to == viewer) ]] || fail "$file includes $inc: the harness includes no viewer header"
  if [[ $from == harness && $to == harness ]]; then
    fl=$(cut -d/ -f2 <<<"$file")
    tl=$(cut -d/ -f2 <<<"$inc")
    if [[ $fl != "$tl" && " ${below[$fl]-} " != *" $tl "* ]]; then
      fail "$file includes $inc: harness/$fl may include only harness/$fl and: ${below[$fl]:-nothing below it}"
    fi
  fi
done <<<"$edges"
if ! loops=$(tsort <<<"$pairs" 2>&1 >/dev/null) || [[ -n $loops ]]; then
  fail "includes that form a loop: $loops"
fi
[[ $status -ne 0 ]] || echo "includes point down: $(wc -l <<<"$pairs") edges checked"
exit $status
