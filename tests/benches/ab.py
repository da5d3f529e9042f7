"""Two builds of a3's throughput benchmark on the same rays, their rounds alternated.

    cargo build --release -p a3-accel --example throughput && cp target/release/examples/throughput /tmp/old
    ... change the code, build again ...
    python3 tests/benches/ab.py /tmp/old target/release/examples/throughput

Both run as servers (`SERVE=1`, see peers.py for why rounds must be close together on
this machine), each with its own BVH of the same mesh and the same rays; for each kind
the driver asks old then new for a round, then new then old, `ROUNDS` times (default
6), in each of `LAUNCHES` (default 3) pairs of processes started anew (a process's
speed also depends, for its whole life, on where its memory landed), and prints new /
old: the median of the ratios within each round, their range, the median rates and
each launch's median ratio. Only ours is measured (`PEERS=none`); closest hits give both
`Bvh::nearest` (ours) and the whole call with the resolve (ours+resolve).

Environment: ROUNDS=6 LAUNCHES=3 RAYS=200000 MEASURE_SECONDS=0.5 MESH=0 (times the bunny is
subdivided) ONLY=kind,kind THREADS=1, and OLD_ENV / NEW_ENV ("NAME=value ...") for
one side's process only, to compare one build under two settings.
"""

import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peers import KINDS, Server  # noqa: E402


def main():
    old_bin, new_bin = sys.argv[1], sys.argv[2]
    rounds = int(os.environ.get("ROUNDS", "6"))
    threads = int(os.environ.get("THREADS", "1"))
    kinds = [k for k in os.environ.get("ONLY", ",".join(KINDS)).split(",") if k in KINDS]
    env = dict(
        os.environ,
        PEERS="none",
        RAYS=os.environ.get("RAYS", "200000"),
        MEASURE_SECONDS=os.environ.get("MEASURE_SECONDS", "0.5"),
    )
    mesh = os.environ.get("MESH", "0")
    launches = int(os.environ.get("LAUNCHES", "3"))
    # OLD_ENV / NEW_ENV: "NAME=value ..." for one side only (the same build under two settings).
    side_env = {side: dict(w.split("=", 1) for w in os.environ.get(f"{side.upper()}_ENV", "").split()) for side in ("old", "new")}
    print(f"new: {new_bin}\nold: {old_bin}\n{threads} thread(s), {launches} launches of {rounds} rounds of each kind\n")
    rates = {(kind, side): [] for kind in kinds for side in ("old", "new")}
    for launch in range(launches):
        # Each launch starts both anew (in the other order each time): where a process's
        # memory lands changes its speed by a few per cent for its whole life.
        order = ("old", "new") if launch % 2 == 0 else ("new", "old")
        bins = {"old": old_bin, "new": new_bin}
        servers = {side: Server(bins[side], mesh, None, dict(env, **side_env[side])) for side in order}
        for kind in kinds:
            for r in range(rounds):
                for side in ("old", "new") if r % 2 == 0 else ("new", "old"):
                    rates[(kind, side)].append(servers[side].round(kind, threads)[0])
        for s in servers.values():
            s.close()
    print(f"{'kind':<11} {'tracer':<13} {'new / old':>9}  {'range':<11}  {'old':>6}  {'new':>6}  Mrays/s")
    for kind in kinds:
        old_rounds, new_rounds = rates[(kind, "old")], rates[(kind, "new")]
        for tracer in old_rounds[0]:
            old = [x[tracer] for x in old_rounds]
            new = [x[tracer] for x in new_rounds]
            ratios = [n / o for n, o in zip(new, old)]
            per_launch = [statistics.median(ratios[i * rounds : (i + 1) * rounds]) for i in range(launches)]
            print(
                f"{kind:<11} {tracer:<13} {statistics.median(ratios):9.3f}  "
                f"{min(ratios):.2f}–{max(ratios):.2f}  {statistics.median(old):6.2f}  {statistics.median(new):6.2f}"
                f"  (launches: {', '.join(f'{x:.3f}' for x in per_launch)})"
            )

if __name__ == "__main__":
    main()
