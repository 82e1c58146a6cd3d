# Sourced by run.sh and count.sh (with $repo set): sets $python to an interpreter that has
# MuJoCo, making a venv with MuJoCo from PyPI under target/py-mujoco on first use
# (GLISSADE_MUJOCO_PYTHON names another interpreter that has `mujoco` instead).
#
# MuJoCo is pinned, so that the figures in BENCHMARKS.md can be reproduced: 4.1.0, the
# version of the AMD machine's figures. (4.2.0's wheel also executes instructions that
# Debian's valgrind 3.19 cannot decode: under count.sh's callgrind it dies of SIGILL in
# `mj_collision`.) A venv holding another version is reinstalled.
mujoco_version="4.1.0"
python="${GLISSADE_MUJOCO_PYTHON:-}"
if [[ -z "$python" ]]; then
    venv="$repo/target/py-mujoco"
    if [[ ! -x "$venv/bin/python" ]] \
        || ! "$venv/bin/python" -c "import mujoco, sys; sys.exit(mujoco.__version__ != '$mujoco_version')" 2>/dev/null; then
        echo "making $venv (pip install mujoco==$mujoco_version)" >&2
        python3 -m venv "$venv"
        "$venv/bin/pip" install --quiet --upgrade pip
        "$venv/bin/pip" install --quiet "mujoco==$mujoco_version"
    fi
    python="$venv/bin/python"
fi
