#!/usr/bin/env bash
# One shard of a catalogue per Slurm array task:
#   sbatch --array=0-15 deploy/slurm/svg360-array.sh /shared/icons /shared/out [svg360 run options...]
# Every task runs `svg360 batch --shard auto`, which reads SLURM_ARRAY_TASK_ID (less
# SLURM_ARRAY_TASK_MIN) of SLURM_ARRAY_TASK_COUNT, so the tasks split the catalogue by a stable
# hash of each item's path; each writes its own ledger (batch.shard-I-of-N.jsonl) into the shared
# output folder. A task that is requeued or rerun resumes: items already ok are skipped.
# Afterwards: svg360 batch-report /shared/out   (summary + /shared/out/index.html)
#
# SVG360 (default: svg360 on PATH) names the program; CPUs per task come from --cpus-per-task.
#SBATCH --job-name=svg360
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=svg360-%A_%a.log
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-N svg360-array.sh INPUTS OUTDIR [svg360 run options...]" >&2
  exit 2
fi
inputs=$1
outdir=$2
shift 2
svg360=${SVG360:-svg360}
threads=${SLURM_CPUS_PER_TASK:-1}
# --resume: a requeued task continues; exit code 3 (some items failed) is the batch's verdict, kept
# in the ledger, so the array task itself succeeds unless the batch could not run at all.
set +e
"$svg360" --threads "$threads" batch "$inputs" -o "$outdir" --shard auto --resume --no-progress "$@"
code=$?
set -e
if [ "$code" -eq 3 ]; then
  echo "svg360-array: some items failed; see svg360 batch-report $outdir" >&2
  exit 0
fi
exit "$code"
