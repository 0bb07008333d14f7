#!/bin/bash
# Join the shards of scripts/slurm/map.sbatch into $BIFUR_OUTPUT, after
# every array task finished (submit.sh makes it depend on the array).
#SBATCH --job-name=bifur-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=shards/slurm-merge-%j.out
set -euo pipefail
: "${BIFUR_OUTPUT:?set BIFUR_OUTPUT to the merged file}"
bifur=${BIFUR:-bifur}
$bifur merge -o "$BIFUR_OUTPUT" shards/part-*.json
