#!/usr/bin/env bash
# Every script, example and benchmark of the repository that no test runs, once, with small
# arguments, so that a change that breaks one fails CI (scripts/test.sh calls it after the
# Python tests, whose venv and release-built native module it uses). It checks that they
# run and print what they should, not the numbers they measure.
#
#   bash scripts/run-examples.sh
#
# Environment: PYTHON (default .venv/bin/python, with throwlab built into it: bash
# bindings/run-tests.sh does that), THROWLAB_MINIMAL_DEPS=1 (skip the scripts that need
# stable-baselines3 and torch, as the minimal test run does).
#
# Run elsewhere, and so not here:
# - by cargo test / pytest: examples/byo-learner (scripts/test.sh), bindings/examples/
#   sb3_compare.py and tune_sb3.py (bindings/tests/test_sb3_recipes.py; sb3_compare.py's
#   --board, --save/--load and --algo td3-her in test_sb3_policy.py), peers_compare.py
#   (test_peers.py, its quick mode), sb3_zoo.py (a module, test_sb3_recipes.py),
#   rllib_ppo.py (bindings/tests_ray/test_rllib.py); the README's Rust and Python examples
#   and the documentation site's Rust blocks (cargo test --doc; bindings/tests/test_readme.py);
# - by scripts/test-torch.sh (it needs libtorch): agents/examples/ppo_compare.rs and
#   agents/examples/tune_ppo.py (one trial on the dev build), small arguments.
set -euo pipefail
cd "$(dirname "$0")/.."
py="${PYTHON:-.venv/bin/python}"
out=target/run-examples
rm -rf "$out"
mkdir -p "$out"
minimal="${THROWLAB_MINIMAL_DEPS:-0}"

# run NAME PATTERN COMMAND...: runs COMMAND, fails (with its output) unless it exits 0 and
# its output matches the extended regex PATTERN; prints the seconds it took.
run() {
    local name="$1" pattern="$2" t0=$SECONDS log="$out/$1.log"
    shift 2
    if ! "$@" >"$log" 2>&1; then
        cat "$log"
        echo "run-examples: $name failed: $*" >&2
        exit 1
    fi
    if ! grep -Eq -- "$pattern" "$log"; then
        cat "$log"
        echo "run-examples: $name printed no line matching /$pattern/: $*" >&2
        exit 1
    fi
    echo "  $name ($(( SECONDS - t0 )) s)"
}

echo "run-examples: Rust examples (dev profile, built by cargo test --workspace)"
# Not `cargo run -p CRATE`: selecting one crate unifies other dependency features than
# the workspace's test build did, and rebuilds (minutes); from the root, `--example`
# finds the example among the default members and reuses that build.
ex() { cargo run -q --example "$1" -- "${@:2}"; }
run callgrind_throw "throws, bits hash" ex callgrind_throw --throws 5 --varied
run flight_step_study "wind 4 h 0.05: measured" ex flight_step_study
run halving_probe "." ex halving_probe
run profile_throw "fastest batch .* us/throw" ex profile_throw --throws 20
run release_tick_lottery "." ex release_tick_lottery --lag 0
run repeatability "goal 2 \(0.15, 0.35\)" ex repeatability --throws 20
run throwing_condition_trace "." ex throwing_condition_trace 0.0005 -2914.4 241.86 -0.8296 0.3
run ablation "virtual-goal-nolimits" ex ablation --seeds 1
run held_fraction_study "c 2 wu 0.01" ex held_fraction_study --seeds 1

echo "run-examples: scripts/count_throw.sh (callgrind)"
if ! command -v valgrind >/dev/null; then
    echo "run-examples: scripts/count_throw.sh needs valgrind (apt-get install valgrind)" >&2
    exit 1
fi
run count_throw "instructions/throw" env THROWS_A=2 THROWS_B=4 \
    bash scripts/count_throw.sh target/debug/examples/callgrind_throw paper

echo "run-examples: criterion benches, each benchmark once (test mode)"
run benches "Success" cargo test -q --bench throw --bench vector_env --bench nlp
# The committed baselines: listed, and one restored into a scratch criterion folder (the
# compare itself runs the benches in release mode, minutes; not here).
run bench_baseline_list "nlp main-59242c5" bash scripts/bench_baseline.sh list
run bench_baseline_restore "restored 3 benchmarks of nlp/main-59242c5" \
    env CARGO_TARGET_DIR="$out/baseline" bash scripts/bench_baseline.sh restore main-59242c5

echo "run-examples: Python scripts ($("$py" -V))"
run compare_learners "newton-ilc" "$py" bindings/examples/compare_learners.py \
    --learners newton-ilc spsa --seeds 1 --json "$out/compare.jsonl"
run floor_family "." "$py" bindings/examples/floor_family.py --goal 0.30 0.42 \
    --start -2647.34 241.616 -1.01453 --members 1 --throws 8
run step_overhead "ThrowVectorEnv\\(8\\) >= 400,000 throws/s: (met|NOT met)" "$py" bindings/bench/step_overhead.py \
    --envs 8 --seconds 0.02
# An A/A run: the installed native module against itself.
native=$("$py" -c "import throwlab._native as m; print(m.__file__)")
run compare_builds "the same bits over 200 throws" "$py" bindings/bench/compare_builds.py \
    "$native" "$native" --seconds 0.02
# The CLI as cargo test --workspace built it for the integration tests (`cargo run` would
# rebuild it without the dev-dependencies' features).
run nlp_instances "wrote 4 instances" target/debug/throwlab nlp-instances --count 4 --out "$out/nlp.json"
if "$py" -c "import scipy" 2>/dev/null || [ "$minimal" != 1 ]; then
    run slsqp_compare "." "$py" benches/peers/slsqp_compare.py "$out/nlp.json" --repeat 1
else
    echo "  slsqp_compare: skipped (THROWLAB_MINIMAL_DEPS=1 and no scipy)"
fi
if [ "$minimal" != 1 ]; then
    run mujoco_compare "at the control period's step" "$py" benches/peers/mujoco_compare.py \
        --steps 1e-3 5e-4 --repeat 1 --our-throws 32
else
    echo "  mujoco_compare: skipped (THROWLAB_MINIMAL_DEPS=1: needs mujoco)"
fi
if [ "$minimal" != 1 ]; then
    run her_compare "median .* mm" "$py" bindings/examples/her_compare.py \
        --timesteps 16 --eval-throws 8
    run learning_curves "throws to 5 mm" "$py" bindings/examples/learning_curves.py \
        --agents sb3-ppo --seeds 0 --max-budget 1000 --eval-throws 16 --out "$out/curves"
else
    echo "  her_compare, learning_curves: skipped (THROWLAB_MINIMAL_DEPS=1: needs stable-baselines3 and torch)"
fi
echo "run-examples: all ran"
