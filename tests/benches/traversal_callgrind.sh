#!/usr/bin/env bash
# Instructions per ray of the BVH traversal (ours, and obvhs on the same rays), by ray
# kind, under callgrind: exactly repeatable for a given binary, whatever else the
# machine is doing, so that a change to traversal can be judged on a shared machine.
# Run from the workspace root:
#
#   bash tests/benches/traversal_callgrind.sh            # RAYS=20000 KINDS="primary close-up random shadow shadow-rnd"
#   BIN=/path/to/saved/throughput bash tests/benches/traversal_callgrind.sh   # an older build, to compare
#   CACHE=1 SUBDIVIDE=2 RAYS=50000 KINDS="random shadow-rnd" bash tests/benches/traversal_callgrind.sh
#
# CACHE=1 also simulates the caches (callgrind --cache-sim, an L1 of 48 KB and a last
# level of 1.25 MB, this machine's L1d and L2 per core) and prints the misses per ray
# of each: as repeatable as the instruction count, and the measure of a change to the
# memory layout, which incoherent rays through a big mesh (SUBDIVIDE=2) wait for.
# Cache simulation is slower (about a minute a kind for 50,000 rays on the 1.1M mesh).
#
# Each kind is one pass of a3-accel's throughput example (ONE_PASS=1, leaf size 4),
# collected only inside its `measure` function (ray generation and the build excluded);
# the count includes the whole `Aggregate` call (for closest hits, a1's resolve of the hit).
set -euo pipefail
cd "$(dirname "$0")/../.."
target=${CARGO_TARGET_DIR:-target}
if [ -z "${BIN:-}" ]; then
    cargo build --release -q -p a3-accel --example throughput
    BIN=$target/release/examples/throughput
fi
kinds=${KINDS:-primary close-up random shadow shadow-rnd}
export RAYS=${RAYS:-20000} ONE_PASS=1 LEAF=4
cache=()
if [ "${CACHE:-0}" = 1 ]; then cache=(--cache-sim=yes --D1=49152,12,64 --LL=1310720,20,64); fi
out=$(mktemp -d)
printf '%-11s %8s %16s %16s\n' kind rays ours/ray obvhs/ray
for kind in $kinds; do
    row=()
    for tracer in ours peer; do
        if [ $tracer = ours ]; then env=(PEERS=none); else env=(ONLY_PEER=1); fi
        env "${env[@]}" ONLY=$kind valgrind --tool=callgrind "${cache[@]}" --toggle-collect='throughput::measure' \
            --callgrind-out-file="$out/$kind.$tracer" "$BIN" > "$out/$kind.$tracer.stdout" 2> "$out/$kind.$tracer.stderr" || true
        row+=("$(grep -E '^(summary|totals):' "$out/$kind.$tracer" | head -1 | awk '{print $2}')")
    done
    # The ray count, from the report of the run of ours (the old report has no count: 0).
    rays=$(grep -E "^  $kind " "$out/$kind.ours.stdout" | sed -n 's/.*; \([0-9]*\) rays).*/\1/p')
    awk -v k="$kind" -v n="${rays:-0}" -v a="${row[0]}" -v b="${row[1]}" \
        'BEGIN { if (n > 0) printf "%-11s %8d %16.0f %16.0f\n", k, n, a / n, b / n; else printf "%-11s %8s %16d %16d (totals)\n", k, "?", a, b }'
    if [ ${#cache[@]} -gt 0 ] && [ "${rays:-0}" -gt 0 ]; then
        # Data misses (reads and writes) per ray, from the events line: L1, then the last level.
        for tracer in ours peer; do
            awk -v k="$kind" -v t="$tracer" -v n="$rays" '
                /^events:/ { for (i = 2; i <= NF; i++) col[$i] = i }
                /^(summary|totals):/ && !done { printf "%-11s %8s %16s L1 misses/ray %6.2f, L2 misses/ray %6.2f\n", "", "", t,
                    ($col["D1mr"] + $col["D1mw"]) / n, ($col["DLmr"] + $col["DLmw"]) / n; done = 1 }' "$out/$kind.$tracer"
        done
    fi
done
rm -rf "$out"
