#!/usr/bin/env bash
# Last job of scripts/slurm/sweep.sh: the shards combined into one sweep folder (tables,
# figures, summary), once every task of the array has succeeded.
set -euo pipefail
shards=()
for k in $(seq 1 "$GLISSADE_TASKS"); do shards+=("$GLISSADE_OUT/shards/$k"); done
exec "$GLISSADE" merge "$GLISSADE_OUT" "${shards[@]}"
