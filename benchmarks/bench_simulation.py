"""Benchmark: simulated-execution trials per second on the peg-in-hole example.

Run:  python benchmarks/bench_simulation.py [--trials N] [--fallback-trials M]

The chosen pose of ``peg_in_hole_r5``, N trials (default 200) of the single-shot and the loop
procedures on the same truths, through Embree (embreex) and M trials (default 1: trimesh's own
engine is slow) through trimesh's ray engine, and N trials through Embree cast one laser line
per call (``RAY_BATCH``, the batching before it was measured), in the same run; ratios
against both.
"""

from __future__ import annotations

import argparse
import sys
import time

from apo_kb.kb import default_catalog, load_catalog
from apo_kb.sensing import lrf
from apo_kb.sensing.simulate import simulate


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--fallback-trials", type=int, default=1)
    args = parser.parse_args()
    kb = load_catalog(default_catalog())
    simulate(kb, "peg_in_hole_r5", trials=1, seed=0, candidates=1)  # warm caches
    rates = {}
    runs = (
        ("embree", "embree", args.trials, None),
        ("trimesh", "trimesh", args.fallback_trials, lrf.RAY_BATCH["trimesh"]),
        ("embree, one line per call", "embree", args.trials, lrf.RAYS_PER_LINE),
    )
    for label, engine, trials, batch in runs:
        saved = lrf.RAY_BATCH[engine]
        lrf.RAY_BATCH[engine] = batch
        try:
            start = time.perf_counter()
            result = simulate(
                kb, "peg_in_hole_r5", trials=trials, seed=0, candidates=1, engine=engine
            )
            elapsed = time.perf_counter() - start
        finally:
            lrf.RAY_BATCH[engine] = saved
        o = result.outcomes[0]
        rates[label] = trials / elapsed
        print(
            f"{label:<26}: {trials} trials in {elapsed:7.2f} s = {rates[label]:8.2f} trials/s "
            f"({o.observations / max(o.trials, 1):.2f} observations per loop trial)"
        )
    embree, per_line = rates["embree"], rates["embree, one line per call"]
    print(f"ratio embree / trimesh engine:           {embree / rates['trimesh']:8.1f}x")
    print(f"ratio embree / embree one line per call: {embree / per_line:8.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
