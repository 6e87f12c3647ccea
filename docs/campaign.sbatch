#!/bin/bash
# A testbed-sim campaign as a Slurm job array: task K of N runs shard K/N (run r belongs to
# shard r mod N + 1, the same partition on every node) into OUT/shard-K-of-N, appending each
# finished run to that shard's manifest. A pre-empted or requeued task resumes where it
# stopped: the runs in its manifest are not redone. When every task has finished, merge:
#
#   jobid=$(sbatch --parsable docs/campaign.sbatch)
#   OUT=out/campaigns/driven_slip_load   # the same OUT as below, set in this shell
#   sbatch --dependency=afterok:"$jobid" --wrap "testbed-sim campaign merge '$OUT'"
#
# The merged OUT/summary.csv is byte for byte the one an unsharded run writes, and
# OUT/summary.parquet the same table (tests/campaign.rs checks both). N must be 2 or more:
# a 1-shard campaign writes OUT itself, with nothing to merge.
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
# The partition is fixed: N is the campaign's shard count, not the size of this submission,
# so re-submitting only failed tasks (sbatch --array=3,7 docs/campaign.sbatch) runs exactly
# shards 3/N and 7/N again. Keep --array=1-N above equal to SHARDS.
N="${SHARDS:-16}"
K="$SLURM_ARRAY_TASK_ID"

testbed-sim campaign run "$CAMPAIGN" --out "$OUT" --shard "$K/$N" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet
