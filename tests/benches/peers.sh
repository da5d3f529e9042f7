#!/usr/bin/env bash
# Ours, obvhs and Embree 4 (robust) on the same rays, in one sitting: the bunny
# (69,451 triangles) and the bunny subdivided twice (1,111,216), every ray kind of
# a3-accel's throughput example, 1 and 2 threads. Run from the workspace root:
#
#   bash tests/benches/peers.sh            # ROUNDS=3 LAUNCHES=2 RAYS=200000 MEASURE_SECONDS=0.5 MESHES="0 2"
#
# It makes a virtual environment under $CARGO_TARGET_DIR/bench-venv/embree and
# installs embreex (which bundles Embree 4) and numpy from PyPI into it; where that
# fails it says so and the table has ours and obvhs only. tests/benches/peers.py then
# runs the Rust benchmark as a server and alternates its rounds (ours, then obvhs)
# with Embree's on the rays the benchmark wrote, a second apart, and gives the median
# of the rounds and of the ratios within each round (why: see peers.py). The
# ratios compare equal work: for closest hits ours is `Bvh::nearest` (t, triangle and
# barycentrics, as Embree's rtcIntersect1 and obvhs return them); the column
# "ours + resolve" is the whole `Aggregate::intersect`, with a1's resolve of the hit.
# One thread is CPU time of the tracing thread; 2 threads is wall time (both cores
# must be idle for it to mean anything).
set -euo pipefail
cd "$(dirname "$0")/../.."
target=${CARGO_TARGET_DIR:-target}
# (not SECONDS: bash counts the seconds since it started in that variable)
export ROUNDS=${ROUNDS:-3} LAUNCHES=${LAUNCHES:-2} RAYS=${RAYS:-200000} MEASURE_SECONDS=${MEASURE_SECONDS:-0.5} MESHES=${MESHES:-0 2}
venv=$target/bench-venv/embree
embree=yes
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import embreex, numpy' 2>/dev/null; then
    if ! { python3 -m venv "$venv" && "$venv/bin/pip" install -q embreex numpy; } >&2; then
        echo "peers.sh: could not install embreex into $venv: Embree is left out" >&2
        embree=no
    fi
fi
cargo build --release -q -p a3-accel --example throughput
python=python3
if [ "$embree" = yes ]; then python=$venv/bin/python; fi
"$python" tests/benches/peers.py "$target/release/examples/throughput" "$target/peers"
