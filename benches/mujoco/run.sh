#!/usr/bin/env bash
# MuJoCo side-by-side of `cargo bench --bench physics_step`: one 1 ms step of the Aliengo
# standing on a 20 degree lunar ramp under a joint PD (see step.py's docstring).
#
# Usage: benches/mujoco/run.sh [step.py options, e.g. --steps 20000 --check --noslip 10]
# Makes a Python venv with MuJoCo from PyPI under target/py-mujoco on first use
# (GLISSADE_MUJOCO_PYTHON names another interpreter that has `mujoco` instead).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
cd "$repo"

# shellcheck source=benches/mujoco/python.sh
source "$here/python.sh"

# MuJoCo runs before and after glissade's criterion bench, in the same invocation, so that
# both see the same machine load; the ratio uses the mean of the two MuJoCo figures. Each
# time twice: with the PD in Python every step (the comparison issue #14 set), and with the
# PD as MuJoCo actuators and no Python between steps (`--actuator-pd`, MuJoCo's engine alone).
mujoco_step() {
    local out
    out="$("$python" "$here/step.py" "$@")"
    echo "$out" >&2
    sed -n 's/^mujoco_step_us=//p' <<<"$out"
}

mujoco_before="$(mujoco_step "$@")"
engine_before="$(mujoco_step --actuator-pd "$@")"
cargo bench --bench physics_step >&2
mujoco_after="$(mujoco_step "$@")"
engine_after="$(mujoco_step --actuator-pd "$@")"

mean_us() {
    python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["mean"]["point_estimate"] / 1000)' \
        "target/criterion/$1/new/estimates.json"
}
echo
echo "mujoco_step_us, PD in Python: $mujoco_before (before), $mujoco_after (after)"
echo "mujoco_step_us, PD as actuators (engine alone): $engine_before (before), $engine_after (after)"
for bench in 1_substeps 2_substeps 2_substeps_mass_matrix_every_substep \
    4_substeps 4_substeps_mass_matrix_every_substep; do
    glissade_us="$(mean_us "physics_step_standing_20deg_${bench}")"
    python3 - "$bench" "$glissade_us" "$mujoco_before" "$mujoco_after" \
        "$engine_before" "$engine_after" <<'PY'
import sys
bench, glissade, before, after, engine_before, engine_after = sys.argv[1], *map(float, sys.argv[2:])
mujoco = (before + after) / 2
engine = (engine_before + engine_after) / 2
label = bench.replace("_", " ")
print(f"glissade {label:42}: {glissade:7.2f} us per step, "
      f"{glissade / mujoco:5.2f} x MuJoCo's {mujoco:.2f} us (PD in Python), "
      f"{glissade / engine:5.2f} x its {engine:.2f} us (engine alone)")
PY
done
