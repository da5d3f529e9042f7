"""Ours, obvhs and Embree 4 (robust) on the same rays, their rounds alternated a second apart.

Run by tests/benches/peers.sh (which builds the Rust benchmark and makes the virtual
environment with embreex and numpy):

    python peers.py path/to/throughput workdir

Why alternate: this shared machine runs in phases of a few seconds, and its speed
changes by up to a third from one phase to the next (one process tracing the same
rays for twelve rounds of half a second read 5.4, 5.4, 5.6, 5.4, 5.4, 5.4, 5.5, 7.9,
7.3, 8.3, 8.4, 8.4 Mrays/s). A ratio of two tracers measured ten seconds apart is then
mostly the ratio of two phases. So the Rust benchmark runs as a server (`SERVE=1`:
it builds its BVH and obvhs's once, writes the rays, and measures one round of a kind
whenever asked), and this driver asks it for a round of ours and obvhs, then traces
the same rays with Embree in this process, then again in the other order, `ROUNDS`
times (default 3) for each kind and thread count; and all of it `LAUNCHES` times
(default 2), every process started anew, because a process's speed also depends, by
a few per cent for its whole life, on where its memory landed. Each ratio is taken within a round
(ours against the Embree round next to it, ours against the obvhs round the server
measured right after), and the table gives the median of those paired ratios with
their range, beside the median rates.

Environment: ROUNDS=3 LAUNCHES=2 RAYS=200000 MEASURE_SECONDS=0.5 MESHES="0 2" (times the bunny
is subdivided) ONLY=kind,kind. Where embreex cannot be imported the table has ours and
obvhs only. Every measurement goes to workdir/results.txt as
`RESULT mesh kind tracer threads Mrays/s round`.
"""

import collections
import os
import statistics
import subprocess
import sys

KINDS = ["primary", "close-up", "random", "shadow", "shadow-rnd"]
THREADS = [1, 2]
MESH_NAMES = {"0": "bunny (69k)", "2": "bunny ×16 (1.1M)"}


