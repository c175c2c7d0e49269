#!/usr/bin/env bash
# Runs `tsao compare` with one set of presets on the eight scenes the measurements in
# docs/log/DECISIONS.md and docs/TUNING.md use: the five built-in ones and, when
# ../shared/data/scenes is there, Sponza, the Conference room and the Cornell box.
#
#   scripts/measure-scenes.sh OUT PRESETS [compare options...]
#
# e.g. scripts/measure-scenes.sh /tmp/m default,seed,sao --set intensity=0.4
# The hall runs at 640x360 for 96 frames (truth every 24), the others at 320x180 for 64 (truth
# every 16); each scene's compare.json lands in OUT/SCENE/. Prints each scene's table.
# TSAO_MEASURE_HALL and TSAO_MEASURE_SCENES replace those options (for example
# "--size 640x360 --frames 64 --truth-every 16" for both: every scene at one size).
# TSAO_MEASURE_BIN runs another tsao binary (a copy, so that rebuilding does not change a
# measurement under way).
set -euo pipefail
if [[ $# -lt 2 ]]; then
  sed -n 2,12p "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
root=$(cd "$(dirname "$0")/.." && pwd)
out=$1
presets=$2
shift 2
tsao="${TSAO_MEASURE_BIN:-$root/build/release/tsao}"
[[ -x "$tsao" ]] || "$root/scripts/build.sh" --target tsao_cli
scenes="$root/../shared/data/scenes"
mkdir -p "$out"
printf '{"scale": 0.003}\n' >"$out/conference-shot.json"

run() {
  local name=$1
  shift
  echo "== $name"
  "$tsao" compare -q --no-images --no-html --presets "$presets" --out "$out/$name" "$@"
}
read -r -a small <<<"${TSAO_MEASURE_SCENES:---size 320x180 --frames 64 --truth-every 16}"
read -r -a hall <<<"${TSAO_MEASURE_HALL:---size 640x360 --frames 96 --truth-every 24}"
run hall --scene hall "${hall[@]}" "$@"
for s in close-pass rolling-ball disocclusion corner; do
  run "$s" --scene "$s" "${small[@]}" "$@"
done
if [[ -d "$scenes" ]]; then
  run sponza --scene "$scenes/sponza-dabrovic/sponza.glb" "${small[@]}" "$@"
  run conference --scene "$scenes/conference/conference.glb" --shot "$out/conference-shot.json" "${small[@]}" "$@"
  run cornell --scene "$scenes/cornell-box/CornellBox-Original.glb" "${small[@]}" "$@"
else
  echo "($scenes not found: the glTF scenes are skipped)"
fi
