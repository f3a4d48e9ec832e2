#!/usr/bin/env bash
# Catalogue throughput (issue 19), all in one run on this machine: N copies of the dev set
# (default 5: 200 SVGs), default run options, timed three ways:
#   loop    a plain shell loop of `svg360 run` (the baseline: what users did before batch)
#   jobs1   svg360 batch --jobs 1 (one child at a time, all cores each)
#   jobs2   svg360 batch --jobs 2 (two children, one core each)
# Prints items per minute and the isolation overhead per item (jobs1 against the loop).
# Usage: scripts/batch-benchmark.sh path/to/svg360 [COPIES] [--json FILE]
set -euo pipefail
BIN=$(readlink -f "$1")
COPIES=${2:-5}
JSON=${4:-}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
DATA=$ROOT/../shared/data
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
for c in $(seq 1 "$COPIES"); do mkdir -p "$T/in/copy$c" && cp "$DATA"/dev/*.svg "$T/in/copy$c/"; done
items=$(find "$T/in" -name '*.svg' | wc -l)
now() { date +%s.%N; }

start=$(now)
find "$T/in" -name '*.svg' | sort | while read -r f; do
  rel=${f#"$T/in/"}
  "$BIN" run "$f" -o "$T/loop/${rel%.svg}" 2>/dev/null
done
loop=$(awk -v s="$start" -v e="$(now)" 'BEGIN { print e - s }')

start=$(now)
"$BIN" batch "$T/in" -o "$T/jobs1" --jobs 1 --no-progress 2>/dev/null
jobs1=$(awk -v s="$start" -v e="$(now)" 'BEGIN { print e - s }')

start=$(now)
"$BIN" batch "$T/in" -o "$T/jobs2" --jobs 2 --no-progress 2>/dev/null
jobs2=$(awk -v s="$start" -v e="$(now)" 'BEGIN { print e - s }')

ok1=$(grep -c '"status":"ok"' "$T/jobs1/batch.jsonl")
ok2=$(grep -c '"status":"ok"' "$T/jobs2/batch.jsonl")
same=$(diff -rq "$T/loop" "$T/jobs1" -x batch.jsonl -x options.json >/dev/null && echo yes || echo no)
awk -v n="$items" -v loop="$loop" -v j1="$jobs1" -v j2="$jobs2" -v ok1="$ok1" -v ok2="$ok2" -v same="$same" -v cores="$(nproc)" 'BEGIN {
  printf "%d SVGs (%d cores), default options\n", n, cores
  printf "| way | wall s | items/min | s per item | vs loop |\n|---|---|---|---|---|\n"
  printf "| shell loop of svg360 run | %.1f | %.1f | %.3f | 1.00 |\n", loop, n / loop * 60, loop / n
  printf "| svg360 batch --jobs 1 | %.1f | %.1f | %.3f | %.2f |\n", j1, n / j1 * 60, j1 / n, loop / j1
  printf "| svg360 batch --jobs 2 | %.1f | %.1f | %.3f | %.2f |\n", j2, n / j2 * 60, j2 / n, loop / j2
  printf "isolation overhead (jobs 1 against the loop): %+.3f s per item = %+.1f %% of the loop'"'"'s time per item\n", (j1 - loop) / n, (j1 - loop) / loop * 100
  printf "ok: %d and %d of %d; batch outputs byte-identical to the loop'"'"'s: %s\n", ok1, ok2, n, same
}'
if [ -n "$JSON" ]; then
  printf '{"items": %d, "loop_s": %s, "jobs1_s": %s, "jobs2_s": %s, "ok_jobs1": %d, "ok_jobs2": %d, "same_bytes": "%s"}\n' \
    "$items" "$loop" "$jobs1" "$jobs2" "$ok1" "$ok2" "$same" >"$JSON"
fi