class Server:
    """The Rust benchmark in `SERVE=1` mode, on the bunny subdivided `sub` times (and
    writing its rays to `rays_dir`, unless None)."""

    def __init__(self, binary, sub, rays_dir, env):
        env = dict(env, SERVE="1", SUBDIVIDE=sub, RAYON_NUM_THREADS=str(max(THREADS)))
        if rays_dir:
            env["WRITE_RAYS"] = rays_dir
        self.proc = subprocess.Popen([binary], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
        for line in self.proc.stdout:
            if line.strip() == "READY":
                return
            sys.stderr.write(line)
        raise RuntimeError(f"{binary} stopped before serving (exit {self.proc.wait()})")

    def round(self, kind, threads):
        """One round: {tracer: Mrays/s} for ours, ours+resolve (closest hits) and obvhs, and ours' hit fraction."""
        self.proc.stdin.write(f"{kind} {threads}\n")
        self.proc.stdin.flush()
        rates, hits = {}, None
        for line in self.proc.stdout:
            words = line.split()
            if words == ["END"]:
                return rates, hits
            if words[:1] == ["RESULT"]:
                rates[words[2]] = float(words[4])
            elif words[:1] == ["HIT"]:
                hits = float(words[2])
        raise RuntimeError(f"the benchmark stopped in the middle of a round (exit {self.proc.wait()})")

    def close(self):
        self.proc.stdin.close()
        self.proc.wait()


def main():
    binary, workdir = sys.argv[1], sys.argv[2]
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    try:
        import embree_trace
    except ImportError as e:  # no embreex or numpy in this interpreter
        embree_trace = None
        print(f"peers.py: Embree is left out ({e})", file=sys.stderr)
    rounds = int(os.environ.get("ROUNDS", "3"))
    launches = int(os.environ.get("LAUNCHES", "2"))
    seconds = float(os.environ.get("MEASURE_SECONDS", "0.5"))
    meshes = os.environ.get("MESHES", "0 2").split()
    kinds = [k for k in os.environ.get("ONLY", ",".join(KINDS)).split(",") if k in KINDS]
    env = dict(os.environ, RAYS=os.environ.get("RAYS", "200000"), MEASURE_SECONDS=str(seconds))
    os.makedirs(workdir, exist_ok=True)
    rows = []  # (mesh, kind, tracer, threads, mrays, round)
    for sub in meshes:
        rays_dir = f"{workdir}/rays-sub{sub}"
        for launch in range(launches):
            # Every tracer's process (and Embree's scene) anew in each launch: where a
            # process's memory lands changes its speed by a few per cent for its life.
            server = Server(binary, sub, rays_dir, env)
            scene, procs = None, {}
            if embree_trace:
                scene = embree_trace.load_scene(rays_dir)
                embree_trace.trace(scene, "primary", *(a[:1] for a in embree_trace.load_rays(rays_dir, "primary")))
                procs = {n: embree_trace.Processes(rays_dir, kinds, n) for n in THREADS if n > 1}
            for kind in kinds:
                rays = embree_trace.load_rays(rays_dir, kind) if scene else None
                hit_word = "blocked" if kind.startswith("shadow") else "hit"
                for n in THREADS:
                    for q in range(rounds):
                        r = launch * rounds + q
                        # Ours first in even rounds, Embree first in odd ones.
                        for side in ("ours", "embree") if r % 2 == 0 else ("embree", "ours"):
                            if side == "ours":
                                rates, hits = server.round(kind, n)
                                rows += [(sub, kind, tracer, n, x, r) for tracer, x in rates.items()]
                                if hits is not None and r == 0:
                                    print(f"  {kind:<10} ours {100 * hits:4.1f}% {hit_word}", file=sys.stderr)
                            elif scene is not None:
                                if n == 1:
                                    x, hits = embree_trace.timed(scene, kind, rays, seconds)
                                    if r == 0:
                                        print(f"  {kind:<10} Embree {100 * hits:4.1f}% {hit_word}", file=sys.stderr)
                                else:
                                    x = procs[n].run(kind, seconds)
                                rows.append((sub, kind, "embree", n, x, r))
                    first = launch * rounds
                    done = [f"{t} {x:.2f}" for (s, k, t, m, x, q) in rows if (s, k, m, q) == (sub, kind, n, first)]
                    print(f"mesh {sub}, launch {launch + 1}, {kind}, {n} thread(s): " + ", ".join(done), file=sys.stderr)
            # Embree's processes first: forked after the server started, they hold its stdin too.
            for p in procs.values():
                p.close()
            server.close()
            del scene
    with open(f"{workdir}/results.txt", "w") as log:
        for row in rows:
            print("RESULT " + " ".join(str(x) for x in row), file=log)
    print_table(rows)


def print_table(rows):
    rate = collections.defaultdict(dict)  # (mesh, kind, threads, tracer) -> {round: Mrays/s}
    for sub, kind, tracer, n, x, r in rows:
        rate[(sub, kind, n, tracer)][r] = x

    def median(key):
        v = list(rate.get(key, {}).values())
        return statistics.median(v) if v else None

    def paired(key, other):
        """Median and range over the rounds of ours / other in the same round."""
        a, b = rate.get(key, {}), rate.get(other, {})
        ratios = [a[r] / b[r] for r in a if r in b and b[r] > 0]
        if not ratios:
            return "–"
        return f"{statistics.median(ratios):.2f} ({min(ratios):.2f}–{max(ratios):.2f})"

    print("\nours: the peers' work (a closest hit's t and triangle, or whether a shadow ray is blocked);")
    print("ours + resolve: a closest hit with a1's resolve of it, the whole `Aggregate::intersect`.")
    print("Rates: medians of the rounds. Ratios: medians (and ranges) of the ratios within each round.")
    print("\n| mesh | rays | threads | ours | ours + resolve | Embree 4 robust | obvhs | ours / Embree | ours / obvhs |")
    print("|---|---|--:|--:|--:|--:|--:|--:|--:|")
    for sub in sorted({k[0] for k in rate}):
        for kind in KINDS:
            for n in THREADS:
                key = lambda tracer: (sub, kind, n, tracer)
                if key("ours") not in rate:
                    continue
                f = lambda x: "–" if x is None else f"{x:.2f}"
                cells = [f(median(key(t))) for t in ("ours", "ours+resolve", "embree", "obvhs")]
                ratios = [paired(key("ours"), key(t)) for t in ("embree", "obvhs")]
                print(f"| {MESH_NAMES.get(sub, sub)} | {kind} | {n} | " + " | ".join(cells + ratios) + " |")


if __name__ == "__main__":
    main()
