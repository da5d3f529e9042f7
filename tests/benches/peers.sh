#!/usr/bin/env bash
# Ours, obvhs and Embree 4 (robust) on the same rays, in one sitting: the bunny
# (69,451 triangles) and the bunny subdivided twice (1,111,216), every ray kind of
# a3-accel's throughput example, 1 and 2 threads. Run from the workspace root:
#
#   bash tests/benches/peers.sh            # ROUNDS=3 RAYS=200000 MEASURE_SECONDS=0.5 MESHES="0 2"
#
# It makes a virtual environment under $CARGO_TARGET_DIR/bench-venv/embree and
# installs embreex (which bundles Embree 4) and numpy from PyPI into it; where that
# fails it says so and the table has ours and obvhs only. Each round runs the Rust
# benchmark (ours and obvhs, interleaved inside it) and then Embree on the rays the
# benchmark wrote; the table gives the median of the rounds and the ratios. The
# ratios compare equal work: for closest hits ours is `Bvh::nearest` (t, triangle and
# barycentrics, as Embree's rtcIntersect1 and obvhs return them); the column
# "ours + resolve" is the whole `Aggregate::intersect`, with a1's resolve of the hit.
# One thread is CPU time of the tracing thread; 2 threads is wall time (both cores
# must be idle for it to mean anything).
set -euo pipefail
cd "$(dirname "$0")/../.."
target=${CARGO_TARGET_DIR:-target}
rounds=${ROUNDS:-3}
# (not SECONDS: bash counts the seconds since it started in that variable)
export RAYS=${RAYS:-200000} MEASURE_SECONDS=${MEASURE_SECONDS:-0.5}
meshes=${MESHES:-0 2}
venv=$target/bench-venv/embree
embree=yes
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import embreex, numpy' 2>/dev/null; then
    if ! { python3 -m venv "$venv" && "$venv/bin/pip" install -q embreex numpy; } >&2; then
        echo "peers.sh: could not install embreex into $venv: Embree is left out" >&2
        embree=no
    fi
fi
cargo build --release -q -p a3-accel --example throughput
bin=$target/release/examples/throughput
log=$target/peers/results.txt
mkdir -p "$target/peers"
: > "$log"
for sub in $meshes; do
    rays=$target/peers/rays-sub$sub
    for round in $(seq "$rounds"); do
        echo "== mesh subdivided $sub times, round $round" >&2
        write=""; [ "$round" = 1 ] && write=$rays
        SUBDIVIDE=$sub ROUNDS=1 WRITE_RAYS=$write "$bin" | tee /dev/stderr | sed -n "s/^RESULT /RESULT $sub /p" >> "$log"
        if [ "$embree" = yes ]; then
            "$venv/bin/python" tests/benches/embree_trace.py "$rays" "$MEASURE_SECONDS" 1,2 \
                | tee /dev/stderr | sed -n "s/^RESULT /RESULT $sub /p" >> "$log"
        fi
    done
done
python3 - "$log" <<'PY'
import collections, statistics, sys
d = collections.defaultdict(list)
for line in open(sys.argv[1]):
    _, sub, kind, tracer, threads, mrays = line.split()
    d[(sub, kind, tracer, threads)].append(float(mrays))
med = {k: statistics.median(v) for k, v in d.items()}
name = {"0": "bunny (69k)", "2": "bunny ×16 (1.1M)"}
print("\nours: the peers' work (a closest hit's t and triangle, or whether a shadow ray is blocked);")
print("ours + resolve: a closest hit with a1's resolve of it, the whole `Aggregate::intersect`.")
print("\n| mesh | rays | threads | ours | ours + resolve | Embree 4 robust | obvhs | ours / Embree | ours / obvhs |")
print("|---|---|--:|--:|--:|--:|--:|--:|--:|")
for sub in sorted({k[0] for k in med}):
    for kind in ["primary", "close-up", "random", "shadow", "shadow-rnd"]:
        for threads in sorted({k[3] for k in med if k[0] == sub}):
            get = lambda t: med.get((sub, kind, t, threads))
            ours, whole, emb, obv = get("ours"), get("ours+resolve"), get("embree"), get("obvhs")
            if ours is None:
                continue
            f = lambda x: "–" if x is None else f"{x:.2f}"
            r = lambda x: "–" if x is None else f"{ours / x:.2f}"
            print(f"| {name.get(sub, sub)} | {kind} | {threads} | {f(ours)} | {f(whole)} | {f(emb)} | {f(obv)} | {r(emb)} | {r(obv)} |")
PY
