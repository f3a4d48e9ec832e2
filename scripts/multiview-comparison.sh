#!/usr/bin/env bash
# The paper's Tables 2 and 4 on our machine: whole families, measured with `svg360 eval`.
#   svg360              --segmentation labels (the default)
#   svg360 spatial | tracking | auto | none    the propagation modes (SVG360 §3.2 and ablations)
#   VTracer per view    the naive baseline the paper argues against: the same rendered views
#                       (svg360 run --keep-rasters), each vectorized on its own by VTracer
# Writes bench/multiview.json and prints a Markdown table (used by scripts/benchmark-report.sh).
#
# usage: scripts/multiview-comparison.sh OUT_JSON SVG...
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:?usage: multiview-comparison.sh OUT_JSON SVG...}
shift
BIN=build/svg360
BASE=../shared/baselines
BD=$PWD/build/baselines
bash scripts/install-deps.sh --baselines
[ -d "$BD/node_modules/vtracer-wasm" ] || bash "$BASE/install.sh" "$BD" >/dev/null
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
echo "[" >"$W/all.json"
first=1
for svg in "$@"; do
  name=$(basename "$svg" .svg)
  echo "multiview: $name" >&2
  for mode in labels spatial tracking auto none; do
    extra=()
    [ "$mode" = labels ] && extra=(--keep-rasters)
    "$BIN" run "$svg" -o "$W/$mode" --segmentation "$mode" "${extra[@]}" >/dev/null 2>&1
    "$BIN" eval "$W/$mode" >"$W/$mode.json"
  done
  rm -rf "$W/vtracer"
  cp -r "$W/labels" "$W/vtracer"
  for png in "$W/labels/rasters"/*.png; do
    stem=$(basename "$png" .png)
    BASELINES_DIR="$BD" node "$BASE/vtracer.mjs" "$png" "$W/vtracer/views/$stem.svg" >/dev/null 2>&1
  done
  "$BIN" eval "$W/vtracer" >"$W/vtracer.json"
  for tool in labels spatial tracking auto none vtracer; do
    [ $first = 1 ] || echo "," >>"$W/all.json"
    first=0
    printf '{"file": "%s", "tool": "%s", "metrics": ' "$name" "$tool" >>"$W/all.json"
    cat "$W/$tool.json" >>"$W/all.json"
    echo "}" >>"$W/all.json"
  done
  rm -rf "$W"/labels "$W"/spatial "$W"/tracking "$W"/auto "$W"/none "$W"/vtracer
done
echo "]" >>"$W/all.json"
mkdir -p "$(dirname "$OUT")"
python3 -m json.tool "$W/all.json" >"$OUT"
echo "wrote $OUT" >&2
