#!/usr/bin/env bash
# Criterion baselines committed to the repository (issue 28), so that a change can be
# compared with the numbers of the commit that recorded them, on the same machine:
#
#   scripts/bench_baseline.sh save NAME [BENCH...]     run the benches with --save-baseline NAME
#                                                      and copy the baseline to benches/baselines/
#   scripts/bench_baseline.sh restore NAME             copy benches/baselines/NAME back into
#                                                      target/criterion (what `compare` does first)
#   scripts/bench_baseline.sh compare NAME [BENCH...]  restore, then run the benches with
#                                                      --baseline NAME (criterion prints the change)
#   scripts/bench_baseline.sh list                     the committed baselines and their benchmarks
#
# BENCH defaults to every criterion bench (throw, vector_env, nlp). A baseline is only
# comparable on the machine it was recorded on: benches/baselines/README.md says which.
set -euo pipefail
cd "$(dirname "$0")/.."
store=benches/baselines
crit=${CARGO_TARGET_DIR:-target}/criterion
action=${1:-}
name=${2:-}
benches=("${@:3}")
[ ${#benches[@]} -gt 0 ] || benches=(throw vector_env nlp)
usage() { sed -n '2,14p' "$0" >&2; exit 2; }
check_name() {
    if ! [[ "$name" =~ ^[A-Za-z0-9._-]+$ ]]; then
        echo "bench_baseline: NAME must be letters, digits, '.', '_' or '-' (got '$name')" >&2
        exit 2
    fi
}
# Every <group>/<bench>/NAME directory under $1, relative to $1.
baseline_dirs() { (cd "$1" && find . -mindepth 2 -type d -name "$name" -printf '%P\n' | sort); }
case "$action" in
save)
    check_name
    for b in "${benches[@]}"; do cargo bench -q --bench "$b" -- --save-baseline "$name"; done
    n=0
    while IFS= read -r d; do
        [ -n "$d" ] || continue
        mkdir -p "$store/$name/$(dirname "$d")"
        # estimates, sample, tukey and benchmark: what `--baseline` compares against.
        rm -rf "$store/$name/$d" && cp -r "$crit/$d" "$store/$name/$d"
        n=$((n + 1))
    done < <(baseline_dirs "$crit")
    echo "bench_baseline: saved $n benchmarks to $store/$name"
    ;;
restore)
    check_name
    [ -d "$store/$name" ] || { echo "bench_baseline: no baseline $store/$name" >&2; exit 1; }
    n=0
    while IFS= read -r d; do
        [ -n "$d" ] || continue
        mkdir -p "$crit/$(dirname "$d")"
        rm -rf "${crit:?}/$d" && cp -r "$store/$name/$d" "$crit/$d"
        n=$((n + 1))
    done < <(cd "$store/$name" && find . -mindepth 2 -type d -name "$name" -printf '%P\n' | sort)
    echo "bench_baseline: restored $n benchmarks of $name into $crit"
    ;;
compare)
    check_name
    "$0" restore "$name"
    for b in "${benches[@]}"; do cargo bench -q --bench "$b" -- --baseline "$name"; done
    ;;
list)
    for d in "$store"/*/; do
        [ -d "$d" ] || continue
        name=$(basename "$d")
        echo "$name: $(cd "$d" && find . -mindepth 2 -type d -name "$name" -printf '%P ' | sed "s|/$name||g")"
    done
    ;;
*) usage ;;
esac
