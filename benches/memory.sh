#!/usr/bin/env bash
# Peak resident memory of `mog run` with the real protocol runner at two sweep sizes (issue 5:
# memory must not grow with the sweep). Each sweep runs on one thread at nice 19 into a fresh
# temporary directory; the peak is /usr/bin/time's "Maximum resident set size".
#
#   benches/memory.sh [SMALL.toml [LARGE.toml]]
#
# Defaults: benches/sweeps/mem_1k.toml (1,000 trials, about 3 min on one core) and
# benches/sweeps/mem_10k.toml (10,000 trials, about 30 min); benches/sweeps/mem_3k.toml is the
# shorter large run; mem_1k_record.toml and mem_10k_record.toml are the same sweeps with every
# [record] part on (issue 18). MOG=path picks the binary (default target/release/mog, built if
# absent).
set -euo pipefail
cd "$(dirname "$0")/.."

small=${1:-benches/sweeps/mem_1k.toml}
large=${2:-benches/sweeps/mem_10k.toml}
mog=${MOG:-./target/release/mog}
if [ ! -x "$mog" ]; then
    nice -n 10 cargo build --release -p mog --bin mog
fi

# runs one sweep; prints "peak_kib trials seconds"
measure() {
    local dir
    dir=$(mktemp -d)
    /usr/bin/time -v nice -n 19 "$mog" run "$1" --out "$dir/results" --threads 1 --quiet >"$dir/stdout" 2>"$dir/stderr" || {
        cat "$dir/stderr" >&2
        rm -rf "$dir"
        return 1
    }
    local peak trials seconds
    peak=$(awk -F: '/Maximum resident set size/ { gsub(/ /, "", $2); print $2 }' "$dir/stderr")
    # "... ran 1000 trials in 183.20 s (5.5 trials/s) ..."
    trials=$(sed -n 's/.* ran \([0-9]*\) trials in \([0-9.]*\) s.*/\1/p' "$dir/stdout")
    seconds=$(sed -n 's/.* ran \([0-9]*\) trials in \([0-9.]*\) s.*/\2/p' "$dir/stdout")
    rm -rf "$dir"
    echo "$peak $trials $seconds"
}

read -r peak_a trials_a seconds_a < <(measure "$small")
read -r peak_b trials_b seconds_b < <(measure "$large")
awk -v pa="$peak_a" -v ta="$trials_a" -v sa="$seconds_a" -v fa="$small" \
    -v pb="$peak_b" -v tb="$trials_b" -v sb="$seconds_b" -v fb="$large" 'BEGIN {
    printf "%-32s %6d trials in %7.1f s (%5.2f trials/s): peak RSS %7.1f MiB\n", fa, ta, sa, ta / sa, pa / 1024
    printf "%-32s %6d trials in %7.1f s (%5.2f trials/s): peak RSS %7.1f MiB\n", fb, tb, sb, tb / sb, pb / 1024
    printf "ratio of the peaks (large / small): %.3f for %.1fx the trials\n", pb / pa, tb / ta
}'
