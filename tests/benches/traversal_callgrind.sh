#!/usr/bin/env bash
# Instructions per ray of the BVH traversal (ours, obvhs and Embree on the same rays), by ray
# kind, under callgrind: exactly repeatable for a given binary, whatever else the
# machine is doing, so that a change to traversal can be judged on a shared machine.
# Run from the workspace root:
#
#   bash tests/benches/traversal_callgrind.sh            # RAYS=20000 KINDS="primary close-up random shadow shadow-rnd"
#   BIN=/path/to/saved/throughput bash tests/benches/traversal_callgrind.sh   # an older build, to compare
#   CACHE=1 SUBDIVIDE=2 RAYS=50000 KINDS="random shadow-rnd" bash tests/benches/traversal_callgrind.sh
#
# CACHE=1 also simulates the caches (callgrind --cache-sim: as the L1 this machine's
# L1d and as the last level its L2, sizes and ways read from /sys, else 48 KB 12-way
# and 1.25 MB 20-way) and prints the misses per ray of each: as repeatable as the
# instruction count, and the measure of a change to the memory layout, which
# incoherent rays through a big mesh (SUBDIVIDE=2) wait for. One pass meets most lines
# for the first time, so the counts are the lines a ray touches.
# Cache simulation is slower (about a minute a kind for 50,000 rays on the 1.1M mesh).
#
# Each kind is one pass of a3-accel's throughput example (ONE_PASS=1, leaf size 4),
# collected only inside its `measure` function (ray generation and the build excluded).
# Columns: ours is the whole `Aggregate` call (for closest hits, a1's resolve of the
# hit); nearest is `Bvh::nearest` (NEAREST=1: the closest hit before the resolve, the
# work obvhs and Embree do; shadow rays have one query, in the ours column); obvhs's
# traversal call; and Embree 4 robust's rtcIntersect1/rtcOccluded1 on the same rays
# (written by the benchmark, traced by embree_trace.py in one pass), where the virtual
# environment of peers.sh exists.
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
# "size,ways,line" of this machine's cache of `level` and `type` (Data, Unified), from /sys.
cache_of() {
    local d
    for d in /sys/devices/system/cpu/cpu0/cache/index*; do
        if [ "$(cat "$d/level" 2>/dev/null)" = "$1" ] && [ "$(cat "$d/type" 2>/dev/null)" = "$2" ]; then
            local size; size=$(cat "$d/size")
            case $size in *K) size=$((${size%K} * 1024)) ;; *M) size=$((${size%M} * 1048576)) ;; esac
            echo "$size,$(cat "$d/ways_of_associativity"),$(cat "$d/coherency_line_size")"
            return
        fi
    done
}
if [ "${CACHE:-0}" = 1 ]; then
    l1=$(cache_of 1 Data); l2=$(cache_of 2 Unified)
    cache=(--cache-sim=yes "--D1=${l1:-49152,12,64}" "--LL=${l2:-1310720,20,64}")
    echo "(caches simulated: ${cache[*]:1})" >&2
fi
out=$(mktemp -d)
# Embree 4 on the same rays, where peers.sh's virtual environment has it: the rays
# are written once by the benchmark, and only Embree's rtcIntersect1/rtcOccluded1
# are collected (the Python loop around them is not).
python=$target/bench-venv/embree/bin/python
tracers=(ours nearest peer)
if [ -x "$python" ] && "$python" -c 'import embreex' 2>/dev/null; then
    PEERS=none ONLY=none WRITE_RAYS="$out/rays" "$BIN" > /dev/null 2>&1 || true
    if [ -f "$out/rays/primary.f32" ]; then tracers+=(embree); fi
fi
if [[ " ${tracers[*]} " != *" embree "* ]]; then
    echo "(no Embree column: run tests/benches/peers.sh once to make its virtual environment)" >&2
fi
header=(kind rays ours/ray nearest/ray obvhs/ray embree/ray)
printf '%-11s %8s %12s %12s %12s %12s\n' "${header[@]}"
for kind in $kinds; do
    declare -A count=()
    for tracer in "${tracers[@]}"; do
        file="$out/$kind.$tracer"
        cmd=("$BIN")
        collect=(--toggle-collect='throughput::measure')
        case $tracer in
            ours) envs=(PEERS=none) ;;
            # The closest hit before a1's resolve (what the peers return); shadow rays are the same query.
            nearest) [[ $kind == shadow* ]] && continue
                envs=(PEERS=none NEAREST=1) ;;
            peer) envs=(ONLY_PEER=1) ;;
            embree) envs=()
                cmd=("$python" tests/benches/embree_trace.py "$out/rays" 0 1 "$kind")
                collect=(--toggle-collect='rtcIntersect1' --toggle-collect='rtcOccluded1') ;;
        esac
        env "${envs[@]}" ONLY=$kind valgrind --tool=callgrind "${cache[@]}" "${collect[@]}" \
            --callgrind-out-file="$file" "${cmd[@]}" > "$file.stdout" 2> "$file.stderr" || true
        count[$tracer]=$(grep -E '^(summary|totals):' "$file" 2>/dev/null | head -1 | awk '{print $2}' || true)
        # A build older than NEAREST=1 measures the whole call there: no number.
        if [ $tracer = nearest ] && ! grep -q '^one pass of Bvh::nearest' "$file.stdout"; then unset "count[nearest]"; fi
    done
    # The ray count, from the report of the run of ours (the old report has no count: 0).
    rays=$(grep -E "^  $kind " "$out/$kind.ours.stdout" | sed -n 's/.*; \([0-9]*\) rays).*/\1/p')
    row=$(printf '%-11s %8s' "$kind" "${rays:-?}")
    for tracer in ours nearest peer embree; do
        c=${count[$tracer]:-}
        if [ -z "$c" ]; then row+=$(printf ' %12s' –)
        elif [ "${rays:-0}" -gt 0 ]; then row+=$(awk -v c="$c" -v n="$rays" 'BEGIN { printf " %12.0f", c / n }')
        else row+=$(printf ' %12s' "$c"); fi
    done
    echo "$row"
    if [ ${#cache[@]} -gt 0 ] && [ "${rays:-0}" -gt 0 ]; then
        # Data misses (reads and writes) per ray, from the events line: L1, then the last level.
        for tracer in "${!count[@]}"; do
            awk -v k="$kind" -v t="$tracer" -v n="$rays" '
                /^events:/ { for (i = 2; i <= NF; i++) col[$i] = i }
                /^(summary|totals):/ && !done { printf "%-11s %8s %16s L1 misses/ray %6.2f, L2 misses/ray %6.2f\n", "", "", t,
                    ($col["D1mr"] + $col["D1mw"]) / n, ($col["DLmr"] + $col["DLmw"]) / n; done = 1 }' "$out/$kind.$tracer"
        done
    fi
    unset count
done
rm -rf "$out"
