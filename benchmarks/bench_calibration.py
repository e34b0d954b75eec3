"""A calibration study that nobody tunes to: predicted success against simulated execution.

From a seed, operations that are not in the catalogue are generated from the bundled ones
(each of the six task models in turn): the whole work cell scaled so that the part's size
(radius or width) lies in 2-25 mm (within the template's parameter range), a clearance of
0.01-0.5 mm (the hole, opening or slot made to fit it, so the catalogue's fit rules
hold), an object position error of 0.02-0.5 mm and a robot error of 0.005-0.1 mm (log-
uniform), the sensor's noise scaled by 0.5-3, and the obstacles (robots away from the
task axis) rotated about the vertical and mirrored.  Each generated operation is checked
with every catalogue rule, planned, and its chosen pose and two runners-up are simulated.

Reported: the share of poses whose prediction lies in the simulated 95 % interval, the
mean signed error (predicted minus observed), a reliability diagram (SVG), the median
Spearman correlation over the candidates of one operation, and the regret of the choice
(observed rate of the best simulated candidate minus the chosen one's).

    python benchmarks/bench_calibration.py --seed 1 --operations 200 --trials 200 \\
        --jobs 2 -o calibration-seed1.json --svg calibration-seed1.svg

A change of the model that moves a few operations' plans (``bench_predictions.py`` lists
them) needs only those run again: ``--only 2,20,26 --update calibration-seed1.json`` runs
them and reports the earlier run's records with theirs in place (a simulated pose's
trials follow from its plan and the seed, so the others are what a whole run would give).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import statistics
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from multiprocessing import Pool
from typing import Any

import numpy as np

from apo_kb.cluster import dask_client, dask_map
from apo_kb.instance import PlanningError
from apo_kb.kb import KnowledgeBase, Located, default_catalog, read_catalog
from apo_kb.models.sensor import DepthCamera, Sensor
from apo_kb.report.svg import unit_axes
from apo_kb.rules import check
from apo_kb.sensing.outcome import paired_worse_p, wilson_interval
from apo_kb.sensing.simulate import simulate

ARCHETYPES = {  # bundled operation -> (its size dimension, what the clearance adjusts)
    "peg_in_hole_r5": ("radius_mm", "peg"),
    "block_into_hole_w20": ("block_width_mm", "block"),
    "block_along_wall_w20": ("block_width_mm", "block"),
    "screwdriver_on_m8_bolt": ("bolt_head_radius_mm", "blade"),
    "gear_mating_m1": ("pitch_radius_mm", "none"),
    "pin_into_groove_s6": ("shaft_radius_mm", "none"),
}
"""The bundled operations the study starts from."""

LOOP_ALPHA = 0.05
"""The loop is worse than one look at a pose when the paired test
(:func:`~apo_kb.sensing.outcome.paired_worse_p`) gives less than this; over all the
study's poses at once, less than this divided by their number (Bonferroni): were the
loop nowhere worse, the chance that any pose is found worse is then at most this."""

_KB: KnowledgeBase | None = None


def base() -> KnowledgeBase:
    """The bundled catalogue, loaded once per process."""
    global _KB
    if _KB is None:
        _KB = read_catalog(default_catalog())
    return _KB


@dataclass(frozen=True)
class Spec:
    """One generated operation."""

    index: int
    archetype: str
    size_mm: float
    clearance_mm: float
    object_sigma_mm: float
    robot_sigma_mm: float
    noise_factor: float
    obstacle_turn_deg: float
    mirrored: bool


def _log_uniform(rng: np.random.Generator, low: float, high: float) -> float:
    return float(math.exp(rng.uniform(math.log(low), math.log(high))))


def spec(seed: int, index: int) -> Spec:
    """The ``index``-th operation of the study with ``seed`` (deterministic)."""
    rng = np.random.default_rng([seed, index])
    archetype = list(ARCHETYPES)[index % len(ARCHETYPES)]
    dimension, _ = ARCHETYPES[archetype]
    kb = base()
    instance = kb.instances[archetype].value
    low, high = 2.0, 25.0
    template = next(
        t.value for t in kb.sensing_tasks.values() if instance.task_model in t.value.task_models
    )
    for p in template.parameters.values():
        if p.dimension == dimension:
            low, high = max(low, p.min), min(high, p.max)
    return Spec(
        index,
        archetype,
        round(_log_uniform(rng, low, high), 3),
        round(_log_uniform(rng, 0.01, 0.5), 4),
        round(_log_uniform(rng, 0.02, 0.5), 4),
        round(_log_uniform(rng, 0.005, 0.1), 4),
        round(float(rng.uniform(0.5, 3.0)), 3),
        round(float(rng.uniform(0.0, 360.0)), 1),
        bool(rng.random() < 0.5),
    )


def _scaled_shape(shape: Any, k: float) -> Any:
    update: dict[str, Any] = {}
    for name in ("radius_mm", "height_mm", "inner_radius_mm", "outer_radius_mm", "module_mm"):
        if hasattr(shape, name):
            update[name] = getattr(shape, name) * k
    for name in ("size_mm", "opening_mm"):
        if hasattr(shape, name):
            update[name] = [v * k for v in getattr(shape, name)]
    if shape.type == "mesh":
        update["scale"] = shape.scale * k
    return shape.model_copy(update=update)


def build(s: Spec, sensor_id: str | None = None) -> tuple[KnowledgeBase, str]:
    """A knowledge base holding the generated operation (under the archetype's id), planned
    with ``sensor_id`` (default: the bundled operation's sensor)."""
    kb0 = base()
    kb = copy.copy(kb0)
    kb.entries = {kind: dict(table) for kind, table in kb0.entries.items()}
    kb.cache = kb0.cache  # the analyses of the (unchanged) configurations
    located = kb0.instances[s.archetype]
    instance = located.value
    dimension, fit = ARCHETYPES[s.archetype]
    k = s.size_mm / instance.dimensions[dimension]
    dims = {n: (v if n == "teeth" else v * k) for n, v in instance.dimensions.items()}
    c = s.clearance_mm
    scene_located = kb0.scenes[instance.scene]
    hole = next((b.object for b in instance.bindings if b.slot in ("hole", "bolt")), None)
    objects = []
    turn = math.radians(s.obstacle_turn_deg)
    for obj in scene_located.value.objects:
        shape = _scaled_shape(obj.shape, k)
        if obj.id == hole and fit == "peg":
            shape = shape.model_copy(update={"inner_radius_mm": dims["radius_mm"] + c})
        elif obj.id == hole and fit == "block":
            opening = dims["block_width_mm"] + 2 * c
            shape = shape.model_copy(update={"opening_mm": [opening, opening]})
        elif obj.id == hole and fit == "blade":
            shape = shape.model_copy(
                update={"opening_mm": [shape.opening_mm[0], dims["blade_thickness_mm"] + 2 * c]}
            )
        x, y, z = (v * k for v in obj.pose.position_mm)
        rx, ry, rz = obj.pose.rotation_deg
        if obj.role == "robot" and math.hypot(x, y) > 1.0:  # an obstacle off the task axis
            x, y = x * math.cos(turn) - y * math.sin(turn), x * math.sin(turn) + y * math.cos(turn)
            rz = (rz + s.obstacle_turn_deg + 180.0) % 360.0 - 180.0
            if s.mirrored:
                y, rx, rz = -y, -rx, -rz
        pose = obj.pose.model_copy(update={"position_mm": [x, y, z], "rotation_deg": [rx, ry, rz]})
        objects.append(obj.model_copy(update={"shape": shape, "pose": pose}))
    scene = scene_located.value.model_copy(update={"objects": objects})
    kb.entries["scene"][instance.scene] = Located(
        scene, scene_located.source, scene_located.pointer
    )
    if fit == "peg":
        dims["hole_radius_mm"] = dims["radius_mm"] + c
    elif fit == "block":
        dims["hole_width_mm"] = dims["block_width_mm"] + 2 * c
    elif fit == "blade":
        dims["slot_width_mm"] = dims["blade_thickness_mm"] + 2 * c
    uncertainty = instance.uncertainty.model_copy(
        update={
            "object_position_sigma_mm": s.object_sigma_mm,
            "robot_position_sigma_mm": s.robot_sigma_mm,
        }
    )
    motion = {n: [v * k for v in p] for n, p in instance.motion.items()}
    sensor_id = sensor_id or instance.sensor_ids()[0]
    generated = instance.model_copy(
        update={
            "dimensions": dims,
            "clearance_mm": c,
            "uncertainty": uncertainty,
            "motion": motion,
            "sensor": sensor_id,
            "sensors": [],
        }
    )
    kb.entries["task-instance"][s.archetype] = Located(generated, located.source, located.pointer)
    sensor_located = kb0.sensors[sensor_id]
    kb.entries["sensor"][sensor_id] = Located(
        noisier(sensor_located.value, s.noise_factor),
        sensor_located.source,
        sensor_located.pointer,
    )
    return kb, s.archetype


def noisier(sensor: Sensor, factor: float) -> Sensor:
    """``sensor`` with its measurement noise scaled by ``factor`` (a laser's range and
    lateral deviations, a depth camera's ``a`` and ``b``)."""
    if isinstance(sensor, DepthCamera):
        noise = sensor.depth_noise
        scaled = noise.model_copy(
            update={"a_mm": noise.a_mm * factor, "b_per_mm": noise.b_per_mm * factor}
        )
        return sensor.model_copy(update={"depth_noise": scaled})
    laser = sensor.noise.model_copy(
        update={
            "sigma_range_mm": sensor.noise.sigma_range_mm * factor,
            "sigma_lateral_mm": sensor.noise.sigma_lateral_mm * factor,
        }
    )
    return sensor.model_copy(update={"noise": laser})


def run_one(job: tuple[Spec, int, int, str | None]) -> dict[str, Any]:
    """Check, plan and simulate one generated operation; an exception is recorded (as
    ``crashed``, with its text), never lost."""
    try:
        return _run_one(*job)
    except Exception as error:  # a crash on a generated part is a finding: report it
        return {"spec": asdict(job[0]), "problems": [], "candidates": [], "crashed": repr(error)}


def _run_one(s: Spec, trials: int, seed: int, sensor: str | None = None) -> dict[str, Any]:
    kb, operation = build(s, sensor)
    problems = [str(d) for d in check(kb) if d.severity == "error"]
    record: dict[str, Any] = {"spec": asdict(s), "problems": problems, "candidates": []}
    if problems:
        return record
    try:
        sim = simulate(kb, operation, trials=trials, seed=seed, candidates=3)
    except PlanningError as error:
        record["error"] = str(error)
        return record
    for outcome in sim.outcomes:
        record["candidates"].append(
            {
                "theta_deg": outcome.theta_deg,
                "predicted": outcome.predicted,
                "trials": outcome.trials,
                "single_shot": outcome.single_shot,
                "loop": outcome.loop,
                "loop_lost": outcome.loop_lost,
                "loop_won": outcome.loop_won,
            }
        )
    return record


def spearman(x: list[float], y: list[float]) -> float | None:
    """Spearman's rank correlation (average ranks for ties); None with fewer than 3 points or
    a constant side.

    Example:
        >>> spearman([0.1, 0.5, 0.9], [0.2, 0.4, 0.3])
        0.5
    """
    if len(x) < 3:
        return None

    def ranks(v: list[float]) -> list[float]:
        order = sorted(range(len(v)), key=lambda i: v[i])
        r = [0.0] * len(v)
        i = 0
        while i < len(order):
            j = i
            while j + 1 < len(order) and v[order[j + 1]] == v[order[i]]:
                j += 1
            for m in range(i, j + 1):
                r[order[m]] = (i + j) / 2
            i = j + 1
        return r

    rx, ry = ranks(x), ranks(y)
    if len(set(rx)) == 1 or len(set(ry)) == 1:
        return None
    return float(np.corrcoef(rx, ry)[0, 1])


def summary(records: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """The study's figures from its records."""
    records = list(records)
    poses, inside, errors, correlations, regrets, loops = [], 0, [], [], [], []
    paired = []  # each pose's one-sided exact McNemar p that the loop is worse
    for r in records:
        cands = r["candidates"]
        observed = [c["single_shot"] / c["trials"] for c in cands]
        for c, rate in zip(cands, observed, strict=True):
            low, high = wilson_interval(c["single_shot"], c["trials"])
            poses.append((c["predicted"], rate))
            inside += low <= c["predicted"] <= high
            errors.append(c["predicted"] - rate)
            loops.append(wilson_interval(c["loop"], c["trials"])[1] >= rate)
            if "loop_lost" in c:  # studies recorded before 2026-12-18 lack the pairs
                paired.append(paired_worse_p(c["loop_lost"], c["loop_won"]))
        if cands:
            regrets.append(max(observed) - observed[0])
            rho = spearman([c["predicted"] for c in cands], observed)
            if rho is not None:
                correlations.append(rho)
    planned = [r for r in records if r["candidates"]]
    return {
        "operations": len(records),
        "planned": len(planned),
        "invalid": sum(1 for r in records if r["problems"]),
        "crashed": sum(1 for r in records if "crashed" in r),
        "not_plannable": sum(
            1 for r in records if not r["problems"] and not r["candidates"] and "crashed" not in r
        ),
        "poses": len(poses),
        "inside_share": inside / max(len(poses), 1),
        "mean_signed_error": statistics.fmean(errors) if errors else None,
        "mean_absolute_error": statistics.fmean(abs(e) for e in errors) if errors else None,
        "median_spearman": statistics.median(correlations) if correlations else None,
        "spearman_operations": len(correlations),
        "mean_regret": statistics.fmean(regrets) if regrets else None,
        "loop_not_below_single_share": sum(loops) / max(len(loops), 1),
        "loop_worse_poses": sum(p < LOOP_ALPHA for p in paired) if paired else None,
        "loop_worse_poses_family": (
            sum(p < LOOP_ALPHA / len(paired) for p in paired) if paired else None
        ),
        "reliability": reliability(poses),
        "by_archetype": by_archetype(records),
    }


def by_archetype(records: Iterable[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per bundled operation the study started from: its poses, the share inside the 95 %
    interval, the mean signed error, and how many generated operations could not be planned."""
    out: dict[str, dict[str, Any]] = {}
    for r in records:
        row = out.setdefault(
            r["spec"]["archetype"], {"poses": 0, "inside": 0, "errors": [], "not_plannable": 0}
        )
        if not r["candidates"]:
            row["not_plannable"] += 1
        for c in r["candidates"]:
            low, high = wilson_interval(c["single_shot"], c["trials"])
            row["poses"] += 1
            row["inside"] += low <= c["predicted"] <= high
            row["errors"].append(c["predicted"] - c["single_shot"] / c["trials"])
    return {
        name: {
            "poses": row["poses"],
            "inside_share": row["inside"] / max(row["poses"], 1),
            "mean_signed_error": statistics.fmean(row["errors"]) if row["errors"] else None,
            "not_plannable": row["not_plannable"],
        }
        for name, row in sorted(out.items())
    }


def reliability(poses: list[tuple[float, float]], bins: int = 10) -> list[dict[str, Any]]:
    """Predicted bins (width 1 / bins) with the mean predicted and mean observed in each."""
    out = []
    for b in range(bins):
        inside = [
            (p, o)
            for p, o in poses
            if b / bins <= p < (b + 1) / bins or (b == bins - 1 and p == 1.0)
        ]
        if inside:
            out.append(
                {
                    "bin": [b / bins, (b + 1) / bins],
                    "count": len(inside),
                    "predicted": statistics.fmean(p for p, _ in inside),
                    "observed": statistics.fmean(o for _, o in inside),
                }
            )
    return out


def reliability_svg(table: list[dict[str, Any]], title: str, size: int = 360) -> str:
    """The reliability diagram: mean observed against mean predicted per bin (area ~ count)."""
    names = (f"reliability diagram: {title}", title)
    parts, x, y = unit_axes(size, 44, names, "predicted success", "observed (single shot)")
    most = max((row["count"] for row in table), default=1)
    points = " ".join(f"{x(r['predicted']):.1f},{y(r['observed']):.1f}" for r in table)
    if points:
        parts.append(f'<polyline points="{points}" fill="none" stroke="#1f77b4"/>')
    for r in table:
        radius = 2.5 + 7.5 * math.sqrt(r["count"] / most)
        parts.append(
            f'<circle cx="{x(r["predicted"]):.1f}" cy="{y(r["observed"]):.1f}" r="{radius:.1f}" '
            f'fill="#1f77b4" fill-opacity="0.6"><title>{r["count"]} poses</title></circle>'
        )
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def oracle(
    records: list[dict[str, Any]], truth: str, draws: int = 200, seed: int = 0
) -> dict[str, Any]:
    """What a perfectly calibrated model would score on the study's own design: each
    candidate's true rate taken as its prediction (``truth="predicted"``) or as its observed
    rate (``"observed"``, which adds the simulation's scatter to the spread of the true
    rates, so it flatters the Spearman), the model predicting exactly that rate, the
    observed rates drawn again as binomials of the same trials, and :func:`summary` applied.
    Gives the median over ``draws`` of the share inside and the median Spearman, with the
    5-95 % range of the latter and the share of draws whose Spearman reaches 0.8.  The loop
    is drawn as one exactly as good as one look (a binomial at the same rate, drawn apart
    from the single shot's: the real two share their first scan, so this is the harder
    case), and the median of its share not below one look is given: what the loop's goal
    can be measured to be when the loop equals the single shot.

    Example:
        >>> far = [{"candidates": [{"predicted": p, "single_shot": 0, "trials": 200,
        ...         "loop": 0} for p in (0.1, 0.5, 0.9)], "problems": [],
        ...         "spec": {"archetype": "a"}}]
        >>> oracle(far, "predicted", draws=20)["median_spearman"]
        1.0
    """
    rng = np.random.default_rng(seed)
    spearmans, inside, loops = [], [], []
    for _ in range(draws):
        drawn = copy.deepcopy(records)
        for r in drawn:
            for c in r["candidates"]:
                rate = c["predicted"] if truth == "predicted" else c["single_shot"] / c["trials"]
                rate = min(max(float(rate), 0.0), 1.0)
                c["predicted"] = rate
                c["single_shot"] = int(rng.binomial(c["trials"], rate))
                c["loop"] = int(rng.binomial(c["trials"], rate))
        s = summary(drawn)
        inside.append(s["inside_share"])
        loops.append(s["loop_not_below_single_share"])
        if s["median_spearman"] is not None:
            spearmans.append(s["median_spearman"])
    return {
        "truth": truth,
        "draws": draws,
        "inside_share": statistics.median(inside),
        "median_spearman": statistics.median(spearmans) if spearmans else None,
        "median_spearman_5_95": (
            [float(np.percentile(spearmans, 5)), float(np.percentile(spearmans, 95))]
            if spearmans
            else None
        ),
        "spearman_reaching_0_8": (
            sum(s >= 0.8 for s in spearmans) / len(spearmans) if spearmans else None
        ),
        "loop_not_below_single_share": statistics.median(loops),
    }


@contextmanager
def _operations_map(args: argparse.Namespace) -> Iterator[Callable[..., Iterator[Any]]]:
    """A map over the operations: on a Dask cluster with ``--dask``, otherwise in a pool of
    ``--jobs`` processes; results in the operations' order either way."""
    if args.dask:
        with dask_client(args.dask, args.jobs) as client:
            yield lambda work, items: dask_map(work, items, client)
        return
    with Pool(args.jobs) as pool:
        yield pool.imap


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--operations", type=int, default=200)
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="share the operations among the workers of this Dask scheduler ('local': a "
        "local cluster of --jobs workers) instead of --jobs processes; the same records",
    )
    parser.add_argument("-o", "--out", help="write the records and the summary as JSON")
    parser.add_argument("--svg", help="write the reliability diagram")
    parser.add_argument(
        "--sensor",
        metavar="ID",
        help="plan and simulate every operation with this sensor (default: each bundled "
        "operation's own, the laser)",
    )
    parser.add_argument(
        "--oracle",
        metavar="STUDY_JSON",
        help="instead of a study: what a perfectly calibrated model would score on the design "
        "of the study written to STUDY_JSON (see oracle())",
    )
    parser.add_argument(
        "--only",
        metavar="I,J,...",
        help="run only these operations (indices below --operations), for instance those "
        "that bench_predictions.py says a change moves",
    )
    parser.add_argument(
        "--update",
        metavar="STUDY_JSON",
        help="an earlier run's -o output, of the same --seed, --operations, --trials and "
        "--sensor: report its records with those of the operations run now in their place",
    )
    args = parser.parse_args(argv)
    try:
        indices = _indices(args.only, args.operations)
        earlier = _earlier(args) if args.update else None
    except ValueError as error:
        print(f"bench_calibration.py: error: {error}", file=sys.stderr)
        return 2
    if args.oracle:
        with open(args.oracle, encoding="utf-8") as stream:
            study = json.load(stream)["records"]
        for truth in ("predicted", "observed"):
            print(json.dumps(oracle(study, truth, seed=args.seed)))
        return 0
    jobs = [(spec(args.seed, i), args.trials, args.seed, args.sensor) for i in indices]
    start = time.perf_counter()
    with _operations_map(args) as mapped:
        records = []
        for done, record in enumerate(mapped(run_one, jobs), 1):
            records.append(record)
            if done % 10 == 0:
                print(
                    f"{done}/{len(jobs)} operations, {time.perf_counter() - start:.0f} s",
                    file=sys.stderr,
                )
    if earlier is not None:
        fresh = {record["spec"]["index"]: record for record in records}
        records = [fresh.get(r["spec"]["index"], r) for r in earlier]
    figures = summary(records)
    figures["seconds"] = round(time.perf_counter() - start, 1)
    figures["seed"], figures["trials"], figures["sensor"] = args.seed, args.trials, args.sensor
    figures["command"] = " ".join(
        ["python benchmarks/bench_calibration.py", *(argv or sys.argv[1:])]
    )
    printable = {k: v for k, v in figures.items() if k not in ("reliability", "by_archetype")}
    print(json.dumps(printable, indent=1))
    for row in figures["reliability"]:
        print(
            f"  predicted {row['bin'][0]:.1f}-{row['bin'][1]:.1f}: {row['count']:4d} poses, "
            f"mean predicted {row['predicted']:.3f}, observed {row['observed']:.3f}"
        )
    for name, row in figures["by_archetype"].items():
        bias = row["mean_signed_error"]
        print(
            f"  {name:<24} {row['poses']:4d} poses, inside {row['inside_share']:.2f}, "
            f"bias {'-' if bias is None else f'{bias:+.3f}'}, not plannable {row['not_plannable']}"
        )
    if args.out:
        with open(args.out, "w", encoding="utf-8") as stream:
            json.dump({"summary": figures, "records": records}, stream, indent=1)
    if args.svg:
        with open(args.svg, "w", encoding="utf-8") as stream:
            stream.write(reliability_svg(figures["reliability"], f"seed {args.seed}"))
    return 0


def _indices(only: str | None, operations: int) -> list[int]:
    """The operations to run: ``only``'s comma-separated indices, or all ``operations``.

    Raises:
        ValueError: an index that is not a whole number below ``operations``.
    """
    if only is None:
        return list(range(operations))
    try:
        chosen = sorted({int(item) for item in only.split(",") if item.strip()})
    except ValueError:
        raise ValueError(f"--only takes comma-separated operation indices, not {only!r}") from None
    outside = [i for i in chosen if not 0 <= i < operations]
    if outside:
        raise ValueError(f"--only: operations {outside} are not among the {operations} run")
    return chosen


def _earlier(args: argparse.Namespace) -> list[dict[str, Any]]:
    """The records of the run in ``args.update``, checked to be of the same study: its
    operations those of ``--seed`` and ``--operations``, its poses simulated with
    ``--trials``, and, where the run says so, the same ``--sensor``.

    Raises:
        ValueError: the file cannot be read, or is another study's.
    """
    try:
        with open(args.update, encoding="utf-8") as stream:
            study = json.load(stream)
        records, figures = study["records"], study.get("summary", {})
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise ValueError(f"--update: cannot read a study from {args.update}: {error}") from None
    if len(records) != args.operations:
        raise ValueError(
            f"--update: {args.update} has {len(records)} operations, not --operations "
            f"{args.operations}"
        )
    for i, record in enumerate(records):
        if record.get("spec") != asdict(spec(args.seed, i)):
            raise ValueError(
                f"--update: operation {i} of {args.update} is not that of --seed {args.seed}"
            )
        trials = {c.get("trials") for c in record.get("candidates", [])}
        if trials - {args.trials}:
            raise ValueError(
                f"--update: operation {i} of {args.update} was simulated with "
                f"{sorted(trials)} trials, not --trials {args.trials}"
            )
    if "sensor" in figures and figures["sensor"] != args.sensor:
        raise ValueError(
            f"--update: {args.update} was run with --sensor {figures['sensor']}, not {args.sensor}"
        )
    return list(records)


if __name__ == "__main__":
    sys.exit(main())
