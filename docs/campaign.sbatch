#!/bin/bash
# A testbed-sim campaign as a Slurm job array: task K of N runs shard K/N (run r belongs to
# shard r mod N + 1, the same partition on every node) into OUT/shard-K-of-N, appending each
# finished run to that shard's manifest. A pre-empted or requeued task resumes where it
# stopped: the runs in its manifest are not redone. When every task has finished, merge:
#
#   jobid=$(sbatch --parsable docs/campaign.sbatch)
#   sbatch --dependency=afterok:"$jobid" --wrap "testbed-sim campaign merge $OUT"
#
# The merged OUT/summary.csv is byte for byte the one an unsharded run writes, and
# OUT/summary.parquet the same table (tests/campaign.rs checks both).
#SBATCH --job-name=testbed-campaign
#SBATCH --array=1-16
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=500M
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=logs/%x-%A_%a.out
set -euo pipefail

CAMPAIGN="${CAMPAIGN:-campaigns/driven_slip_load.toml}"
OUT="${OUT:-out/campaigns/driven_slip_load}"
# The array's size, also where SLURM_ARRAY_TASK_COUNT is missing (Slurm < 18.08).
N="${SLURM_ARRAY_TASK_COUNT:-$((SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1))}"
K="$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1))"

testbed-sim campaign run "$CAMPAIGN" --out "$OUT" --shard "$K/$N" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet
