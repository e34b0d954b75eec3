"""Benchmark: planning through templates against from scratch, plans per second, rays per second.

Run:  python benchmarks/bench_planning.py [--operations N]

1. The bundled operations planned through their sensing task models and from scratch, in
   the same run (the paper's claim: templates make planning efficient): the ratio.
2. A generated sequence of N operations (default 1,000): the bundled instances in turn, each
   with its dimensions jittered within the templates' ranges; scene geometry is built once
   per scene, as a planner serving a work cell would.
3. Rays per second through Embree (embreex) and through trimesh's own ray engine, on the
   same rays against the same scene.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from apo_kb.kb import default_catalog, read_catalog
from apo_kb.planning.strategy import plan
from apo_kb.sensor_geometry.scene import SceneGeometry, scene_geometry


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--operations", type=int, default=1000)
    args = parser.parse_args()
    kb = read_catalog(default_catalog())
    ids = sorted(kb.instances)
    geometry = {s: scene_geometry(kb, s) for s in kb.scenes}

    def run(scratch: bool) -> float:
        times = []
        for _ in range(5):
            start = time.perf_counter()
            for i in ids:
                plan(kb, i, scratch=scratch, geometry=geometry[kb.instances[i].value.scene])
            times.append(time.perf_counter() - start)
        return statistics.median(times) / len(ids)

    run(False)  # warm the geometry caches
    template, scratch = run(False), run(True)
    print(f"operations: {len(ids)} bundled (median of 5 passes)")
    print(f"through templates: {template * 1000:8.1f} ms per plan")
    print(f"from scratch:      {scratch * 1000:8.1f} ms per plan")
    print(f"ratio scratch / template: {scratch / template:5.1f}x")

    rng = np.random.default_rng(0)
    start = time.perf_counter()
    feasible = 0
    for k in range(args.operations):
        instance_id = ids[k % len(ids)]
        located = kb.instances[instance_id]
        original = located.value
        dims = {
            name: value * float(rng.uniform(0.9, 1.1))
            for name, value in original.dimensions.items()
        }
        kb.entries["task-instance"][instance_id] = type(located)(
            original.model_copy(update={"dimensions": dims}), located.source, located.pointer
        )
        s = plan(kb, instance_id, geometry=geometry[original.scene])
        feasible += s.chosen is not None
        kb.entries["task-instance"][instance_id] = located
    elapsed = time.perf_counter() - start
    print(
        f"sequence of {args.operations} operations: {elapsed:6.2f} s "
        f"({args.operations / elapsed:,.0f} plans/s; {feasible} with a feasible pose)"
    )

    scene = SceneGeometry(kb.scenes["peg_cell"].value)
    origins = np.tile([-200.0, -150.0, 200.0], (20000, 1))
    targets = rng.uniform([-40, -40, -10], [40, 40, 50], size=(20000, 3))
    directions = (targets - origins) / np.linalg.norm(targets - origins, axis=1)[:, None]
    for engine in ("embree", "trimesh"):
        try:
            g = SceneGeometry(scene.scene, engine=engine)
            g.first_hits(origins[:10], directions[:10])
        except ImportError:
            print(f"rays per second, {engine}: not installed")
            continue
        start = time.perf_counter()
        g.first_hits(origins, directions)
        rate = len(origins) / (time.perf_counter() - start)
        print(f"rays per second, {engine:<8}: {rate:12,.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
