#!/usr/bin/env bash
# svg360 batch as a catalogue user meets it (issue 19): the dev and stress sets plus one crashing
# and one hanging item (the SVG360_TEST_*_ON hooks of `svg360 run`), small views to keep it quick.
#   - every good item ok, the two bad ones failed as crash and timeout, exit code 3;
#   - kill -9 of the batch in the middle: no item process survives it, --resume ends with the
#     same final ledger as the uninterrupted batch, nothing done twice, no half-written folder;
#   - shards 0/3, 1/3, 2/3 (one through each engine's environment) cover the set exactly once;
#   - GNU parallel's one-liner from docs/scale.md, when parallel is installed;
#   - batch-report merges them and writes the catalogue page.
# Usage: batch_test.sh path/to/svg360 path/to/shared/data
set -u
BIN=$1
DATA=$2
if [ -z "$DATA" ] || [ ! -d "$DATA/dev" ]; then
  echo "skipped: needs $2/dev (the shared data lives beside the checkout, in ../shared/data)"
  exit 77
fi
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source "$(dirname "$0")/check.sh"
absent() { ! grep -q "$@"; }
# The final status of every item, "key status class" sorted, from batch-report's JSON.
statuses() { "$BIN" batch-report "$@" --html "$T/scratch.html" --json - 2>/dev/null | sed -n '/"status": {/,/}/p' | grep '": "' | sort; }

