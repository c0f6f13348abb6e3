#!/usr/bin/env bash
# Writes the comparison set of drawings to OUT with the linework binary BIN: every mesh of
# assets/ and ../shared/meshes from six views, hidden lines left out and dashed, mesh and
# smooth contours (several views in one process), each mesh's iso view drawn alone (SVG
# and JSON), sheets (SVG and PDF), render PNGs and inspect reports. Two sets written by
# two binaries must be the same file for file: `scripts/same-drawings.sh A B` compares
# them (JSON timings and PDF dates aside, PNGs by pixels).
#
#   scripts/drawings.sh target/release/linework /tmp/drawings-new
set -euo pipefail
bin=$(realpath "$1"); out=$2
cd "$(dirname "$0")/.."
mkdir -p "$out"
meshes=(assets/*.obj ../shared/meshes/*.obj)
for m in "${meshes[@]}"; do
  n=$(basename "$m" .obj)
  for hidden in hide dashed; do
    for contours in mesh smooth; do
      "$bin" draw "$m" --view iso,front,top,left,back,bottom --hidden $hidden \
        --contours $contours -o "$out/$n-$hidden-$contours-{view}.svg"
    done
  done
  "$bin" draw "$m" -o "$out/$n-alone.svg"
  "$bin" draw "$m" --format json -o "$out/$n-alone.json"
  "$bin" draw "$m" --kinds silhouette,crease,boundary,intersection,border --group-by object \
    --perspective -o "$out/$n-persp-all.svg"
  "$bin" inspect "$m" > "$out/$n-inspect.txt"
done
for m in assets/bracket.obj ../shared/meshes/ldraw-car.obj ../shared/meshes/fandisk.obj; do
  n=$(basename "$m" .obj)
  "$bin" sheet "$m" -o "$out/$n-sheet.svg"
  "$bin" sheet "$m" -o "$out/$n-sheet.pdf" --paper A4,landscape
  "$bin" draw "$m" --format pdf --paper A4 -o "$out/$n-draw.pdf"
  "$bin" draw "$m" --format json --view front,top --hidden dashed -o "$out/$n-multi-{view}.json"
  "$bin" inspect "$m" --json > "$out/$n-inspect.json"
  "$bin" inspect "$m" --svg "$out/$n-inspect.svg" --png "$out/$n-inspect.png"
  if [ -n "${WITH_RENDER:-1}" ]; then
    "$bin" render "$m" --size 512x512 -o "$out/$n-render.png"
    "$bin" draw "$m" --underlay tone --size 512x512 -o "$out/$n-underlay.svg"
  fi
done
