"""Benchmark: simulated trials and plans per second in one process and shared among
worker processes.

Run:  python benchmarks/bench_parallel.py [--trials N] [--plans P] [--jobs J] [--repeats R]

Simulation: the chosen pose and two runners-up of ``peg_in_hole_r5``, N trials each
(default 120).  Planning: the six bundled task instances, each planned P / 6 times
(default P = 120), through ``apo_kb.plan_all``.  Each once with one process and once
with J worker processes (default 2), alternately, R times (default 3); each rate is the
median of its R repeats and the speed-up is the ratio of the medians of the same run.
Every run's output must be the same byte for byte, or the benchmark fails.  The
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

from apo_kb.api import plan_all
from apo_kb.kb import default_catalog, read_catalog
from apo_kb.planning.strategy import Strategy, plan
from apo_kb.sensing.simulate import simulate


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=120)
    p.add_argument("--plans", type=int, default=120)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args(argv)
    kb = read_catalog(default_catalog())
    strategy = plan(kb, "peg_in_hole_r5")
    print(f"cores usable: {len(os.sched_getaffinity(0))}; load before: {os.getloadavg()}")
    rates: dict[int, list[float]] = {1: [], args.jobs: []}
    reports = set()
    for _ in range(args.repeats):
        for jobs in (1, args.jobs):
            start = time.perf_counter()
            sim = simulate(kb, strategy, trials=args.trials, seed=0, candidates=3, jobs=jobs)
            elapsed = time.perf_counter() - start
            rates[jobs].append(3 * args.trials / elapsed)
            reports.add(json.dumps(sim.to_dict()))
    print(f"load after: {os.getloadavg()}")
    one, many = statistics.median(rates[1]), statistics.median(rates[args.jobs])
    print(f"1 process:   {one:7.1f} trials/s  (runs: {', '.join(f'{r:.1f}' for r in rates[1])})")
    print(
        f"{args.jobs} processes: {many:7.1f} trials/s  "
        f"(runs: {', '.join(f'{r:.1f}' for r in rates[args.jobs])})"
    )
    print(f"speed-up: {many / one:.2f}x; reports identical: {len(reports) == 1}")

    ids = sorted(kb.instances) * max(args.plans // len(kb.instances), 1)
    plan_rates: dict[int, list[float]] = {1: [], args.jobs: []}
    outputs = set()
    for _ in range(args.repeats):
        for jobs in (1, args.jobs):
            start = time.perf_counter()
            results = plan_all(kb, ids, jobs=jobs)
            plan_rates[jobs].append(len(ids) / (time.perf_counter() - start))
            outputs.add(json.dumps([s.to_dict() for s in results if isinstance(s, Strategy)]))
    print(f"load after planning: {os.getloadavg()}")
    one, many = statistics.median(plan_rates[1]), statistics.median(plan_rates[args.jobs])
    print(f"planning, 1 process:   {one:7.1f} plans/s ({len(ids)} plans)")
    print(f"planning, {args.jobs} processes: {many:7.1f} plans/s")
    print(f"speed-up: {many / one:.2f}x; outputs identical: {len(outputs) == 1}")
    return 0 if len(reports) == 1 and len(outputs) == 1 else 1


if __name__ == "__main__":
    sys.exit(main())