mkdir -p "$T/set/dev" "$T/set/stress"
cp "$DATA"/dev/*.svg "$T/set/dev/"
cp "$DATA"/stress/*.svg "$T/set/stress/"
cp "$DATA/dev/fluent-emoji-flat__banana.svg" "$T/set/crash.svg"
cp "$DATA/dev/fluent-emoji-flat__banana.svg" "$T/set/hang.svg"
total=$(find "$T/set" -name '*.svg' | wc -l)
export SVG360_TEST_CRASH_ON=crash.svg SVG360_TEST_HANG_ON=hang.svg
# BATCH_TEST_DEFAULT_OPTIONS=1: the items at svg360's default options (51 views at 512 px) and a
# 60 s time limit, as measured for docs/scale.md; by default small views to keep ctest quick.
if [ -n "${BATCH_TEST_DEFAULT_OPTIONS:-}" ]; then
  RUN=(--item-timeout 60 --no-progress)
else
  RUN=(--size 128 --grid "yaw=0:359:45,pitch=0:0:1" --item-timeout 5 --no-progress)
fi

# 1. The whole set in one go.
s0=$(date +%s.%N)
"$BIN" batch "$T/set" -o "$T/full" --jobs 2 "${RUN[@]}" 2>"$T/full.log"
code=$?
echo "full batch: $total items in $(awk -v s="$s0" -v e="$(date +%s.%N)" 'BEGIN { printf "%.1f", e - s }') s"
check "batch with failures exits 3 (got $code)" [ "$code" -eq 3 ]
statuses "$T/full" >"$T/full.status"
check "every item has a final status ($(wc -l <"$T/full.status") of $total)" [ "$(wc -l <"$T/full.status")" -eq "$total" ]
check "the crashing item failed as a crash" grep -q '"crash": "failed crash"' "$T/full.status"
check "the hanging item failed as a timeout" grep -q '"hang": "failed timeout"' "$T/full.status"
check "every other item is ok" [ "$(grep -c '"ok ok"' "$T/full.status")" -eq $((total - 2)) ]
check "the crash's message names the signal" grep -q 'SIGABRT' "$T/full/batch.jsonl"
check "the folders are the families: dev/<name>/manifest.json" [ -f "$T/full/dev/fluent-emoji-flat__banana/manifest.json" ]
check "the crashing item left no folder" [ ! -e "$T/full/crash" ]
check "the hanging item left no folder" [ ! -e "$T/full/hang" ]

# 2. kill -9 in the middle, then --resume.
"$BIN" batch "$T/set" -o "$T/killed" --jobs 2 "${RUN[@]}" 2>/dev/null &
pid=$!
for _ in $(seq 1 600); do
  [ -f "$T/killed/batch.jsonl" ] && [ "$(wc -l <"$T/killed/batch.jsonl")" -ge 20 ] && break
  sleep 0.1
done
kill -9 "$pid"
wait "$pid" 2>/dev/null
sleep 0.5
lines_before=$(wc -l <"$T/killed/batch.jsonl")
check "the batch was killed in the middle ($lines_before of $total ledgered)" [ "$lines_before" -lt "$total" ]
check "no item process outlived the batch" [ -z "$(pgrep -f "run $T/set" || true)" ]
s0=$(date +%s.%N)
"$BIN" batch "$T/set" -o "$T/killed" --jobs 2 --resume "${RUN[@]}" 2>"$T/resume.log"
check "the resumed batch exits 3 like the full one" [ $? -eq 3 ]
echo "killed after $lines_before ledger lines; the resume ran the rest in $(awk -v s="$s0" -v e="$(date +%s.%N)" 'BEGIN { printf "%.1f", e - s }') s"
statuses "$T/killed" >"$T/killed.status"
check "resumed final ledger = uninterrupted final ledger" diff "$T/full.status" "$T/killed.status"
"$BIN" batch-report "$T/killed" >"$T/killed.report" 2>&1
check "nothing was done twice" absent "more than once" "$T/killed.report"
check "no half-written folder (.NAME.tmp-PID) is left" [ -z "$(find "$T/killed" -name '.*.tmp-*')" ]
oks=$(grep -c '"status":"ok"' "$T/killed/batch.jsonl")
check "each good item ledgered ok exactly once ($oks)" [ "$oks" -eq $((total - 2)) ]
"$BIN" batch "$T/set" -o "$T/killed" --jobs 2 --resume "${RUN[@]}" 2>/dev/null
check "a second --resume reruns only the two failures" [ "$(grep -c '"status":"ok"' "$T/killed/batch.jsonl")" -eq "$oks" ]
check "a batch over an existing ledger without --resume or --force is refused (2)" \
  bash -c '"$0" batch "$1" -o "$2" --no-progress >/dev/null 2>&1; [ $? -eq 2 ]' "$BIN" "$T/set/dev" "$T/killed"

# 3. Shards: 0/3 explicit, 1/3 as Slurm gives it, 2/3 as a Kubernetes Indexed Job gives it.
unset SVG360_TEST_CRASH_ON SVG360_TEST_HANG_ON
rm "$T/set/crash.svg" "$T/set/hang.svg"
rm -rf "$T/set/stress"
"$BIN" batch "$T/set" -o "$T/shards" --shard 0/3 "${RUN[@]}" 2>/dev/null
SLURM_ARRAY_TASK_ID=11 SLURM_ARRAY_TASK_MIN=10 SLURM_ARRAY_TASK_COUNT=3 \
  "$BIN" batch "$T/set" -o "$T/shards" --shard auto "${RUN[@]}" 2>/dev/null
JOB_COMPLETION_INDEX=2 "$BIN" batch "$T/set" -o "$T/shards" --shard auto/3 "${RUN[@]}" 2>/dev/null
check "three shard ledgers" [ "$(ls "$T/shards"/batch.shard-*-of-3.jsonl | wc -l)" -eq 3 ]
"$BIN" batch-report "$T/shards" >"$T/shards.report"
check "the shards cover the dev set exactly once, all ok" grep -q "^40 items: 40 ok, 0 failed" "$T/shards.report"
check "the catalogue page has a card per family" [ "$(grep -c '<li><a href=' "$T/shards/index.html")" -eq 40 ]

# 4. GNU parallel on one machine: the docs/scale.md one-liner (4 shards into 4 folders, merged).
if command -v parallel >/dev/null 2>&1; then
  parallel --will-cite -j 2 "$BIN" batch "$T/set" -o "$T/par/{}" --shard {}/4 --threads 1 "${RUN[@]}" ::: 0 1 2 3 2>/dev/null
  "$BIN" batch-report "$T"/par/* --html "$T/par/index.html" >"$T/par.report"
  check "GNU parallel: 4 shards merged, 40 ok" grep -q "^40 items: 40 ok, 0 failed" "$T/par.report"
else
  echo "skip: GNU parallel not installed (scripts/install-deps.sh --scale)"
fi

check_summary batch
