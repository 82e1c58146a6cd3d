#!/usr/bin/env bash
# The physics step side by side with MuJoCo in instructions instead of time: the scene of
# run.sh (the Aliengo standing on a 20 degree lunar ramp under the joint PD, 1 ms steps),
# each engine run under callgrind collecting only inside its step function (MuJoCo's
# `mj_step`, the PD as its actuators; glissade's `World::step` through the example
# `standing_steps`), 2000 settling steps and STEPS more. Instruction counts do not move
# with the load of a shared machine, as wall times do; they are not times (cache misses and
# vector width are not in them), so they complement run.sh rather than replace it.
#
# Usage: benches/mujoco/count.sh [STEPS]   (default 3000; glissade at 1, 2 and 4 substeps)
# Installs valgrind with apt-get if it is missing (as root); MuJoCo as run.sh does.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
cd "$repo"
steps="${1:-3000}"
if ! [[ "$steps" =~ ^[0-9]+$ ]] || (( steps == 0 )); then
    echo "count.sh: STEPS must be a positive whole number, got '$steps'" >&2
    exit 2
fi

if ! command -v valgrind >/dev/null; then
    echo "count.sh: installing valgrind (apt-get)" >&2
    apt-get install -y --no-install-recommends valgrind >&2
fi
# shellcheck source=benches/mujoco/python.sh
source "$here/python.sh"
cargo build --release --example standing_steps >&2

scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
settle=2000
# Instructions per call of the collected function: callgrind's total over the call count.
per_step() {
    local name="$1" pattern="$2"
    shift 2
    if ! valgrind --tool=callgrind --callgrind-out-file="$scratch/$name.out" \
        --toggle-collect="$pattern" "$@" >"$scratch/$name.log" 2>&1; then
        # A count from a run that died (say, an instruction valgrind cannot decode) is no
        # count: say so rather than divide what was collected before it died.
        echo "count.sh: the $name run failed under callgrind; its log ends:" >&2
        tail -n 15 "$scratch/$name.log" >&2
        return 1
    fi
    local total
    total="$(sed -n 's/^==[0-9]*== Collected : //p' "$scratch/$name.log")"
    echo $(( total / (settle + steps) ))
}

mujoco="$(per_step mujoco 'mj_step' "$python" "$here/step.py" --actuator-pd --steps "$steps")" || exit 1
echo "mujoco (mj_step)                 : $mujoco instructions per step"
for substeps in 1 2 4; do
    glissade="$(per_step "glissade_$substeps" '*standing_steps::physics_step*' \
        target/release/examples/standing_steps "$substeps" "$steps")" || exit 1
    python3 -c 'import sys; g, m, s = map(int, sys.argv[1:]); print(f"glissade {s} substeps (World::step): {g} instructions per step, {g / m:.2f} x MuJoCo")' \
        "$glissade" "$mujoco" "$substeps"
done
