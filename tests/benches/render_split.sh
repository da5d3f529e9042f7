#!/usr/bin/env bash
# Where the whole render's time goes against its own traversal (issue 15, item 2), by
# perf's samples inside one process: the render of a3-accel's render_rate example
# (the bunny at 1024², one thread, ROUNDS renders), its samples split into the
# traversal (Bvh::traverse and its loop Bvh::visit, Bvh::nearest, Bvh::intersect, a1's
# resolve, the triangle test, the
# thread-local stack) and the rest of the render pass (the frame loop with the camera
# rays, Phong, powf, the image's allocation and first touch). perf samples the renders
# only (the example switches its events on and off through control FIFOs): loading the
# mesh and building the BVH are left out. Until 2026-12-25 they were filtered out by
# function name instead, and the kernel's page faults while loading (about 420 samples a
# run, nine renders' rest is about 1,500) were counted as the render's: the render's
# ratio came out 0.70 where it was 0.77.
#
#   bash tests/benches/render_split.sh                 # ROUNDS=9 RUNS=3
#   BIN=/path/to/saved/render_rate bash tests/benches/render_split.sh   # an older build
#
# Why samples and not only wall time: the traversal and the rest take turns pixel by
# pixel, so whatever slows the machine down in a sitting slows both alike, and
# `traversal / (traversal + rest)` estimates the render's rate against the raw
# traversal's far more steadily than two wall times taken seconds apart (which moved by
# ±10 % between runs on the shared machines of docs/speed.md). It assumes the traversal
# costs what it costs alone; render_rate's wall times check that. The top of the rest is
# printed by function. Needs `perf` (Debian: linux-perf); without it, says so and stops.
set -euo pipefail
cd "$(dirname "$0")/../.."
target=${CARGO_TARGET_DIR:-target}
if ! command -v perf >/dev/null; then
    echo "render_split.sh: perf is not installed (Debian: apt install linux-perf); nothing measured" >&2
    exit 1
fi
if [ -z "${BIN:-}" ]; then
    cargo build --release -q -p a3-accel --example render_rate
    BIN=$target/release/examples/render_rate
fi
data=$(mktemp -d)
trap 'rm -rf "$data"' EXIT
mkfifo "$data/ctl" "$data/ack"
for run in $(seq "${RUNS:-3}"); do
    PERF_CTL_FIFO=$data/ctl PERF_ACK_FIFO=$data/ack ROUNDS=${ROUNDS:-9} ONLY=render \
        perf record -q -F 4999 -D -1 --control "fifo:$data/ctl,$data/ack" -o "$data/perf.data" "$BIN" \
        >/dev/null 2>"$data/err" || { cat "$data/err" >&2; exit 1; }
    perf report -i "$data/perf.data" --no-children --sort symbol -F overhead,sample,sym 2>/dev/null >"$data/report"
    python3 - "$data/report" "$run" <<'PY'
import re, sys
traversal_fns = ("Bvh::traverse", "Bvh::visit", "Bvh::nearest", "Aggregate>::intersect", "resolve_with_vertices",
                 "V3::vectorize", "test_triangle", "LocalKey", "call_once", "Search")
traversal, rest, kernel, by_fn = 0, 0, 0, {}
for line in open(sys.argv[1]):
    m = re.match(r"\s*[\d.]+%\s+(\d+)\s+\[(.)\]\s+(.*)", line)
    if not m:
        continue
    n, fn = int(m.group(1)), re.sub(r"(\s+-)*\s*$", "", m.group(3))
    kernel += n if m.group(2) == "k" else 0
    if any(k in fn for k in traversal_fns):
        traversal += n
    else:
        rest += n
        by_fn[fn] = by_fn.get(fn, 0) + n
if traversal == 0:
    sys.exit("render_split.sh: no samples in the renders: this render_rate does not switch perf's events on "
             "(PERF_CTL_FIFO, from 2026-12-25 on)")
top = sorted(by_fn.items(), key=lambda kv: -kv[1])[:6]
print(f"run {sys.argv[2]}: traversal {traversal} samples, the rest {rest} ({rest / traversal:.3f} of the traversal): "
      f"the render at {traversal / (traversal + rest):.3f}x the traversal's rate")
for fn, n in top:
    print(f"    {n / traversal:6.3f}  {fn[:90]}")
print(f"    {kernel / traversal:6.3f}  the kernel, all of it (page faults on the image, mostly)")
PY
done
