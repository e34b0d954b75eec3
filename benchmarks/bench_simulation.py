"""Benchmark: simulated-execution trials per second on the peg-in-hole example.

Run:  python benchmarks/bench_simulation.py [--trials N] [--fallback-trials M] [--repeats R]

The chosen pose of ``peg_in_hole_r5``, N trials (default 200) of the single-shot and the loop
procedures on the same truths, in one run:

* through Embree, called directly (``RayCaster``), a whole scan per call;
* M trials (default 1: it is slow) through trimesh's own ray engine;
* through Embree cast one laser line per call (``RAY_BATCH``);
* through Embree by way of trimesh's wrapper (``intersects_location``, which works out
  every hit's location in Python), the way rays were cast before ``RayCaster``.

The four runs alternate, R times (default 3); each rate is the median of its R repeats,
and the ratios are of the first median against the others.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np
from numpy.typing import NDArray

from apo_kb.kb import default_catalog, read_catalog
from apo_kb.sensing.lrf import RAYS_PER_LINE
from apo_kb.sensing.simulate import simulate
from apo_kb.sensor_geometry import scene as geometry


def _through_trimesh_wrapper(
    caster: geometry.RayCaster, origins: NDArray[np.float64], directions: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """The baseline: Embree through trimesh's wrapper (the mesh's own ``ray``, which trimesh
    builds once with Embree when embreex is installed), distances from the hit locations."""
    wrapper = caster.mesh.ray
    distances = np.full(len(origins), np.inf)
    faces = np.full(len(origins), -1, dtype=np.intp)
    locations, rays, tris = wrapper.intersects_location(origins, directions, multiple_hits=False)
    if len(rays):
        distances[rays] = np.linalg.norm(locations - origins[rays], axis=1)
        faces[rays] = tris
    return distances, faces


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--fallback-trials", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    kb = read_catalog(default_catalog())
    simulate(kb, "peg_in_hole_r5", trials=1, seed=0, candidates=1)  # warm caches
    cast = geometry.RayCaster._cast
    runs = (
        ("embree", "embree", args.trials, None, cast),
        ("trimesh", "trimesh", args.fallback_trials, geometry.RAY_BATCH["trimesh"], cast),
        ("embree, one line per call", "embree", args.trials, RAYS_PER_LINE, cast),
        ("embree via trimesh wrapper", "embree", args.trials, None, _through_trimesh_wrapper),
    )
    samples: dict[str, list[float]] = {label: [] for label, *_ in runs}
    # the runs alternate, each repeated, and each rate is the median of its repeats: a
    # burst of load on this noisy machine then spoils one repeat of each, not one run
    for repeat in range(args.repeats):
        for label, engine, trials, batch, method in runs:
            saved = geometry.RAY_BATCH[engine]
            geometry.RAY_BATCH[engine] = batch
            geometry.RayCaster._cast = method  # type: ignore[method-assign,assignment]
            try:
                start = time.perf_counter()
                result = simulate(
                    kb, "peg_in_hole_r5", trials=trials, seed=0, candidates=1, engine=engine
                )
                elapsed = time.perf_counter() - start
            finally:
                geometry.RAY_BATCH[engine] = saved
                geometry.RayCaster._cast = cast  # type: ignore[method-assign]
            o = result.outcomes[0]
            samples[label].append(trials / elapsed)
            print(
                f"{repeat + 1}/{args.repeats} {label:<26}: {trials} trials in {elapsed:7.2f} s "
                f"= {trials / elapsed:8.2f} trials/s ({o.observations / max(o.trials, 1):.2f} "
                f"observations per loop trial, single shot {o.single_shot}/{o.trials})"
            )
    rates = {label: statistics.median(values) for label, values in samples.items()}
    for label, rate in rates.items():
        print(f"median {label:<26}: {rate:8.2f} trials/s")
    embree, per_line = rates["embree"], rates["embree, one line per call"]
    print(f"ratio embree / trimesh engine:           {embree / rates['trimesh']:8.1f}x")
    print(f"ratio embree / embree one line per call: {embree / per_line:8.2f}x")
    wrapper = rates["embree via trimesh wrapper"]
    print(f"ratio embree / embree via trimesh wrapper: {embree / wrapper:6.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
