#!/usr/bin/env bash
# BENCHMARKS.md 7.4: the deposit against the spheres per clump, M2 at 15% of the fill.
# `benches/spheres_campaign.sh DIR` writes M2 at 5, 10, 20, 40 spheres (and 20 with a 0.12 L
# radius floor) into DIR, then runs two lanes (seeds 3, 5, ... and 4, 6, ...), each seed over
# 10 and 20 spheres (and 5 while the seed is at most 22), one test at a time on one thread, one
# CSV per test in DIR/out (the defaults_ab example's columns). Touch DIR/STOP to end both lanes
# between tests; run again with FIRST_SEED set to resume (default 3); LAST_SEED ends the lanes
# after that seed (default: none).
# `benches/spheres_campaign.sh DIR merge` writes the tests so far into
# benches/results/spheres-per-clump/m2-15pct-ARM.csv, one header and the rows by seed.
set -euo pipefail
dir=${1:?usage: spheres_campaign.sh DIR [merge]}
cd "$(dirname "$0")/.."
if [ "${2:-}" = merge ]; then
    for arm in n5 n10 n20 n20f n40; do
        files=$(ls "$dir/out/" | sed -n "s/^$arm-s\([0-9]*\)\.csv$/\1/p" | sort -n)
        [ -n "$files" ] || continue
        first=$(echo "$files" | head -1)
        out=benches/results/spheres-per-clump/m2-15pct-$arm.csv
        head -1 "$dir/out/$arm-s$first.csv" > "$out"
        for s in $files; do tail -n +2 "$dir/out/$arm-s$s.csv" >> "$out"; done
        echo "$out: $(($(wc -l < "$out") - 1)) tests"
    done
    exit 0
fi
cargo build --release --example defaults_ab
mkdir -p "$dir/out"
for n in 5 10 20 40; do
    [ -e "$dir/n$n.json" ] && continue
    target/release/repose material bundle --out "$dir/tmp" --only m2 --spheres $n >/dev/null
    mv "$dir/tmp/m2.json" "$dir/n$n.json"
done
if [ ! -e "$dir/n20f.json" ]; then
    target/release/repose material bundle --out "$dir/tmp" --only m2 --spheres 20 \
        --min-radius 0.12 >/dev/null
    mv "$dir/tmp/m2.json" "$dir/n20f.json"
fi
# A copy the lanes run while the tree is rebuilt (replaced by a rename: a running copy is busy).
cp target/release/examples/defaults_ab "$dir/defaults_ab.new"
mv -f "$dir/defaults_ab.new" "$dir/defaults_ab"
lane() {
    local s=$1
    run() {
        [ -e "$dir/STOP" ] && exit 0
        RAYON_NUM_THREADS=1 nice -n 19 "$dir/defaults_ab" run "$dir/$1.json" 0.15 "$2" "$2" \
            "$dir/out/$1-s$2.csv" >/dev/null 2>&1
    }
    while [ -z "$last" ] || [ "$s" -le "$last" ]; do
        run n10 "$s"
        run n20 "$s"
        if [ "$s" -le 22 ]; then run n5 "$s"; fi
        s=$((s + 2))
    done
}
first=${FIRST_SEED:-3}
last=${LAST_SEED:-}
lane "$first" &
lane $((first + 1)) &
wait
