#!/usr/bin/env bash
# The glissade sweep on a Slurm cluster: one job that prepares the granular beds, an array of
# N shard tasks that waits for it, and a merge job that waits for the array.
#
#   scripts/slurm/sweep.sh [--tasks N] [--cpus-per-task C] [--out DIR] [--partition P]
#                          [--time T] [--wait] [-- SWEEP_OPTIONS...]
#
# SWEEP_OPTIONS go to every `glissade sweep` (for example `--quick`, `--config FILE`,
# `--reps 20`, `--no-granular`). The jobs run in the directory this script is called from,
# which must be on a file system every node sees: the bed cache (the configuration's
# `cache_dir`, relative to it) and DIR are shared by all tasks. The shards write
# DIR/shards/K, the merge writes the sweep folder DIR itself, the jobs' logs go to
# DIR/slurm/. With --wait the script returns when the merge has ended, with its exit code.
#
# GLISSADE names the binary (default: `glissade` on PATH, else target/release/glissade of
# this checkout).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
tasks=4
cpus=2
out=results
partition=
time_limit=
wait_flag=
while [ $# -gt 0 ]; do
    case $1 in
        --tasks) tasks=$2; shift 2 ;;
        --cpus-per-task) cpus=$2; shift 2 ;;
        --out) out=$2; shift 2 ;;
        --partition) partition=$2; shift 2 ;;
        --time) time_limit=$2; shift 2 ;;
        --wait) wait_flag=--wait; shift ;;
        --) shift; break ;;
        *) echo "unknown option $1 (see the comment at the top of $0)" >&2; exit 2 ;;
    esac
done
case $tasks in ''|*[!0-9]*|0) echo "--tasks must be a positive integer, not '$tasks'" >&2; exit 2 ;; esac
case $cpus in ''|*[!0-9]*|0) echo "--cpus-per-task must be a positive integer, not '$cpus'" >&2; exit 2 ;; esac

if [ -z "${GLISSADE:-}" ]; then
    if command -v glissade >/dev/null; then
        GLISSADE=$(command -v glissade)
    else
        GLISSADE=$(cd "$here/../.." && pwd)/target/release/glissade
    fi
fi
[ -x "$GLISSADE" ] || { echo "no glissade binary at $GLISSADE (build it: cargo build --release)" >&2; exit 2; }
if [ -e "$out/config.toml" ] || [ -e "$out/runs" ]; then
    echo "$out already holds a sweep; choose another --out" >&2
    exit 2
fi
mkdir -p "$out/slurm" "$out/shards"
out=$(cd "$out" && pwd)
export GLISSADE GLISSADE_OUT=$out GLISSADE_TASKS=$tasks

common=(--parsable --chdir "$PWD" --export=ALL)
[ -n "$partition" ] && common+=(--partition "$partition")
[ -n "$time_limit" ] && common+=(--time "$time_limit")

beds=$(sbatch "${common[@]}" --job-name glissade-beds --cpus-per-task "$cpus" \
    --output "$out/slurm/beds-%j.out" "$here/beds.sbatch" "$@")
array=$(sbatch "${common[@]}" --job-name glissade-shard --cpus-per-task "$cpus" \
    --array "1-$tasks" --dependency "afterok:$beds" \
    --output "$out/slurm/shard-%a.out" "$here/shard.sbatch" "$@")
echo "submitted: beds $beds, shards $array (array of $tasks), merge next" >&2
merge=$(sbatch "${common[@]}" $wait_flag --job-name glissade-merge --cpus-per-task 1 \
    --dependency "afterok:$array" --output "$out/slurm/merge-%j.out" "$here/merge.sbatch")
echo "merge $merge; the merged sweep will be in $out" >&2
echo "$beds $array $merge"
