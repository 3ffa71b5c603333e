#!/usr/bin/env bash
# Every test suite of throwlab, Rust and Python, from a fresh checkout. Installs what it
# needs: the Python venv at .venv with the pinned packages of bindings/requirements-test.txt
# (torch 2.13.0 among them, which also provides libtorch for the `torch` feature).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all -- --check
cargo fmt --manifest-path bindings/Cargo.toml -- --check
echo "== cargo clippy -D warnings"
cargo clippy --workspace --all-targets -- -D warnings
echo "== cargo test (Rust workspace)"
cargo test --workspace

if [ -x bindings/run-tests.sh ] || [ -f bindings/run-tests.sh ]; then
    echo "== Python package (bindings/run-tests.sh: default Python, then the lowest declared)"
    bash bindings/run-tests.sh
    echo "== cargo clippy -D warnings (bindings)"
    PYO3_PYTHON="$PWD/.venv/bin/python" cargo clippy --manifest-path bindings/Cargo.toml --all-targets -- -D warnings
fi

if [ -f scripts/test-torch.sh ]; then
    echo "== Rust torch feature"
    bash scripts/test-torch.sh
fi
echo "== all test suites passed"
