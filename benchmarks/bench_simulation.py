"""Benchmark: simulated-execution trials per second on the peg-in-hole example.

Run:  python benchmarks/bench_simulation.py [--trials N] [--fallback-trials M]

The chosen pose of ``peg_in_hole_r5``, N trials (default 200) of the single-shot and the loop
procedures on the same truths, through Embree (embreex) and M trials (default 1: trimesh's own
engine is slow) through trimesh's ray engine, in the same run.
"""

from __future__ import annotations

import argparse
import sys
import time

from apo_kb.kb import default_catalog, load_catalog
from apo_kb.sensing.simulate import simulate


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--fallback-trials", type=int, default=1)
    args = parser.parse_args()
    kb = load_catalog(default_catalog())
    simulate(kb, "peg_in_hole_r5", trials=1, seed=0, candidates=1)  # warm caches
    for engine, trials in (("embree", args.trials), ("trimesh", args.fallback_trials)):
        start = time.perf_counter()
        result = simulate(kb, "peg_in_hole_r5", trials=trials, seed=0, candidates=1, engine=engine)
        elapsed = time.perf_counter() - start
        o = result.outcomes[0]
        print(
            f"{engine:<8}: {trials} trials in {elapsed:7.2f} s = {trials / elapsed:8.2f} trials/s "
            f"({o.observations / max(o.trials, 1):.2f} observations per loop trial)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
