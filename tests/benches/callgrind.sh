#!/usr/bin/env bash
# Instruction counts per test of each T13 kernel variant, under callgrind (exactly
# repeatable, unlike wall time on a shared machine). Run from the workspace root:
#
#   bash tests/benches/callgrind.sh
#
# Each kernel's workload runs REPEATS times inside one #[inline(never)] function,
# and callgrind collects only inside it (--toggle-collect), so setup is excluded.
# The frame_* rows are whole a2/a3 frames (64², every pixel on the calling thread;
# "per_test" is per pixel); frame_a2_robust / frame_a2_naive (a mesh-dominated
# scene) and frame_spheres_a2_robust / frame_spheres_a2_naive (64 spheres) are the
# whole-frame robust-vs-naive ratios of T13 (target ≤ 1.3).
set -euo pipefail
cd "$(dirname "$0")/../.."
REPEATS=${REPEATS:-5}
cargo build --release -q -p tests --example kernel_instructions
bin=${CARGO_TARGET_DIR:-target}/release/examples/kernel_instructions
out=$(mktemp -d)
declare -A irs
printf '%-30s %14s %12s\n' kernel instructions per_test
for kernel in sphere_robust sphere_naive triangle_watertight triangle_watertight_per_test triangle_cramer \
              spawn_robust spawn_naive_offset spawn_naive_t_min slab_robust slab_naive \
              frame_a2_robust frame_a2_naive frame_a3_robust frame_spheres_a2_robust frame_spheres_a2_naive; do
    # Whole frames are long enough once.
    repeats=$REPEATS; case $kernel in frame_*) repeats=1;; esac
    # The sphere-scene frames run the same functions as the mesh-scene ones.
    function=${kernel/frame_spheres_/frame_}
    valgrind --tool=callgrind --toggle-collect="*run_${function}*" --callgrind-out-file="$out/$kernel" \
        "$bin" "$kernel" "$repeats" > "$out/$kernel.stdout" 2> "$out/$kernel.stderr"
    ir=$(grep -E '^summary:|^totals:' "$out/$kernel" | head -1 | awk '{print $2}')
    irs[$kernel]=$ir
    per_call=$(awk -F'× ' '{split($2, a, " "); print a[1]}' "$out/$kernel.stdout")
    awk -v k="$kernel" -v ir="$ir" -v n="$per_call" -v r="$repeats" \
        'BEGIN { printf "%-30s %14d %12.1f\n", k, ir, ir / (n * r) }'
done
rm -rf "$out"
awk -v r="${irs[frame_a2_robust]}" -v n="${irs[frame_a2_naive]}" \
    -v rs="${irs[frame_spheres_a2_robust]}" -v ns="${irs[frame_spheres_a2_naive]}" \
    'BEGIN { printf "whole a2 frame, robust / naive instructions: mesh scene %.3f, sphere scene %.3f (target <= 1.3)\n",
             r / n, rs / ns }'
