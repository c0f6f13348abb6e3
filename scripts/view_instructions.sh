#!/usr/bin/env bash
# Instructions one later view costs, counted by cachegrind (repeatable, unlike times):
# a turntable of 2 and one of 4 frames of MESH on one thread; the difference over 2 is
# what each further view adds (the frames at 90° and 270°). For each BIN given (compare
# two builds in one call).
#
#   scripts/view_instructions.sh ../shared/meshes/stanford-dragon.obj target/release/linework /tmp/old/linework
set -euo pipefail
mesh=$1; shift
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
count() {  # BIN FRAMES -> total instructions
  valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file="$tmp/cg.out" \
    "$1" draw "$mesh" --threads 1 --turntable "$2" -o "$tmp/out-{n}.svg" 2>"$tmp/log" >/dev/null
  grep -o 'I *refs: *[0-9,]*' "$tmp/log" | tr -dc '0-9'
}
for bin in "$@"; do
  two=$(count "$bin" 2)
  four=$(count "$bin" 4)
  echo "$(basename "$mesh") $bin: $(( (four - two) / 2 )) instructions per later view ($two for two)"
done
