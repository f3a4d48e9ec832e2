#!/usr/bin/env bash
# Where a run's time goes (issue 20): `perf record` (Debian linux-perf) of `svg360 run` on one SVG
# with one thread, summarised as the top symbols by self time into bench/profile.txt.
# usage: scripts/profile.sh [SVG] [SVG360 BINARY]   (defaults: examples/dolphin.svg, build/svg360)
set -euo pipefail
cd "$(dirname "$0")/.."
SVG=${1:-examples/dolphin.svg}
BIN=${2:-build/svg360}
command -v perf >/dev/null || { echo "profile.sh: perf is missing (apt-get install linux-perf)" >&2; exit 2; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
perf record -q -o "$TMP/perf.data" "$BIN" --threads 1 run "$SVG" -o "$TMP/family" --force >/dev/null 2>&1
mkdir -p bench
{
  echo "perf record, svg360 --threads 1 run $(basename "$SVG") (51 views, 512 px); self time by symbol:"
  perf report -i "$TMP/perf.data" --no-children --sort dso,symbol --stdio 2>/dev/null |
    grep -E '^ +[0-9]+\.[0-9]+%' | awk 'NR <= 20' | sed -E 's/ +/ /g; s/\(svg360::.*//; s/^ //; s/ - - *$//' | cut -c1-110
} >bench/profile.txt
cat bench/profile.txt
