#!/usr/bin/env bash
# One task of the array of scripts/slurm/sweep.sh: shard K of N of the plan. --resume makes
# a requeued task continue where it stopped.
set -euo pipefail
k=$SLURM_ARRAY_TASK_ID
exec "$GLISSADE" sweep --shard "$k/$GLISSADE_TASKS" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --resume --out "$GLISSADE_OUT/shards/$k" "$@"
