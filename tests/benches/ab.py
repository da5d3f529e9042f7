"""Two builds of a3's throughput benchmark on the same rays, their rounds alternated.

    cargo build --release -p a3-accel --example throughput && cp target/release/examples/throughput /tmp/old
    ... change the code, build again ...
    python3 tests/benches/ab.py /tmp/old target/release/examples/throughput

Both run as servers (`SERVE=1`, see peers.py for why rounds must be close together on
this machine), each with its own BVH of the same mesh and the same rays; for each kind
the driver asks old then new for a round, then new then old, `ROUNDS` times (default
10), and prints new / old: the median of the ratios within each round, their range,
and the median rates. Only ours is measured (`PEERS=none`); closest hits give both
`Bvh::nearest` (ours) and the whole call with the resolve (ours+resolve).

Environment: ROUNDS=10 RAYS=200000 MEASURE_SECONDS=0.5 MESH=0 (times the bunny is
subdivided) ONLY=kind,kind THREADS=1.
"""

import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peers import KINDS, Server  # noqa: E402


def main():
    old_bin, new_bin = sys.argv[1], sys.argv[2]
    rounds = int(os.environ.get("ROUNDS", "10"))
    threads = int(os.environ.get("THREADS", "1"))
    kinds = [k for k in os.environ.get("ONLY", ",".join(KINDS)).split(",") if k in KINDS]
    env = dict(
        os.environ,
        PEERS="none",
        RAYS=os.environ.get("RAYS", "200000"),
        MEASURE_SECONDS=os.environ.get("MEASURE_SECONDS", "0.5"),
    )
    mesh = os.environ.get("MESH", "0")
    servers = {"old": Server(old_bin, mesh, None, env), "new": Server(new_bin, mesh, None, env)}
    print(f"new: {new_bin}\nold: {old_bin}\n{threads} thread(s), {rounds} rounds of each kind\n")
    print(f"{'kind':<11} {'tracer':<13} {'new / old':>9}  {'range':<11}  {'old':>6}  {'new':>6}  Mrays/s")
    for kind in kinds:
        rates = {"old": [], "new": []}
        for r in range(rounds):
            for side in ("old", "new") if r % 2 == 0 else ("new", "old"):
                rates[side].append(servers[side].round(kind, threads)[0])
        for tracer in rates["old"][0]:
            old = [x[tracer] for x in rates["old"]]
            new = [x[tracer] for x in rates["new"]]
            ratios = [n / o for n, o in zip(new, old)]
            print(
                f"{kind:<11} {tracer:<13} {statistics.median(ratios):9.3f}  "
                f"{min(ratios):.2f}–{max(ratios):.2f}  {statistics.median(old):6.2f}  {statistics.median(new):6.2f}",
                flush=True,
            )
    for s in servers.values():
        s.close()


if __name__ == "__main__":
    main()
