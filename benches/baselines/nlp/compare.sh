#!/usr/bin/env bash
# Compare the nlp bench (benches/nlp.rs) of the working tree with a committed baseline:
#   benches/baselines/nlp/compare.sh [BASELINE] [CRITERION ARGS...]
# BASELINE is a folder here (default speed-nlp). Its criterion files are copied to
# target/criterion/<bench>/<BASELINE>/, then `cargo bench --bench nlp -- --baseline
# BASELINE` measures this tree and prints criterion's change against it (median, CI,
# p-value). Timings from another machine or another load say little: rerun the baseline's
# commit on the same machine in the same session when the numbers matter (README.md).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
base=${1:-speed-nlp}
shift || true
if [ ! -d "$here/$base" ]; then
    echo "compare.sh: no baseline '$base' in $here (have: $(ls -d "$here"/*/ | xargs -n1 basename | tr '\n' ' '))" >&2
    exit 2
fi
target=${CARGO_TARGET_DIR:-$root/target}
for dir in "$here/$base"/*/; do
    bench=$(basename "$dir")
    mkdir -p "$target/criterion/$bench/$base"
    cp "$dir"*.json "$target/criterion/$bench/$base/"
done
cd "$root"
exec cargo bench -p throwlab --bench nlp -- --baseline "$base" "$@"
