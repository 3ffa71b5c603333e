#!/usr/bin/env bash
# Instructions of one throw, counted by callgrind (repeatable under load):
#   scripts/count_throw.sh [BINARY] [PRESET] [--traced]
# runs the `callgrind_throw` example with 1000 and 3000 throws and prints
# (I(3000) - I(1000)) / 2000, the instructions per throw without the setup. THROWS_A and
# THROWS_B override the two counts (CI: scripts/run-examples.sh runs it with a few throws).
set -euo pipefail
bin=${1:-target/release/examples/callgrind_throw}
preset=${2:-paper}
extra=${3:-}
count() {
    local out
    out=$(mktemp)
    valgrind --tool=callgrind --callgrind-out-file="$out" "$bin" --preset "$preset" \
        --throws "$1" $extra >/dev/null 2>&1
    callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}'
    rm -f "$out"
}
na=${THROWS_A:-1000}
nb=${THROWS_B:-3000}
if ! [ "$nb" -gt "$na" ] 2>/dev/null; then
    echo "count_throw: THROWS_B ($nb) must be a count above THROWS_A ($na)" >&2
    exit 2
fi
a=$(count "$na")
b=$(count "$nb")
if [ -z "$a" ] || [ -z "$b" ]; then
    echo "count_throw: callgrind gave no count (is valgrind installed, and $bin built?)" >&2
    exit 1
fi
echo "$preset$extra: $(( (b - a) / (nb - na) )) instructions/throw"
