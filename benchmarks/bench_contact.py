"""Benchmark: contact analysis against a straightforward LP formulation, and the enumeration.

Run:  python benchmarks/bench_contact.py [--count N] [--seed S]

Both the engine and the baseline analyse the same batch in the same run, so the
ratio is meaningful on a noisy machine.  The batch mixes small-integer normals
(degenerate, rich in opposite and coplanar normals) and random float normals,
with up to 8 point contacts each.  Everything runs in this one process on one
core (BLAS threads are limited to one before numpy is imported).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from apo_kb.contact import ContactSet, analyse  # noqa: E402
from apo_kb.contact.lp_reference import lp_triplet  # noqa: E402
from apo_kb.transitions.enumerate import enumerate_transitions  # noqa: E402
from apo_kb.transitions.graph import transition_table  # noqa: E402
from apo_kb.transitions.vocabulary import extended_vocabulary, polyhedral_vocabulary  # noqa: E402


def batch(count: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Random configurations of 0 to 8 point contacts."""
    rng = np.random.default_rng(seed)
    configs = []
    for i in range(count):
        k = int(rng.integers(0, 9))
        if i % 2 == 0:
            normals = rng.integers(-2, 3, size=(k, 3)).astype(float)
            normals = normals[np.abs(normals).sum(axis=1) > 0]
            points = rng.integers(-5, 6, size=(len(normals), 3)).astype(float)
        else:
            normals = rng.normal(size=(k, 3))
            points = rng.uniform(-5, 5, size=(k, 3))
        configs.append((points, normals))
    return configs


def timed(function: object, repeat: int = 1) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()  # type: ignore[operator]
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=4000, help="configurations (default 4000)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    configs = batch(args.count, args.seed)

    def engine() -> list[tuple[int, ...]]:
        return [analyse(ContactSet.from_arrays(p, n)).sextuplet for p, n in configs]

    def baseline() -> list[tuple[int, int, int]]:
        return [lp_triplet(n) for _, n in configs]

    engine_time, sextuplets = timed(engine, repeat=3)
    lp_time, lp_triplets = timed(baseline)
    mismatches = sum(
        1
        for s, t in zip(sextuplets, lp_triplets, strict=True)
        if tuple(s[:3]) != t  # type: ignore[arg-type]
    )
    engine_rate, lp_rate = args.count / engine_time, args.count / lp_time
    print(f"configurations: {args.count} (seed {args.seed}), up to 8 point contacts each")
    print(f"engine (exact/float cone):   {engine_rate:10.0f} configurations/s  (median of 3)")
    print(f"baseline (HiGHS, LP/normal): {lp_rate:10.0f} configurations/s")
    print(f"ratio engine / baseline:     {engine_rate / lp_rate:10.1f}x")
    print(f"triplets differing:          {mismatches:10d}")

    for name, vocab in (
        ("polyhedral", polyhedral_vocabulary()),
        ("extended", extended_vocabulary()),
    ):
        seconds, table = timed(lambda v=vocab: transition_table(enumerate_transitions(v)), repeat=5)
        counts = table.counts()  # type: ignore[attr-defined]
        print(
            f"enumerate + classify {name:<10}: {seconds * 1000:7.0f} ms  (median of 5; "
            f"{counts['transitions']} transitions, {counts['vision']} need vision)"
        )
    return 1 if mismatches else 0


if __name__ == "__main__":
    sys.exit(main())
