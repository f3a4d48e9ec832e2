#!/usr/bin/env bash
# The scaling table of docs/benchmarks.md (issue 20): `svg360 run` on one SVG at --size 256 / 512 /
# 1024 / 2048 with the default 51 views, and at 512 px with grids of 51 / 204 / 816 views; wall
# time and peak resident memory of the whole command (GNU time), written to bench/scaling.json.
# usage: scripts/scaling.sh [SVG] [SVG360 BINARY] [JSON]
#   (defaults: examples/dolphin.svg, build/svg360, bench/scaling.json; make bench also runs the
#   baseline build, if there is one, into bench/scaling-baseline.json)
set -euo pipefail
cd "$(dirname "$0")/.."
SVG=${1:-examples/dolphin.svg}
BIN=${2:-build/svg360}
JSON=${3:-bench/scaling.json}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
GRID_204="yaw=0:360:30,pitch=-80:80:10"   # 12 yaws x 17 pitches
GRID_816="yaw=0:360:7.5,pitch=-80:80:10"  # 48 yaws x 17 pitches
rows=()
run() {  # size grid-name grid-spec
  local log="$OUT/log"
  /usr/bin/time -f "%e %M" -o "$OUT/time" "$BIN" -v run "$SVG" -o "$OUT/family" --force --size "$1" --grid "$3" 2>"$log" >/dev/null
  read -r wall kib <"$OUT/time"
  local views px
  views=$(grep -o '"index"' "$OUT/family/manifest.json" | wc -l)
  px=$(python3 -c "import json;print(json.load(open('$OUT/family/manifest.json'))['size'])")
  local stages
  stages=$(grep -oE 'render [0-9.]+ \+ vectorize [0-9.]+' "$log" | awk '{print $2, $5}')
  echo "size $1 grid $2: $views views of $px px, $wall s, $((kib / 1024)) MiB (render + vectorize CPU s: $stages)" >&2
  rows+=("{\"size\": $1, \"grid\": \"$2\", \"views\": $views, \"view_px\": $px, \"wall_s\": $wall, \"peak_mib\": $((kib / 1024)), \"render_cpu_s\": $(echo "$stages" | cut -d' ' -f1), \"vectorize_cpu_s\": $(echo "$stages" | cut -d' ' -f2)}")
}
for size in 256 512 1024 2048; do run "$size" 51 default; done
run 512 204 "$GRID_204"
run 512 816 "$GRID_816"
mkdir -p bench
{
  echo "{\"svg\": \"$(basename "$SVG")\", \"rows\": ["
  (IFS=,; echo "${rows[*]}")
  echo "]}"
} | python3 -m json.tool >"$JSON"
echo "wrote $JSON" >&2
