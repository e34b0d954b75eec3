"""Benchmark: contact analysis, batched and one by one, against an LP formulation; the enumeration.

Run:  python benchmarks/bench_contact.py [--count N] [--seed S]

The batched engine (``analyse_batch``), the engine one configuration at a time
(``ContactSet.from_arrays`` + ``analyse``) and the baseline (one HiGHS LP per
normal) analyse the same batch in the same run, so the ratios are meaningful on
a noisy machine.  The batch mixes small-integer normals (degenerate, rich in
opposite and coplanar normals) and random float normals, with up to 8 point
contacts each.  The batched results are checked against the one-by-one ones
(sextuplets, implicit equalities, subspaces, rotation signs).  Everything runs in
this one process on one core (BLAS threads are limited to one before numpy is
imported).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from typing import cast

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from apo_kb.contact import (  # noqa: E402
    AnalysisBatch,
    ContactAnalysis,
    ContactSet,
    analyse,
    analyse_batch,
)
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

    def batched() -> object:
        return analyse_batch([p for p, _ in configs], [n for _, n in configs])

    def one_by_one() -> list[ContactAnalysis]:
        return [analyse(ContactSet.from_arrays(p, n)) for p, n in configs]

    def baseline() -> list[tuple[int, int, int]]:
        return [lp_triplet(n) for _, n in configs]

    batch_time, batched_result = timed(batched, repeat=3)
    single_time, single_result = timed(one_by_one, repeat=3)
    lp_time, lp_result = timed(baseline)
    results = cast(AnalysisBatch, batched_result)
    singles = cast(list[ContactAnalysis], single_result)
    lp_triplets = cast(list[tuple[int, int, int]], lp_result)
    mismatches = sum(s.translation.triplet != t for s, t in zip(singles, lp_triplets, strict=True))
    differing = sum(not _same(results[i], s) for i, s in enumerate(singles))
    batch_rate, single_rate = args.count / batch_time, args.count / single_time
    lp_rate = args.count / lp_time
    print(f"configurations: {args.count} (seed {args.seed}), up to 8 point contacts each")
    print(f"batched (analyse_batch):     {batch_rate:10.0f} configurations/s  (median of 3)")
    print(f"one by one (analyse):        {single_rate:10.0f} configurations/s  (median of 3)")
    print(f"baseline (HiGHS, LP/normal): {lp_rate:10.0f} configurations/s")
    print(f"ratio batched / one by one:  {batch_rate / single_rate:10.1f}x")
    print(f"ratio one by one / baseline: {single_rate / lp_rate:10.1f}x")
    print(f"triplets differing from LP:  {mismatches:10d}")
    print(f"batched differing from one by one: {differing:4d}")

    for name, vocab, repeat in (
        ("polyhedral", polyhedral_vocabulary(), 5),
        ("extended", extended_vocabulary(), 5),
        ("extended-rich", extended_vocabulary(rich=True), 3),
    ):
        seconds, table = timed(
            lambda v=vocab: transition_table(enumerate_transitions(v)), repeat=repeat
        )
        counts = table.counts()  # type: ignore[attr-defined]
        print(
            f"enumerate + classify {name:<13}: {seconds * 1000:7.0f} ms  (median of {repeat}; "
            f"{counts['transitions']} transitions, {counts['vision']} need vision)"
        )
    return 1 if mismatches or differing else 0


def _same(a: ContactAnalysis, b: ContactAnalysis) -> bool:
    ta, tb = a.translation, b.translation
    return (
        a.sextuplet == b.sextuplet
        and a.exact == b.exact
        and np.array_equal(ta.implicit, tb.implicit)
        and np.array_equal(ta.maintaining, tb.maintaining)
        and np.array_equal(ta.detaching, tb.detaching)
        and np.array_equal(ta.constraining, tb.constraining)
        and np.array_equal(a.rotation.signs, b.rotation.signs)
    )


if __name__ == "__main__":
    sys.exit(main())
