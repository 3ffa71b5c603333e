#!/usr/bin/env bash
# Builds the throwlab wheel into a Ray venv and runs the Ray tests on a local cluster:
#
#   bash bindings/run-ray-tests.sh [extra pytest args]
#   bash bindings/run-ray-tests.sh --install-only     # step 1 only (scripts/test.sh runs
#                                                     # it early, in the background)
#
# 1. creates the virtual environment <repo>/.venv-ray (with $PYTHON, default python3) if it
#    is missing, and installs the pins of bindings/requirements-ray.txt where they are
#    missing or differ: ray[rllib] 2.61.0 with the gymnasium it pins (1.2.2), torch for
#    RLlib's PPO;
# 2. builds the throwlab wheel (maturin build --release, for that venv's interpreter) and
#    installs it there, replacing any earlier one;
# 3. runs pytest on bindings/tests_ray with warnings as errors. The tests start their own
#    local Ray cluster (ray.init(num_cpus=2), one per test session) and stop it; each test
#    has a time limit, so the run ends by itself.
#
# Idempotent like bindings/run-tests.sh. Environment: PYTHON, RAY_VENV (the venv's path),
# CARGO_TARGET_DIR (cargo build folder; default bindings/target, shared with
# run-tests.sh).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$here/target}"
venv="${RAY_VENV:-$repo/.venv-ray}"
requirements="$here/requirements-ray.txt"

if [ ! -x "$venv/bin/python" ]; then
    echo "run-ray-tests: creating $venv"
    "${PYTHON:-python3}" -m venv "$venv"
fi
py="$venv/bin/python"
export VIRTUAL_ENV="$venv"
export PATH="$venv/bin:$PATH"
unset CONDA_PREFIX PYTHONHOME

if ! "$py" "$here/pins-installed.py" "$requirements"; then
    echo "run-ray-tests: installing pinned requirements (requirements-ray.txt)"
    "$py" -m pip install --disable-pip-version-check -q -r "$requirements"
fi

if [ "${1:-}" = "--install-only" ]; then
    echo "run-ray-tests: $venv is ready"
    exit 0
fi

echo "run-ray-tests: building the throwlab wheel (release) for $("$py" -V)"
wheels="$CARGO_TARGET_DIR/ray-wheels"
rm -rf "$wheels"
(cd "$repo" && "$venv/bin/maturin" build --release -q -m bindings/Cargo.toml -i "$py" -o "$wheels")
"$py" -m pip install --disable-pip-version-check -q --no-deps --force-reinstall "$wheels"/throwlab-*.whl

echo "run-ray-tests: pytest ($("$py" -V), $(basename "$venv"), ray $("$py" -c 'import ray; print(ray.__version__)'))"
# Not from bindings/: the installed wheel must be imported, not the source tree.
cd "$here/tests_ray"
exec "$py" -m pytest . -W error -p no:cacheprovider "$@"
