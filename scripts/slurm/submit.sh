#!/bin/sh
# Submit a bifur run as N Slurm array tasks and their merge:
#   scripts/slurm/submit.sh N OUTPUT bifur-arguments...
# e.g. scripts/slurm/submit.sh 16 results/two-car-eigmap.json \
#   eigmap two-car-test-vehicle --par c_steering --range 5e4:1e6 --log \
#   --steps 40 --par2 V --range2 20:140 --steps2 60
# The arguments must not hold --shard or -o (the tasks set them).
set -eu
if [ $# -lt 3 ]; then
  echo "usage: $0 SHARDS OUTPUT BIFUR-ARGUMENTS..." >&2
  exit 2
fi
count=$1
output=$2
shift 2
here=$(dirname "$0")
mkdir -p shards
array=$(BIFUR_RUN="$*" sbatch --parsable --export=ALL,BIFUR_RUN="$*" \
  --array=1-"$count" "$here/map.sbatch")
BIFUR_OUTPUT="$output" sbatch --parsable --export=ALL,BIFUR_OUTPUT="$output" \
  --dependency=afterok:"$array" "$here/merge.sbatch"
echo "submitted array $array ($count shards) and its merge into $output"
