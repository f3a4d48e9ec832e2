#!/usr/bin/env bash
# A real Slurm run of deploy/slurm/svg360-array.sh (issue 19): a single-node cluster on localhost
# (munged, slurmctld and slurmd from Debian, a generated slurm.conf with this machine's CPUs, all
# state under a temporary folder), `sbatch --wait --array=0-3` over 24 SVGs, then batch-report:
# every item ok, each exactly once. Needs root (slurmd runs jobs as their user) and
# scripts/install-deps.sh --scale. Usage: slurm_test.sh path/to/svg360 path/to/shared/data
set -u
BIN=$(readlink -f "$1")
DATA=$(readlink -f "$2")
ROOT=$(cd "$(dirname "$0")/.." && pwd)
for tool in munged slurmctld slurmd sbatch sinfo; do
  command -v "$tool" >/dev/null || { echo "slurm_test: $tool missing (scripts/install-deps.sh --scale)"; exit 1; }
done
[ "$(id -u)" -eq 0 ] || { echo "slurm_test: needs root to run slurmd"; exit 1; }
T=$(mktemp -d /tmp/svg360-slurm.XXXXXX)
chmod 755 "$T"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  sleep 0.5
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done
  rm -rf "$T"
}
trap cleanup EXIT
fail=0
die() { echo "FAIL: $*"; for f in "$T"/log/*.log; do echo "== $f"; tail -20 "$f"; done; exit 1; }

host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$T"/{munge,state,spool,log,out,in}
# munge: a fresh key and its own socket, so nothing on the machine is touched.
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge/munge.key"
munged --force --key-file="$T/munge/munge.key" --socket="$T/munge/socket" --pid-file="$T/munge/pid" \
  --log-file="$T/log/munged.log" --seed-file="$T/munge/seed" || die "munged did not start"
pids+=("$(cat "$T/munge/pid")")
port=$((17000 + RANDOM % 2000))
cat >"$T/slurm.conf" <<CONF
ClusterName=svg360test
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$T/munge/socket
CredType=cred/munge
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
InactiveLimit=0
KillWait=5
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=svg360 Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$T/slurm.conf
slurmctld -f "$SLURM_CONF" || die "slurmctld did not start"
sleep 1
pids+=("$(cat "$T/slurmctld.pid")")
slurmd -f "$SLURM_CONF" || die "slurmd did not start"
sleep 1
pids+=("$(cat "$T/slurmd.pid")")
for _ in $(seq 1 60); do
  sinfo -h -o %T 2>/dev/null | grep -qE '^idle' && break
  sleep 0.5
done
sinfo -h -o %T | grep -qE '^idle' || die "the node never became idle: $(sinfo 2>&1)"

# 24 SVGs: the first 24 of the dev set.
ls "$DATA"/dev/*.svg | head -24 | xargs -I{} cp {} "$T/in/"
start=$(date +%s.%N)
sbatch --wait --array=0-3 --cpus-per-task=1 --chdir="$T/out" --output="$T/log/task-%a.log" \
  --export=ALL,SVG360="$BIN" "$ROOT/deploy/slurm/svg360-array.sh" "$T/in" "$T/out" --size 256 >"$T/sbatch.out" \
  || die "sbatch --wait failed: $(cat "$T/sbatch.out")"
end=$(date +%s.%N)
"$BIN" batch-report "$T/out" >"$T/report" 2>&1
cat "$T/report"
grep -q "^24 items: 24 ok, 0 failed" "$T/report" || die "not every item ok"
grep -q "more than once" "$T/report" && die "an item was done twice"
ledgers=$(ls "$T/out"/batch.shard-*-of-4.jsonl | wc -l)
[ "$ledgers" -eq 4 ] || die "expected 4 shard ledgers, found $ledgers"
lines=$(cat "$T/out"/batch.shard-*-of-4.jsonl | wc -l)
[ "$lines" -eq 24 ] || die "expected 24 ledger lines over the shards, found $lines"
awk -v s="$start" -v e="$end" 'BEGIN { printf "slurm: 4 array tasks, 24 items ok, each once, in %.1f s wall (sbatch --wait)\n", e - s }'
for f in "$T"/out/batch.shard-*; do printf '  %s: %s items\n' "$(basename "$f")" "$(wc -l <"$f")"; done
