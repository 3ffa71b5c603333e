#!/usr/bin/env bash
# Builds the throwlab Python package from nothing and runs its tests, twice:
#
#   bash bindings/run-tests.sh [extra pytest args]
#
# 1. the full run: the virtual environment at <repo>/.venv (created with $PYTHON, default
#    python3), the pinned bindings/requirements-test.txt (stable-baselines3 and torch among
#    them) and bindings/requirements-peers.txt (the optimisers of throwlab.peers): every
#    test runs;
# 2. the minimal run: <repo>/.venv-py<XY> created with the lowest Python that
#    bindings/pyproject.toml declares (requires-python), with only the pinned
#    bindings/requirements-min.txt (the required dependencies, pytest, maturin), and
#    THROWLAB_MINIMAL_DEPS=1, under which the tests that need stable-baselines3, torch or
#    mypy skip. A clean install on that Python must import and work.
#
# Each run: creates the venv if it is missing; installs what is missing or differs from the
# pins (PyPI only); builds the native module in release mode into that venv (maturin
# develop --release; crates from crates.io); runs pytest on bindings/tests with warnings
# as errors. The exit code is non-zero if either run failed.
#
# Idempotent: a second run reuses the venvs, pip skips what is installed, cargo rebuilds
# only what changed. Environment: PYTHON (interpreter of the full run's venv), VENV (its
# path), MIN_PYTHON (interpreter of the minimal run, found by version otherwise),
# MIN_VENV (its path), THROWLAB_MIN_RUN=0 (skip the minimal run), CARGO_TARGET_DIR (cargo
# build folder, shared by both runs: switching interpreters rebuilds only pyo3 and the
# native module, not the simulator, the learners or the other dependencies).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
target="${CARGO_TARGET_DIR:-$here/target}"

# run_suite VENV PYTHON REQUIREMENTS TARGET_DIR [pytest args]: one run, in a subshell.
run_suite() (
    set -e
    venv="$1" python="$2" requirements="$3"
    export CARGO_TARGET_DIR="$4"
    shift 4
    if [ ! -x "$venv/bin/python" ]; then
        echo "run-tests: creating $venv"
        "$python" -m venv "$venv"
    fi
    py="$venv/bin/python"
    # maturin installs into the active virtual environment: make it this one.
    export VIRTUAL_ENV="$venv"
    export PATH="$venv/bin:$PATH"
    unset CONDA_PREFIX PYTHONHOME

    # Install what is missing or differs from the pins; quiet when all is installed.
    # REQUIREMENTS may name several files, separated by ':' (installed together).
    missing=0 pip_args=()
    IFS=: read -r -a files <<<"$requirements"
    for f in "${files[@]}"; do
        "$py" "$here/pins-installed.py" "$f" || missing=1
        pip_args+=(-r "$f")
    done
    if [ "$missing" = 1 ]; then
        echo "run-tests: installing pinned requirements ($requirements)"
        "$py" -m pip install --disable-pip-version-check -q "${pip_args[@]}"
    fi

    echo "run-tests: building the native module (release) for $("$py" -V)"
    (cd "$repo" && "$venv/bin/maturin" develop --release -q -m bindings/Cargo.toml)

    echo "run-tests: pytest ($("$py" -V), $(basename "$venv"))"
    cd "$here"
    "$py" -m pytest tests -W error -p no:cacheprovider "$@"
)

# The interpreter of Python version $1 (X.Y): $MIN_PYTHON, pythonX.Y on PATH, a pyenv
# install, or /usr/bin/pythonX.Y, whichever runs and reports that version.
find_python() {
    local want="$1" cand
    for cand in ${MIN_PYTHON:+"$MIN_PYTHON"} "$(command -v "python$want" || true)" \
        "$HOME"/.pyenv/versions/"$want"*/bin/"python$want" "/usr/bin/python$want"; do
        [ -n "$cand" ] && [ -x "$cand" ] || continue
        if [ "$("$cand" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null)" = "$want" ]; then
            echo "$cand"
            return 0
        fi
    done
    return 1
}

status=0
echo "run-tests: full run"
# Not `run_suite ... || status=$?`: that would switch off `set -e` inside the run.
set +e
run_suite "${VENV:-$repo/.venv}" "${PYTHON:-python3}" \
    "$here/requirements-test.txt:$here/requirements-peers.txt" \
    "$target" "$@"
status=$?
set -e

if [ "${THROWLAB_MIN_RUN:-1}" != 0 ]; then
    min="$(sed -n 's/^requires-python *= *">= *\([0-9][0-9.]*\)".*/\1/p' "$here/pyproject.toml")"
    if [ -z "$min" ]; then
        echo "run-tests: cannot read the lowest Python from requires-python in bindings/pyproject.toml" >&2
        exit 1
    fi
    if ! min_python="$(find_python "$min")"; then
        echo "run-tests: Python $min (the lowest that bindings/pyproject.toml declares) is not installed:" \
            "put python$min on PATH or set MIN_PYTHON (or THROWLAB_MIN_RUN=0 to skip this run)" >&2
        exit 1
    fi
    echo "run-tests: minimal run on Python $min ($min_python)"
    set +e
    THROWLAB_MINIMAL_DEPS=1 run_suite "${MIN_VENV:-$repo/.venv-py${min//./}}" "$min_python" \
        "$here/requirements-min.txt" "$target" "$@"
    min_status=$?
    set -e
    [ "$min_status" = 0 ] || status=$min_status
fi
exit "$status"
