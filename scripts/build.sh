#!/usr/bin/env bash
# Installs what is missing (scripts/setup.sh), then configures and builds tsao (Release, Ninja,
# ccache when present) into build/release. Extra arguments go to `cmake --build`.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
cd "$root"
if [[ ! -f build/release/build.ninja ]]; then
  cmake --preset release >/dev/null
fi
cmake --build --preset release "$@"
