#!/usr/bin/env bash
# First job of scripts/slurm/sweep.sh: settle and cache the granular beds once, so that the
# shard tasks all load them instead of each settling its own.
set -euo pipefail
exec "$GLISSADE" sweep --prepare-beds "$@"
