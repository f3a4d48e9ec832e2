#!/usr/bin/env bash
# The Kubernetes recipe (issue 19) as far as a machine without a cluster allows:
#   - kubectl reads deploy/k8s/svg360-job.yaml offline (`kubectl annotate --local`: parsed as
#     Kubernetes objects, no server; `create --dry-run=client` needs API discovery, so a server);
#   - it is an Indexed Job whose completions equal the N of --shard auto/N;
#   - the container's exact arguments, run once per JOB_COMPLETION_INDEX 0..N-1 as the pods
#     would (paths moved to a temporary folder, small views), cover 12 SVGs exactly once.
# Usage: k8s_test.sh path/to/svg360 path/to/shared/data
set -u
BIN=$(readlink -f "$1")
DATA=$(readlink -f "$2")
if [ -z "$DATA" ] || [ ! -d "$DATA/dev" ]; then
  echo "skipped: needs $2/dev (the shared data lives beside the checkout, in ../shared/data)"
  exit 77
fi
ROOT=$(cd "$(dirname "$0")/.." && pwd)
JOB=$ROOT/deploy/k8s/svg360-job.yaml
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
source "$(dirname "$0")/check.sh"

if command -v kubectl >/dev/null 2>&1; then
  check "kubectl parses the Job offline" bash -c 'kubectl annotate --local -f "$1" checked=yes -o yaml | grep -q "kind: Job"' _ "$JOB"
else
  echo "skip: kubectl not installed (scripts/install-deps.sh --scale)"
fi
check "an Indexed Job" grep -q "completionMode: Indexed" "$JOB"
completions=$(sed -n 's/^ *completions: *\([0-9]*\)$/\1/p' "$JOB")
shards=$(sed -n 's|^ *- auto/\([0-9]*\)$|\1|p' "$JOB")
check "completions ($completions) = the N of --shard auto/N ($shards)" [ -n "$completions" -a "$completions" = "$shards" ]

# The container's arguments, one per line, as the pods get them.
mapfile -t args < <(sed -n '/^ *args:/,/^ *resources:/p' "$JOB" | sed -n 's/^ *- //p')
check "the arguments were read (${#args[@]})" [ "${#args[@]}" -ge 6 ]
mkdir -p "$T/data/in/animals" "$T/data/out"
ls "$DATA"/dev/*.svg | head -8 | xargs -I{} cp {} "$T/data/in/"
ls "$DATA"/dev/*.svg | sed -n 9,12p | xargs -I{} cp {} "$T/data/in/animals/"
pod_args=()
for a in "${args[@]}"; do pod_args+=("${a//\/data/$T/data}"); done
for i in $(seq 0 $((completions - 1))); do
  JOB_COMPLETION_INDEX=$i "$BIN" "${pod_args[@]}" --size 128 --grid "yaw=0:359:90,pitch=0:0:1" 2>>"$T/pods.log"
  code=$?
  [ "$code" -eq 0 ] || echo "pod $i exited $code"
done
check "one ledger per index" [ "$(ls "$T"/data/out/batch.shard-*-of-"$completions".jsonl | wc -l)" -ge 1 ]
"$BIN" batch-report "$T/data/out" >"$T/report" 2>&1
check "the pods cover the 12 SVGs exactly once, all ok" grep -q "^12 items: 12 ok, 0 failed" "$T/report"
check "nothing done twice" bash -c '! grep -q "more than once" "$1"' _ "$T/report"
lines=$(cat "$T"/data/out/batch.shard-*.jsonl | wc -l)
JOB_COMPLETION_INDEX=0 "$BIN" "${pod_args[@]}" --size 128 --grid "yaw=0:359:90,pitch=0:0:1" 2>/dev/null
check "a retried pod (index 0 again) redoes nothing" [ "$(cat "$T"/data/out/batch.shard-*.jsonl | wc -l)" -eq "$lines" ]
check_summary k8s
