#!/usr/bin/env bash
# Every test suite of throwlab, Rust and Python, from a fresh checkout. Installs what it
# needs: the Python venv at .venv with the pinned packages of bindings/requirements-test.txt
# (torch 2.13.0 among them, which also provides libtorch for the `torch` feature).
set -euo pipefail
cd "$(dirname "$0")/.."
# Each stage prints its wall time, so that a CI log shows where the minutes go.
stage_start=$SECONDS
stage() {
    echo "   ($(( SECONDS - stage_start )) s)"
    stage_start=$SECONDS
    echo "== $1"
}

stage "cargo fmt --check"
cargo fmt --all -- --check
cargo fmt --manifest-path bindings/Cargo.toml -- --check
stage "cargo clippy -D warnings"
cargo clippy --workspace --all-targets -- -D warnings
stage "cargo test (Rust workspace)"
cargo test --workspace

if [ -x bindings/run-tests.sh ] || [ -f bindings/run-tests.sh ]; then
    stage "Python package (bindings/run-tests.sh: default Python, then the lowest declared)"
    bash bindings/run-tests.sh
    stage "cargo clippy -D warnings (bindings)"
    PYO3_PYTHON="$PWD/.venv/bin/python" cargo clippy --manifest-path bindings/Cargo.toml --all-targets -- -D warnings
fi

if [ -f scripts/test-torch.sh ]; then
    stage "Rust torch feature"
    bash scripts/test-torch.sh
fi
stage "all test suites passed (total $SECONDS s)"
