"""Embree 4 (robust mode) on the rays a3's throughput example wrote (WRITE_RAYS=dir).

Used by tests/benches/peers.py (run by peers.sh, which makes the virtual environment
with embreex and numpy), which alternates its rounds with the Rust benchmark's. Run
alone, on a folder of ray files, it prints `RESULT kind embree threads Mrays/s` lines,
as the Rust benchmark does, and the hit fractions (to check that all tracers saw the
same rays).

The Python binding (embreex) loops over the rays in compiled code, one
rtcIntersect1 / rtcOccluded1 per ray, filling each ray from the numpy arrays: that
loop is counted against Embree (a few per cent of a ray's time). Two "threads" are
two processes (`Processes`).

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


def _worker(folder, kinds, part, parts, commands, barrier, out):
    """One of the processes of `Processes`: its part of every kind's rays, traced on command."""
    scene = load_scene(folder)
    rays = {kind: tuple(a[part::parts].copy() for a in load_rays(folder, kind)) for kind in kinds}
    trace(scene, "primary", *(a[:1] for a in rays[kinds[0]]))  # builds the BVH (embreex commits lazily)
    out.put("ready")
    for kind, seconds in iter(commands.get, None):
        o, d, t_max = rays[kind]
        barrier.wait()
        start, traced = time.perf_counter(), 0
        while traced == 0 or time.perf_counter() - start < seconds:
            trace(scene, kind, o, d, t_max)
            traced += len(o)
        out.put((traced, time.perf_counter() - start))


class Processes:
    """Embree on `n` "threads": `n` processes, each with its own copy of the scene and
    its share of every kind's rays, made once and kept, tracing at the same moment
    (a barrier starts them together) whenever `run` asks. The binding's loop may hold
    Python's lock, and processes do not depend on whether it does."""

    def __init__(self, folder, kinds, n):
        ctx = mp.get_context("fork")
        self.barrier, self.out = ctx.Barrier(n), ctx.Queue()
        self.commands = [ctx.Queue() for _ in range(n)]
        self.procs = [
            ctx.Process(target=_worker, args=(folder, kinds, k, n, self.commands[k], self.barrier, self.out))
            for k in range(n)
        ]
        for p in self.procs:
            p.start()
        for _ in self.procs:
            self.out.get()

    def run(self, kind, seconds):
        """Mrays/s of all the processes together, by wall time (at least `seconds`)."""
        for c in self.commands:
            c.put((kind, seconds))
        results = [self.out.get() for _ in self.procs]
        return sum(r[0] for r in results) / max(r[1] for r in results) / 1e6

    def close(self):
        for c in self.commands:
            c.put(None)
        for p in self.procs:
            p.join()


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
            procs = Processes(folder, [kind], n)
            total = procs.run(kind, seconds)
            procs.close()
            print(f"  {'':<10} {total:6.2f} Mrays/s on {n} processes")
            print(f"RESULT {kind} embree {n} {total:.3f}")


if __name__ == "__main__":
    main()
