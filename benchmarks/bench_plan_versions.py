"""The cost of a template plan, or of a simulated trial, in two checkouts of apo_kb,
measured alternately.

Each checkout plans every bundled operation of its own catalogue (scene geometry built
once, one warm-up pass), five passes; the median per plan is printed.  With ``--trials``,
it simulates the bundled peg's chosen pose instead, 60 trials after a warm-up of 5 (its
plan included, as ``simulate`` makes it), and prints trials per second.  Run the two
checkouts alternately several times, because the machines here are noisy:

    git worktree add /tmp/base 25696b9
    for i in 1 2 3; do
      python benchmarks/bench_plan_versions.py /tmp/base
      python benchmarks/bench_plan_versions.py .
    done
    python benchmarks/bench_plan_versions.py --trials /tmp/base    # and so on
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path


def main() -> None:
    args = sys.argv[1:]
    trials = "--trials" in args
    root = Path(next(a for a in args if a != "--trials")).resolve()
    sys.path.insert(0, str(root))  # the checkout's own apo_kb, not the installed one
    import importlib

    from apo_kb import kb as catalogue
    from apo_kb.planning.strategy import plan
    from apo_kb.sensing import simulate as simulation

    # the scene geometry moved from planning/ to sensor_geometry/ on 2026-12-16
    try:
        scene = importlib.import_module("apo_kb.sensor_geometry.scene")
    except ImportError:
        scene = importlib.import_module("apo_kb.planning.geometry")
    scene_geometry = scene.scene_geometry

    # read_catalog since the public API took the name load_catalog
    read = getattr(catalogue, "read_catalog", None) or catalogue.load_catalog
    kb = read(root / "catalog")
    if trials:
        simulation.simulate(kb, "peg_in_hole_r5", trials=5, seed=0, candidates=1)
        start = time.perf_counter()
        simulation.simulate(kb, "peg_in_hole_r5", trials=60, seed=0, candidates=1)
        print(f"{root}: {60 / (time.perf_counter() - start):.1f} trials/s")
        return
    operations = sorted(kb.instances)
    geometry = {op: scene_geometry(kb, kb.instances[op].value.scene) for op in operations}
    for op in operations:
        plan(kb, op, geometry=geometry[op])
    passes = []
    for _ in range(5):
        start = time.perf_counter()
        for op in operations:
            plan(kb, op, geometry=geometry[op])
        passes.append((time.perf_counter() - start) / len(operations))
    print(f"{root}: {statistics.median(passes) * 1e3:.2f} ms per template plan")


if __name__ == "__main__":
    main()
