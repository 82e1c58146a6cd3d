# Sourced by run.sh and count.sh (with $repo set): sets $python to an interpreter that has
# MuJoCo, making a venv with MuJoCo from PyPI under target/py-mujoco on first use
# (GLISSADE_MUJOCO_PYTHON names another interpreter that has `mujoco` instead).
python="${GLISSADE_MUJOCO_PYTHON:-}"
if [[ -z "$python" ]]; then
    venv="$repo/target/py-mujoco"
    if [[ ! -x "$venv/bin/python" ]] || ! "$venv/bin/python" -c 'import mujoco' 2>/dev/null; then
        echo "making $venv (pip install mujoco)" >&2
        python3 -m venv "$venv"
        "$venv/bin/pip" install --quiet --upgrade pip
        "$venv/bin/pip" install --quiet mujoco
    fi
    python="$venv/bin/python"
fi
