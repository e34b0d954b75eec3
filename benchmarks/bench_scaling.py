"""Benchmark: how the cost grows with catalogue entries, planning candidates and trials.

Run:  python benchmarks/bench_scaling.py [--svg-dir docs/figures]

Three curves, each with its bound or baseline measured in the same run:

* **entries**: loading a generated catalogue (``bench_catalog.write_catalogue``: the
  bundled one plus generated entries of every kind) of 1k to 20k entries, milliseconds
  per entry, beside libyaml's ``CSafeLoader`` on the same files (the least a loader must
  do: no positions, no models);
* **candidates**: one plan of the bundled ``block_along_wall_w20`` through its template,
  the template's azimuth range widened from one azimuth to all of them (5° apart) at
  three elevations, milliseconds per plan, beside the ray-casting bound: the same rays
  the plan casts, cast again at once, one call per mesh;
* **trials**: ``apo_kb.simulate`` of the bundled ``peg_in_hole_r5``'s chosen pose, 1 to
  300 trials in one process, milliseconds per trial (the plan, done once, not counted),
  beside the same bound for the rays the trials cast.

Rays are counted by wrapping :meth:`apo_kb.sensor_geometry.scene.RayCaster.first` in a
separate pass, so the timed passes run the code as it is.  Each point is the median of
three passes (the trials: one pass of each size, the sizes in turn three times).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from apo_kb.kb import KnowledgeBase, default_catalog, read_catalog
from apo_kb.planning.strategy import plan
from apo_kb.sensing.simulate import simulate
from apo_kb.sensor_geometry.scene import RayCaster

sys.path.insert(0, os.path.dirname(__file__))
from bench_catalog import write_catalogue
from common import loglog_svg, median_seconds

WALL, WALL_TEMPLATE = "block_along_wall_w20", "lrf_block_along_wall_into_hole"
PEG = "peg_in_hole_r5"
Curve = dict[str, list[tuple[float, float]]]


@contextmanager
def recorded_rays() -> Iterator[dict[int, tuple[RayCaster, list[Any], list[Any]]]]:
    """Every ray cast meanwhile, by caster (its origins and directions)."""
    rays: dict[int, tuple[RayCaster, list[Any], list[Any]]] = {}
    original = RayCaster.first

    def first(self: RayCaster, origins: Any, directions: Any) -> Any:
        entry = rays.setdefault(id(self), (self, [], []))
        entry[1].append(np.array(origins))
        entry[2].append(np.array(directions))
        return original(self, origins, directions)

    RayCaster.first = first  # type: ignore[method-assign]
    try:
        yield rays
    finally:
        RayCaster.first = original  # type: ignore[method-assign]


def bound(rays: dict[int, tuple[RayCaster, list[Any], list[Any]]]) -> tuple[int, float]:
    """How many rays, and the seconds to cast them again at once (one call per caster,
    median of three)."""
    count = sum(len(o) for _, origins, _ in rays.values() for o in origins)
    joined = [(c, np.concatenate(o), np.concatenate(d)) for c, o, d in rays.values()]

    def cast() -> None:
        for caster, origins, directions in joined:
            caster.first(origins, directions)

    return count, median_seconds(cast)


def entries_curve(sizes: list[int]) -> Curve:
    curve: Curve = {"load (parse + models)": [], "libyaml CSafeLoader alone": []}
    print("entries  load ms/entry  CSafeLoader ms/entry  ratio")
    for size in sizes:
        with tempfile.TemporaryDirectory() as tmp:
            root = Path(tmp) / "catalog"
            write_catalogue(root, size)
            files = sorted(root.rglob("*.yaml"))
            texts = [p.read_text() for p in files]
            # a first, untimed load: the entry count, and the OS's file cache warm for all
            count = sum(len(t) for t in read_catalog(root).entries.values())
            load = median_seconds(lambda: read_catalog(root)) / count  # noqa: B023 (used at once)
            bare = median_seconds(lambda: [yaml.load(t, Loader=yaml.CSafeLoader) for t in texts])  # noqa: B023
            bare /= count
        curve["load (parse + models)"].append((count, load * 1e3))
        curve["libyaml CSafeLoader alone"].append((count, bare * 1e3))
        print(f"{count:7d}  {load * 1e3:13.3f}  {bare * 1e3:20.3f}  {load / bare:5.2f}x")
    return curve


def _widened(root: Path, half_deg: float) -> KnowledgeBase:
    """The bundled catalogue, copied to ``root``, with the wall template's azimuths
    ``±half_deg`` at three elevations (its YAML edited, then loaded as a user's would be)."""
    shutil.rmtree(root, ignore_errors=True)
    shutil.copytree(default_catalog(), root)
    path = root / "sensing-tasks" / "lrf-templates.yaml"
    text = path.read_text()
    start = text.index(f"id: {WALL_TEMPLATE}")
    old = 'theta_deg: {min: "-30", max: "30"}'
    at = text.index(old, start)
    new = f'theta_deg: {{min: "{-half_deg:g}", max: "{half_deg:g}"}}'
    text = text[:at] + new + text[at + len(old) :]
    old = 'elevation_deg: {min: "45", max: "45"}'
    at = text.index(old, start)
    text = text[:at] + 'elevation_deg: {min: "35", max: "55"}' + text[at + len(old) :]
    path.write_text(text)
    kb = read_catalog(root)
    assert not [d for d in kb.diagnostics if d.severity == "error"], kb.diagnostics
    return kb


def candidates_curve(kb0: KnowledgeBase) -> Curve:
    curve: Curve = {"plan": [], "casting its rays at once": []}
    geometry = plan(kb0, WALL).geometry
    print("candidates  rays  plan ms  bound ms  plan / bound")
    folder = tempfile.TemporaryDirectory()
    for half in (0.0, 5.0, 15.0, 45.0, 90.0, 180.0):
        kb = _widened(Path(folder.name) / "catalog", half)
        s = plan(kb, WALL, geometry=geometry)  # warm
        per_plan = median_seconds(lambda: plan(kb, WALL, geometry=geometry))  # noqa: B023
        with recorded_rays() as rays:
            plan(kb, WALL, geometry=geometry)
        count, cast = bound(rays)
        n = len(s.candidates)
        curve["plan"].append((n, per_plan * 1e3))
        curve["casting its rays at once"].append((n, cast * 1e3))
        print(
            f"{n:10d}  {count:5d}  {per_plan * 1e3:7.2f}  {cast * 1e3:8.3f}  "
            f"{per_plan / cast:8.1f}x"
        )
    folder.cleanup()
    return curve


def trials_curve(kb: KnowledgeBase) -> Curve:
    curve: Curve = {"simulated trial": [], "casting its rays at once": []}
    strategy = plan(kb, PEG)
    sizes = (1, 3, 10, 30, 100, 300)
    simulate(kb, strategy, trials=3, seed=0, candidates=1, jobs=1)  # warm
    times: dict[int, list[float]] = {n: [] for n in sizes}
    for _ in range(3):
        for n in sizes:
            start = time.perf_counter()
            simulate(kb, strategy, trials=n, seed=0, candidates=1, jobs=1)
            times[n].append(time.perf_counter() - start)
    print("trials  rays/trial  ms/trial  bound ms/trial  trial / bound")
    for n in sizes:
        with recorded_rays() as rays:
            simulate(kb, strategy, trials=n, seed=0, candidates=1, jobs=1)
        count, cast = bound(rays)
        per_trial, per_bound = statistics.median(times[n]) / n, cast / n
        curve["simulated trial"].append((n, per_trial * 1e3))
        curve["casting its rays at once"].append((n, per_bound * 1e3))
        print(
            f"{n:6d}  {count / n:10.0f}  {per_trial * 1e3:8.2f}  {per_bound * 1e3:14.3f}  "
            f"{per_trial / per_bound:8.1f}x"
        )
    return curve


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--svg-dir", help="write scaling-entries.svg, -candidates, -trials here")
    parser.add_argument(
        "--entries",
        default="1000,2000,5000,10000,20000",
        help="catalogue sizes, comma-separated (generated entries; the bundled 52 added)",
    )
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    kb = read_catalog(default_catalog())
    figures = {
        "entries": (
            entries_curve([int(v) for v in args.entries.split(",")]),
            "catalogue loading: cost per entry",
            "entries",
            "ms per entry",
        ),
        "candidates": (
            candidates_curve(kb),
            "planning: cost per plan",
            "candidate poses",
            "ms per plan",
        ),
        "trials": (
            trials_curve(kb),
            "simulation: cost per trial",
            "trials in one run",
            "ms per trial",
        ),
    }
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    if args.svg_dir:
        for name, (curve, title, x_label, y_label) in figures.items():
            path = Path(args.svg_dir) / f"scaling-{name}.svg"
            path.write_text(loglog_svg(title, x_label, y_label, curve), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
