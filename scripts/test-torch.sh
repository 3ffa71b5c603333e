#!/usr/bin/env bash
# Builds and tests the `torch` feature (the `ppo` learner on tch/libtorch). libtorch comes
# from the venv's torch==2.13.0 wheel (installed by bindings/run-tests.sh from
# bindings/requirements-test.txt), the same venv stable-baselines3 uses.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
if ! "$venv/bin/python" -c "import torch" 2>/dev/null; then
    "$venv/bin/pip" install -q -r bindings/requirements-test.txt
fi
torch_lib=$("$venv/bin/python" -c "import os, torch; print(os.path.join(os.path.dirname(torch.__file__), 'lib'))")
export LIBTORCH_USE_PYTORCH=1
export PATH="$PWD/$venv/bin:$PATH"
export LD_LIBRARY_PATH="$torch_lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
cargo clippy -p throwlab-agents --features torch --all-targets -- -D warnings
cargo test -p throwlab-agents --features torch --lib learners::ppo
# The torch example and the script that drives it, once with small arguments (as
# scripts/run-examples.sh runs the others), so that a change that breaks them fails CI:
# about 20 s, most of it building the example (tch and libtorch's bindings are built
# by the test above).
cargo build -q -p throwlab-agents --features torch --example ppo_compare
ppo_log="$(mktemp)"
target/debug/examples/ppo_compare --timesteps 512 --eval-throws 16 --num-envs 4 \
    --horizon 16 --minibatch 32 --epochs 1 --json >"$ppo_log"
grep -q '"algo": "tch-ppo"' "$ppo_log" || { cat "$ppo_log"; echo "ppo_compare printed no result" >&2; exit 1; }
"$venv/bin/python" agents/examples/tune_ppo.py --binary target/debug/examples/ppo_compare \
    --trials 1 --parallel 1 --timesteps 1024 --out "$ppo_log" 2>/dev/null
grep -q '^0,' "$ppo_log" || { cat "$ppo_log"; echo "tune_ppo.py wrote no trial" >&2; exit 1; }
rm -f "$ppo_log"
