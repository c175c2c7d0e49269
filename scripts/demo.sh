#!/usr/bin/env bash
# Quick start (a): set up, build, and run `tsao demo` on the built-in scene. Arguments go to
# `tsao demo` (default output folder: ./tsao-demo).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh" --target tsao_cli
exec "$root/build/release/tsao" demo "$@"
