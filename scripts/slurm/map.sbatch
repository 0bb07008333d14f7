#!/bin/bash
# One shard of a bifur run per Slurm array task; the merge runs after all
# of them (scripts/slurm/submit.sh submits both). Every task writes
# shards/part-K.json; see docs/cluster.md.
#
# The run is given in $BIFUR_RUN (everything after `bifur`, without
# --shard and -o), the shard count by the array size.
#SBATCH --job-name=bifur-shard
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --output=shards/slurm-%A_%a.out
set -euo pipefail
: "${BIFUR_RUN:?set BIFUR_RUN to the bifur command line after 'bifur'}"
: "${SLURM_ARRAY_TASK_ID:?run as an array job (sbatch --array=1-N)}"
count=${SLURM_ARRAY_TASK_COUNT:?}
bifur=${BIFUR:-bifur}
mkdir -p shards
# The task's cores: available_parallelism follows the allocation's CPU
# affinity, and rayon's pool (sweeps, sensitivities) this variable.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# shellcheck disable=SC2086  # BIFUR_RUN is a word list on purpose
$bifur $BIFUR_RUN --shard "$SLURM_ARRAY_TASK_ID/$count" \
  -o "shards/part-$SLURM_ARRAY_TASK_ID.json"
