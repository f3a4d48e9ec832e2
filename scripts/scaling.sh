#!/usr/bin/env bash
# The scaling table of docs/benchmarks.md (issue 20): `svg360 run` on one SVG at --size 256 / 512 /
# 1024 / 2048 with the default 51 views, and at 512 px with grids of 51 / 204 / 816 views; wall
# time and peak resident memory of the whole command (GNU time), written to bench/scaling.json.
# usage: scripts/scaling.sh [SVG] [SVG360 BINARY] [JSON] [BASELINE BINARY] [BASELINE JSON]
#   (defaults: examples/dolphin.svg, build/svg360, bench/scaling.json; with a baseline binary each
#   row is run with both, one right after the other, so that both see the same machine load)
set -euo pipefail
cd "$(dirname "$0")/.."
SVG=${1:-examples/dolphin.svg}
BIN=${2:-build/svg360}
JSON=${3:-bench/scaling.json}
BASE_BIN=${4:-}
BASE_JSON=${5:-bench/scaling-baseline.json}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
GRID_204="yaw=0:360:30,pitch=-80:80:10"   # 12 yaws x 17 pitches
GRID_816="yaw=0:360:7.5,pitch=-80:80:10"  # 48 yaws x 17 pitches
rows=()
base_rows=()
run() {  # size grid-name grid-spec: the row with BIN, then (if given) with BASE_BIN
  measure "$BIN" "$@"
  rows+=("$row")
  if [ -n "$BASE_BIN" ]; then
    measure "$BASE_BIN" "$@"
    base_rows+=("$row")
  fi
}
measure() {  # binary size grid-name grid-spec -> $row
  local BIN=$1
  shift
  local log="$OUT/log"
  /usr/bin/time -f "%e %M" -o "$OUT/time" "$BIN" -v run "$SVG" -o "$OUT/family" --force --size "$1" --grid "$3" 2>"$log" >/dev/null
  read -r wall kib <"$OUT/time"
  local views px
  views=$(grep -o '"index"' "$OUT/family/manifest.json" | wc -l)
  px=$(python3 -c "import json;print(json.load(open('$OUT/family/manifest.json'))['size'])")
  local stages
  stages=$(grep -oE 'render [0-9.]+ \+ vectorize [0-9.]+' "$log" | awk '{print $2, $5}')
  echo "$BIN size $1 grid $2: $views views of $px px, $wall s, $((kib / 1024)) MiB (render + vectorize CPU s: $stages)" >&2
  row="{\"size\": $1, \"grid\": \"$2\", \"views\": $views, \"view_px\": $px, \"wall_s\": $wall, \"peak_mib\": $((kib / 1024)), \"render_cpu_s\": $(echo "$stages" | cut -d' ' -f1), \"vectorize_cpu_s\": $(echo "$stages" | cut -d' ' -f2)}"
}
for size in 256 512 1024 2048; do run "$size" 51 default; done
run 512 204 "$GRID_204"
run 512 816 "$GRID_816"
write() {  # json rows...
  local out=$1
  shift
  {
    echo "{\"svg\": \"$(basename "$SVG")\", \"rows\": ["
    (IFS=,; echo "$*")
    echo "]}"
  } | python3 -m json.tool >"$out"
  echo "wrote $out" >&2
}
mkdir -p bench
write "$JSON" "${rows[@]}"
if [ -n "$BASE_BIN" ]; then write "$BASE_JSON" "${base_rows[@]}"; fi
