#!/usr/bin/env bash
# What a user waits for: the wall time of whole `svg360 run` commands (start-up, stages, writing
# the output folder) over a folder of SVGs, with an earlier build run on each file right after,
# so that both see the same machine load (issue 20). `svg360 bench` times the stages alone.
# Writes a JSON summary (median and max per binary, median per-file ratio) and prints it.
# usage: scripts/run-wall.sh [FOLDER] [SVG360 BINARY] [BASELINE BINARY] [JSON]
#   (defaults: ../shared/data/dev, build/svg360, build-baseline/svg360, bench/run-wall.json)
set -euo pipefail
cd "$(dirname "$0")/.."
DIR=${1:-../shared/data/dev}
BIN=${2:-build/svg360}
BASE=${3:-build-baseline/svg360}
JSON=${4:-bench/run-wall.json}
[ -x "$BIN" ] || { echo "run-wall.sh: $BIN is not an executable" >&2; exit 2; }
[ -x "$BASE" ] || { echo "run-wall.sh: $BASE is not an executable (scripts/build-baseline.sh REV)" >&2; exit 2; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
wall() {  # binary svg -> seconds of `run`, the folder written to $OUT
  local start=$EPOCHREALTIME
  "$1" run "$2" -o "$OUT/family" --force >/dev/null 2>&1 || { echo "run-wall.sh: $1 failed on $2" >&2; exit 1; }
  awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.3f", b - a }'
}
rows=()
for svg in "$DIR"/*.svg; do
  new=$(wall "$BIN" "$svg")
  old=$(wall "$BASE" "$svg")
  rows+=("{\"file\": \"$(basename "$svg")\", \"seconds\": $new, \"baseline_seconds\": $old}")
  echo "$(basename "$svg") $new $old" >&2
done
mkdir -p "$(dirname "$JSON")"
(IFS=,; echo "[${rows[*]}]") | python3 -c '
import json, statistics, sys
rows = json.load(sys.stdin)
new = [r["seconds"] for r in rows]; old = [r["baseline_seconds"] for r in rows]
summary = {"files": len(rows), "binary": sys.argv[2], "baseline": sys.argv[3],
           "median_s": statistics.median(new), "max_s": max(new),
           "baseline_median_s": statistics.median(old), "baseline_max_s": max(old),
           "median_speedup": statistics.median(o / n for o, n in zip(old, new))}
json.dump({"summary": summary, "files": rows}, open(sys.argv[1], "w"), indent=1)
print(json.dumps(summary, indent=1))
' "$JSON" "$BIN" "$BASE"
