#!/usr/bin/env bash
# Sphere-steps per second of the engine before its performance work (commit d08bb1b, the first
# engine with a benchmark) and of this checkout, on the same three scenes
# (examples/engine_scenes.rs, built against both), interleaved in one run so that both see the
# same machine load. Prints CSV: version, scene, threads, spheres, steps, wall [s],
# sphere-steps/s, contacts per step.
#   BEFORE=<commit> ROUNDS=3 WARMUP=1000 STEPS=5000 THREADS="1 2" \
#   SCENES="spheres clumps column" benches/before_after.sh
set -euo pipefail
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
before=${BEFORE:-d08bb1b}
rounds=${ROUNDS:-3}
warmup=${WARMUP:-1000}
steps=${STEPS:-5000}
threads=${THREADS:-1 2}
scenes=${SCENES:-spheres clumps column}
old="$root/target/before-$before"
if [ ! -d "$old/src" ]; then
    mkdir -p "$old"
    git -C "$root" archive "$before" | tar -x -C "$old"
fi
mkdir -p "$old/examples"
cp "$root/examples/engine_scenes.rs" "$old/examples/"
(cd "$old" && CARGO_TARGET_DIR="$root/target/before" cargo build --release --quiet --example engine_scenes)
(cd "$root" && cargo build --release --quiet --example engine_scenes)
bin_before="$root/target/before/release/examples/engine_scenes"
bin_after="$root/target/release/examples/engine_scenes"
echo "version,scene,threads,spheres,steps,wall_s,sphere_steps_per_s,contacts_per_step"
for round in $(seq "$rounds"); do
    for scene in $scenes; do
        for t in $threads; do
            for version in before after; do
                bin="bin_$version"
                echo "$version,$(RAYON_NUM_THREADS=$t "${!bin}" "$scene" "$warmup" "$steps")"
            done
        done
    done
done
