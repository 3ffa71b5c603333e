#!/usr/bin/env bash
# Every test suite of throwlab, Rust and Python, from a fresh checkout. Installs what it
# needs: the Python venv at .venv with the pinned packages of bindings/requirements-test.txt
# (torch 2.13.0 among them, which also provides libtorch for the `torch` feature).
set -euo pipefail
cd "$(dirname "$0")/.."
# A build from nothing gains nothing from incremental caches, which double the debug
# artefacts on disk (CI's disk filled at stop 29); pip's wheel cache likewise.
export CARGO_INCREMENTAL=0
export PIP_NO_CACHE_DIR=1
# Each stage prints its wall time, so that a CI log shows where the minutes go.
stage_start=$SECONDS
stage() {
    echo "   ($(( SECONDS - stage_start )) s)"
    stage_start=$SECONDS
    echo "== $1"
}

# The Ray venv's pinned packages (bindings/run-ray-tests.sh --install-only: ray[rllib],
# torch) install in the background while the Rust stages compile: pip is mostly download
# and unpacking, so the Ray stage at the end only builds the wheel and runs its tests.
ray_log="$(mktemp)"
bash bindings/run-ray-tests.sh --install-only >"$ray_log" 2>&1 &
ray_install=$!

# Headless Chromium for the leaderboard page's browser test (bindings/tests/
# test_leaderboard_page.py), from the Debian package, installed quietly in the background
# while Rust compiles when it is missing (CI runs as root); waited for before the Python
# stage.
chromium_install=""
if [ ! -x /usr/bin/chromium ] && command -v apt-get >/dev/null; then
    chromium_log="$(mktemp)"
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) \
        >"$chromium_log" 2>&1 &
    chromium_install=$!
fi

stage "cargo fmt --check"
cargo fmt --all -- --check
cargo fmt --manifest-path bindings/Cargo.toml -- --check
cargo fmt --manifest-path examples/byo-learner/Cargo.toml -- --check
stage "house rules: no file over 600 lines before its tests, no import cycle (scripts/check_modules.py, < 1 s)"
python3 scripts/check_modules.py
stage "cargo clippy -D warnings"
cargo clippy --workspace --all-targets -- -D warnings
stage "cargo test (Rust workspace)"
cargo test --workspace
stage "the fuzz suites at 10^5 cases (cargo test runs fewer): forged external episodes, command lines parsed and run in process"
THROWLAB_FUZZ_CASES=100000 cargo test --test external_replay forged_external_episodes_are_never_ranked
THROWLAB_PARSE_FUZZ_CASES=100000 cargo test --bin throwlab random_command_lines_parsed_and_run_in_process
stage "examples/byo-learner: a learner registered outside the workspace, tuned and ranked"
# Outside the workspace (its own manifest, the workspace's profiles); --target-dir shares
# the dependencies of the test build above, and the test profile both runs and tests it.
cargo run --manifest-path examples/byo-learner/Cargo.toml --target-dir target -- target/byo-learner
cargo test --manifest-path examples/byo-learner/Cargo.toml --target-dir target

if [ -x bindings/run-tests.sh ] || [ -f bindings/run-tests.sh ]; then
    if [ -n "$chromium_install" ] && ! wait "$chromium_install"; then
        cat "$chromium_log" >&2
        echo "installing the chromium package failed (the browser test needs it)" >&2
        exit 1
    fi
    stage "Python package (bindings/run-tests.sh: default Python, then the lowest declared)"
    bash bindings/run-tests.sh
    stage "cargo clippy -D warnings (bindings)"
    PYO3_PYTHON="$PWD/.venv/bin/python" cargo clippy --manifest-path bindings/Cargo.toml --all-targets -- -D warnings
    stage "every script, example and bench once, small arguments (scripts/run-examples.sh)"
    bash scripts/run-examples.sh
fi

stage "documentation site: mkdocs build --strict (broken links and anchors fail)"
# In the test venv, over its pins (bindings/requirements-docs.txt); the Rust blocks of the
# pages were compiled and run by cargo test above (src/lib.rs, `site_docs`).
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
if ! .venv/bin/python bindings/pins-installed.py bindings/requirements-docs.txt; then
    .venv/bin/python -m pip install --disable-pip-version-check -q -r bindings/requirements-docs.txt
fi
NO_MKDOCS_2_WARNING=1 .venv/bin/mkdocs build --strict --quiet

if [ -f scripts/test-torch.sh ]; then
    stage "Rust torch feature"
    bash scripts/test-torch.sh
fi
stage "Ray: sweep, Ray Tune, RLlib on a local cluster (bindings/run-ray-tests.sh)"
ray_status=0
wait "$ray_install" || ray_status=$?
cat "$ray_log"
rm -f "$ray_log"
if [ "$ray_status" != 0 ]; then
    echo "the Ray venv's install failed (exit $ray_status)" >&2
    exit "$ray_status"
fi
bash bindings/run-ray-tests.sh
stage "all test suites passed (total $SECONDS s)"
