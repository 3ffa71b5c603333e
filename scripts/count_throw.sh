#!/usr/bin/env bash
# Instructions of one throw, counted by callgrind (repeatable under load):
#   scripts/count_throw.sh [BINARY] [PRESET] [--traced]
# runs the `callgrind_throw` example with 1000 and 3000 throws and prints
# (I(3000) - I(1000)) / 2000, the instructions per throw without the setup.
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
a=$(count 1000)
b=$(count 3000)
echo "$preset$extra: $(( (b - a) / 2000 )) instructions/throw"
