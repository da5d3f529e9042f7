"""Embree 4 (robust mode) on the rays a3's throughput example wrote (WRITE_RAYS=dir).

Run by tests/benches/peers.sh, which makes the virtual environment (embreex, numpy)
and the ray files. Prints `RESULT kind embree threads Mrays/s` lines, as the Rust
benchmark does, and the hit fractions (to check that all tracers saw the same rays).

The Python binding (embreex) loops over the rays in compiled code, one
rtcIntersect1 / rtcOccluded1 per ray, filling each ray from the numpy arrays: that
loop is counted against Embree (a few per cent of a ray's time). Two "threads" are
two processes, each with its own copy of the scene, tracing half the rays at the
same moment (a barrier starts them together): the binding's loop may hold Python's
lock, and processes do not depend on whether it does.

With 0 seconds and threads "1" each kind is traced once, for callgrind
(tests/benches/traversal_callgrind.sh counts the instructions of Embree's calls).
"""

import multiprocessing as mp
import sys
import time

import numpy as np
from embreex import mesh_construction, rtcore_scene

KINDS = ["primary", "close-up", "random", "shadow", "shadow-rnd"]


def load_scene(folder):
    vertices = np.fromfile(f"{folder}/vertices.f32", dtype="<f4").reshape(-1, 3)
    indices = np.fromfile(f"{folder}/indices.u32", dtype="<u4").reshape(-1, 3).astype(np.int32)
    scene = rtcore_scene.EmbreeScene(robust=True)
    mesh_construction.TriangleMesh(scene, vertices, indices)
    return scene


def load_rays(folder, kind):
    r = np.fromfile(f"{folder}/{kind}.f32", dtype="<f4").reshape(-1, 7)
    return np.ascontiguousarray(r[:, 0:3]), np.ascontiguousarray(r[:, 3:6]), np.ascontiguousarray(r[:, 6])


def trace(scene, kind, o, d, t_max):
    if kind.startswith("shadow"):
        return scene.run(o, d, dists=t_max, query="OCCLUDED")  # -1: not occluded
    return scene.run(o, d, query="INTERSECT")  # primitive id, -1: miss


def timed(scene, kind, rays, seconds):
    """Mrays/s over at least `seconds` of this thread's CPU time, and the hit fraction."""
    o, d, t_max = rays
    start, traced = time.thread_time(), 0
    while traced == 0 or time.thread_time() - start < seconds:
        result = trace(scene, kind, o, d, t_max)
        traced += len(o)
    return traced / (time.thread_time() - start) / 1e6, float(np.mean(result != -1))


def worker(folder, kind, part, parts, seconds, barrier, out):
    scene = load_scene(folder)
    o, d, t_max = (a[part::parts].copy() for a in load_rays(folder, kind))
    trace(scene, kind, o[:1], d[:1], t_max[:1])  # builds the BVH (embreex commits lazily)
    barrier.wait()
    start, traced = time.perf_counter(), 0
    while traced == 0 or time.perf_counter() - start < seconds:
        trace(scene, kind, o, d, t_max)
        traced += len(o)
    out.put((traced, time.perf_counter() - start))


def main():
    folder = sys.argv[1]
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 0.5
    threads = [int(t) for t in (sys.argv[3] if len(sys.argv) > 3 else "1,2").split(",")]
    kinds = sys.argv[4].split(",") if len(sys.argv) > 4 else KINDS
    start = time.perf_counter()
    scene = load_scene(folder)
    trace(scene, "primary", *(a[:1] for a in load_rays(folder, "primary")))
    print(f"embree: robust scene built in {time.perf_counter() - start:.3f} s")
    for kind in kinds:
        rays = load_rays(folder, kind)
        mrays, hits = timed(scene, kind, rays, seconds)
        word = "blocked" if kind.startswith("shadow") else "hit"
        print(f"  {kind:<10} {mrays:6.2f} Mrays/s Embree 4 robust ({100 * hits:4.1f}% {word}; {len(rays[0])} rays)")
        print(f"RESULT {kind} embree 1 {mrays:.3f}")
        for n in (t for t in threads if t > 1):
            ctx = mp.get_context("fork")
            barrier, out = ctx.Barrier(n), ctx.Queue()
            procs = [ctx.Process(target=worker, args=(folder, kind, k, n, seconds, barrier, out)) for k in range(n)]
            for p in procs:
                p.start()
            results = [out.get() for _ in procs]
            for p in procs:
                p.join()
            total = sum(r[0] for r in results) / max(r[1] for r in results) / 1e6
            print(f"  {'':<10} {total:6.2f} Mrays/s on {n} processes")
            print(f"RESULT {kind} embree {n} {total:.3f}")


if __name__ == "__main__":
    main()
