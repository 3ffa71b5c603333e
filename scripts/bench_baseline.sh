#!/usr/bin/env bash
# Criterion baselines committed to the repository (issue 28), so that a change can be
# compared with the numbers of the commit that recorded them, on the same machine. Layout:
# benches/baselines/<cargo bench>/<NAME>/<benchmark id>/{estimates,sample,tukey,benchmark}.json,
# the files `--save-baseline NAME` writes under target/criterion/<benchmark id>/NAME/.
#
#   scripts/bench_baseline.sh save NAME [BENCH...]     run the benches with --save-baseline NAME
#                                                      and copy the baseline into benches/baselines/
#   scripts/bench_baseline.sh restore NAME             copy baseline NAME back into target/criterion
#   scripts/bench_baseline.sh compare NAME [BENCH...]  restore, then run the benches with
#                                                      --baseline NAME (criterion prints the change)
#   scripts/bench_baseline.sh list                     the committed baselines, per bench
#
# BENCH defaults to every bench that has (compare) or could have (save) the baseline: throw,
# vector_env, nlp. benches/baselines/README.md says where and when each was recorded.
set -euo pipefail
cd "$(dirname "$0")/.."
store=benches/baselines
crit=${CARGO_TARGET_DIR:-target}/criterion
action=${1:-}
name=${2:-}
benches=("${@:3}")
usage() { sed -n '2,16p' "$0" >&2; exit 2; }
check_name() {
    if ! [[ "$name" =~ ^[A-Za-z0-9._-]+$ ]]; then
        echo "bench_baseline: NAME must be letters, digits, '.', '_' or '-' (got '$name')" >&2
        exit 2
    fi
}
# The benchmark ids (paths relative to $2) under $1 whose files are baseline $name's.
ids_in_store() { (cd "$1" && find . -name estimates.json -printf '%h\n' | sed 's|^\./||' | sort); }
restore_bench() { # $1: cargo bench name
    local n=0 id
    while IFS= read -r id; do
        [ -n "$id" ] || continue
        mkdir -p "$crit/$id/$name"
        cp "$store/$1/$name/$id"/*.json "$crit/$id/$name/"
        n=$((n + 1))
    done < <(ids_in_store "$store/$1/$name")
    echo "bench_baseline: restored $n benchmarks of $1/$name into $crit"
}
case "$action" in
save)
    check_name
    [ ${#benches[@]} -gt 0 ] || benches=(throw vector_env nlp)
    for b in "${benches[@]}"; do
        stamp=$(mktemp)
        cargo bench -q --bench "$b" -- --save-baseline "$name"
        rm -rf "${store:?}/$b/$name"
        n=0
        while IFS= read -r dir; do
            id=${dir#"$crit"/}
            id=${id%/"$name"}
            mkdir -p "$store/$b/$name/$id"
            cp "$dir"/*.json "$store/$b/$name/$id/"
            n=$((n + 1))
        done < <(find "$crit" -path "*/$name/estimates.json" -newer "$stamp" -printf '%h\n' | sort)
        rm -f "$stamp"
        echo "bench_baseline: saved $n benchmarks of $b to $store/$b/$name"
    done
    ;;
restore)
    check_name
    found=0
    for d in "$store"/*/"$name"; do
        [ -d "$d" ] || continue
        restore_bench "$(basename "$(dirname "$d")")"
        found=1
    done
    [ "$found" = 1 ] || { echo "bench_baseline: no baseline '$name' in $store (see: $0 list)" >&2; exit 1; }
    ;;
compare)
    check_name
    "$0" restore "$name"
    if [ ${#benches[@]} -eq 0 ]; then
        for d in "$store"/*/"$name"; do benches+=("$(basename "$(dirname "$d")")"); done
    fi
    for b in "${benches[@]}"; do cargo bench -q --bench "$b" -- --baseline "$name"; done
    ;;
list)
    for b in "$store"/*/; do
        for d in "$b"*/; do
            [ -d "$d" ] || continue
            echo "$(basename "$b") $(basename "$d"): $(ids_in_store "$d" | tr '\n' ' ')"
        done
    done
    ;;
*) usage ;;
esac
