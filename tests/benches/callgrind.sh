#!/usr/bin/env bash
# Instruction counts per test of each T13 kernel variant, under callgrind (exactly
# repeatable, unlike wall time on a shared machine). Run from the workspace root:
#
#   bash tests/benches/callgrind.sh
#
# Each kernel's workload runs REPEATS times inside one #[inline(never)] function,
# and callgrind collects only inside it (--toggle-collect), so setup is excluded.
set -euo pipefail
cd "$(dirname "$0")/../.."
REPEATS=${REPEATS:-5}
cargo build --release -q -p tests --example kernel_instructions
bin=target/release/examples/kernel_instructions
out=$(mktemp -d)
printf '%-30s %14s %12s\n' kernel instructions per_test
for kernel in sphere_robust sphere_naive triangle_watertight triangle_watertight_per_test triangle_cramer \
              spawn_robust spawn_naive_offset spawn_naive_t_min; do
    valgrind --tool=callgrind --toggle-collect="*run_${kernel}*" --callgrind-out-file="$out/$kernel" \
        "$bin" "$kernel" "$REPEATS" > "$out/$kernel.stdout" 2> "$out/$kernel.stderr"
    ir=$(grep -E '^summary:|^totals:' "$out/$kernel" | head -1 | awk '{print $2}')
    per_call=$(awk -F'× ' '{split($2, a, " "); print a[1]}' "$out/$kernel.stdout")
    awk -v k="$kernel" -v ir="$ir" -v n="$per_call" -v r="$REPEATS" \
        'BEGIN { printf "%-30s %14d %12.1f\n", k, ir, ir / (n * r) }'
done
rm -rf "$out"
