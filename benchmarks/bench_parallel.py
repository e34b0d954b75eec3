"""Benchmark: simulated trials and plans per second in one process and shared among
worker processes.

Run:  python benchmarks/bench_parallel.py [--trials N] [--plans P] [--jobs J] [--repeats R]
          [--dask ADDRESS|local]

Simulation: the chosen pose and two runners-up of ``peg_in_hole_r5``, N trials each
(default 120).  Planning: the six bundled task instances, each planned P / 6 times
(default P = 120), through ``apo_kb.plan_all``.  Each once with one process and once
with J worker processes (default 2), alternately, R times (default 3); each rate is the
median of its R repeats and the speed-up is the ratio of the medians of the same run.
With ``--dask``, a third way in the same run: on the workers of that Dask cluster
(``local``: a ``LocalCluster`` of J single-threaded worker processes, started once
before the runs).  Every run's output must be the same byte for byte, or the benchmark
fails.  The
machine's load (``os.getloadavg``) is printed before and after, because the ratio means
little on a loaded machine.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from collections.abc import Callable
from contextlib import nullcontext
from typing import Any

from apo_kb.api import plan_all
from apo_kb.cluster import dask_client
from apo_kb.kb import default_catalog, read_catalog
from apo_kb.planning.strategy import Strategy, plan
from apo_kb.sensing.simulate import simulate


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=120)
    p.add_argument("--plans", type=int, default=120)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--dask", metavar="ADDRESS", help="also on this Dask cluster ('local')")
    args = p.parse_args(argv)
    kb = read_catalog(default_catalog())
    strategy = plan(kb, "peg_in_hole_r5")
    ids = sorted(kb.instances) * max(args.plans // len(kb.instances), 1)
    print(f"cores usable: {len(os.sched_getaffinity(0))}; load before: {os.getloadavg()}")
    with dask_client(args.dask, args.jobs) if args.dask else nullcontext() as client:
        ways: dict[str, dict[str, Any]] = {
            "1 process": {"jobs": 1},
            f"{args.jobs} processes": {"jobs": args.jobs},
        }
        if client is not None:
            ways[f"Dask ({args.dask})"] = {"jobs": args.jobs, "dask": client}

        def trials(way: dict[str, Any]) -> str:
            sim = simulate(kb, strategy, trials=args.trials, seed=0, candidates=3, **way)
            return json.dumps(sim.to_dict())

        def plans(way: dict[str, Any]) -> str:
            results = plan_all(kb, ids, **way)
            return json.dumps([s.to_dict() for s in results if isinstance(s, Strategy)])

        same = _compare(ways, trials, 3 * args.trials, "trials", args.repeats)
        same &= _compare(ways, plans, len(ids), "plans", args.repeats)
    return 0 if same else 1


def _compare(
    ways: dict[str, dict[str, Any]],
    run: Callable[[dict[str, Any]], str],
    count: int,
    unit: str,
    repeats: int,
) -> bool:
    """Run every way in turn, ``repeats`` times; print each median rate and its ratio to
    the first way's; whether every run's output was the same."""
    rates: dict[str, list[float]] = {name: [] for name in ways}
    outputs = set()
    for _ in range(repeats):
        for name, way in ways.items():
            start = time.perf_counter()
            outputs.add(run(way))
            rates[name].append(count / (time.perf_counter() - start))
    print(f"{unit} ({count} a run); load after: {os.getloadavg()}")
    first = statistics.median(next(iter(rates.values())))
    for name, values in rates.items():
        median = statistics.median(values)
        runs = ", ".join(f"{r:.1f}" for r in values)
        print(f"  {name:<18} {median:8.1f} {unit}/s  {median / first:5.2f}x  (runs: {runs})")
    print(f"  outputs identical: {len(outputs) == 1}")
    return len(outputs) == 1


if __name__ == "__main__":
    sys.exit(main())
