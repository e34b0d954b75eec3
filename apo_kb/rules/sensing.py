"""Rules on the sensing knowledge: primitives, task models and sensing task models."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np

from apo_kb.diagnostics import Diagnostic
from apo_kb.facts import group_names, task_need
from apo_kb.kb import KnowledgeBase, Located
from apo_kb.limits import LIMITS
from apo_kb.models.primitive import SensingPrimitive
from apo_kb.models.sensing_task import Parameter, SensingTaskModel
from apo_kb.rules.registry import rule
from apo_kb.sensor_geometry.features import FeatureGeometryError, measured, measures_all
from apo_kb.serving import what_is_missing
from apo_kb.transitions.groups import group_key
from apo_kb.transitions.vision import VisionNeed

GRID = 5
"""Values per parameter at which a template's feasible set is checked (min to max)."""


@rule("primitives-observable", "sensing/unobservable")
def primitives_observable(kb: KnowledgeBase) -> list[Diagnostic]:
    """Each sensing primitive's sensors can observe the primitive's feature kind."""
    found = []
    for located in kb.primitives.values():
        primitive = located.value
        for index, sensor_id in enumerate(primitive.sensors):
            sensor = kb.sensors.get(sensor_id)
            if sensor is not None and primitive.feature not in sensor.value.observes:
                found.append(
                    located.diagnostic(
                        "sensing/unobservable",
                        f"sensor {sensor_id!r} does not observe {primitive.feature!r} "
                        f"(it observes {', '.join(sensor.value.observes)})",
                        f"/sensors/{index}",
                    )
                )
    return found


def _not_carried_out(
    kb: KnowledgeBase, template: SensingTaskModel, primitive: SensingPrimitive
) -> str:
    """The sensor (or type) of ``template`` that does not carry out ``primitive`` ("" if
    every one does): a type the primitive is not for, or a sensor of the catalogue that the
    template is for and the primitive does not serve."""
    if template.sensor_type is not None and template.sensor_type not in primitive.sensor_types:
        return f"sensor type {template.sensor_type!r} (it is for {_served_text(primitive)})"
    for sensor in kb.sensors.values():
        if template.serves(sensor.value) and not primitive.serves(sensor.value):
            return f"sensor {sensor.value.id!r} (it is for {_served_text(primitive)})"
    return ""


def _served_text(primitive: SensingPrimitive) -> str:
    types = [f"type {t!r}" for t in primitive.sensor_types]
    named = [f"sensor {s!r}" for s in primitive.sensors]
    return ", ".join(types + named)


@rule("sensors-served", "sensing/unserved-sensor")
def sensors_served(kb: KnowledgeBase) -> list[Diagnostic]:
    """Each sensor has a primitive for every feature kind it observes (a warning: without
    them, no plan can use it), said with what is missing."""
    found = []
    for located in kb.sensors.values():
        problem = what_is_missing(kb, located.value)
        if problem:
            diagnostic = located.diagnostic("sensing/unserved-sensor", problem, "/type")
            found.append(replace(diagnostic, severity="warning"))
    return found


@rule("task-transitions-derived", "sensing/sextuplet-mismatch")
def task_transitions_derived(kb: KnowledgeBase) -> list[Diagnostic]:
    """Each task model's declared sextuplet change is what the engine derives from its
    initial and final contact configurations."""
    found = []
    for task_id, located in kb.task_models.items():
        need = task_need(kb, task_id)
        declared = located.value.transition.sextuplet_change
        if need is None:
            continue
        derived = [list(need.initial.sextuplet), list(need.final.sextuplet)]
        if derived != declared:
            found.append(
                located.diagnostic(
                    "sensing/sextuplet-mismatch",
                    f"the configurations give {derived[0]} -> {derived[1]}, "
                    f"declared {declared[0]} -> {declared[1]}",
                    "/transition/sextuplet_change",
                )
            )
    return found


@rule(
    "templates-match-tasks",
    "sensing/sextuplet-mismatch",
    "sensing/observe-mismatch",
    "sensing/group-mismatch",
    "sensing/unknown-slot",
)
def templates_match_tasks(kb: KnowledgeBase) -> list[Diagnostic]:
    """Each sensing task model agrees with each of its task models: the same sextuplet change,
    the DOFs to observe that the vision rule gives, the derived group, and features on the
    task model's slots."""
    found: list[Diagnostic] = []
    names = group_names(kb)
    for located in kb.sensing_tasks.values():
        template = located.value
        for task_id in template.task_models:
            task = kb.task_models.get(task_id)
            if task is None:
                continue
            declared = task.value.transition.sextuplet_change
            if declared != template.sextuplet_change:
                found.append(
                    located.diagnostic(
                        "sensing/sextuplet-mismatch",
                        f"task model {task_id!r} declares {declared}, "
                        f"the template {template.sextuplet_change}",
                        "/sextuplet_change",
                    )
                )
            slots = {s.name for s in task.value.slots}
            for f_index, feature in enumerate(template.features):
                if feature.on not in slots:
                    found.append(
                        located.diagnostic(
                            "sensing/unknown-slot",
                            f"feature {feature.id!r} is on {feature.on!r}, not a slot of "
                            f"{task_id!r} ({', '.join(sorted(slots))})",
                            f"/features/{f_index}/on",
                        )
                    )
            need = task_need(kb, task_id)
            if need is None:
                continue
            found.extend(_observe_mismatch(located, need))
            derived_group = names.name(group_key(need))
            resolvable = template.group in names.letters.values() or "t" in template.group
            if resolvable and derived_group != template.group:
                found.append(
                    located.diagnostic(
                        "sensing/group-mismatch",
                        f"task model {task_id!r} is in group {derived_group!r}, "
                        f"not {template.group!r}",
                        "/group",
                    )
                )
    return found


def _observe_mismatch(located: Located[SensingTaskModel], need: VisionNeed) -> list[Diagnostic]:
    template = located.value
    declared = np.array(template.observe.translation, dtype=np.float64).reshape(-1, 3)
    derived = need.observe_translation
    same_dim = (
        np.linalg.matrix_rank(declared) == len(derived) if len(declared) else not len(derived)
    )
    same = same_dim and (
        len(derived) == 0
        or np.linalg.matrix_rank(np.concatenate([declared, derived])) == len(derived)
    )
    problems = []
    if not same:
        basis = [[round(float(x), 6) + 0.0 for x in row] for row in derived]
        problems.append(
            located.diagnostic(
                "sensing/observe-mismatch",
                f"the vision rule asks to observe the translations spanned by {basis}, "
                f"the template declares {template.observe.translation}",
                "/observe/translation",
            )
        )
    if template.observe.rotation != need.observe_rotation:
        problems.append(
            located.diagnostic(
                "sensing/observe-mismatch",
                f"the vision rule {'does' if need.observe_rotation else 'does not'} ask to observe "
                "the rotation",
                "/observe/rotation",
            )
        )
    return problems


@rule(
    "features-measure-observed", "sensing/rank", "sensing/feature-geometry", "sensing/unobservable"
)
def features_measure_observed(kb: KnowledgeBase) -> list[Diagnostic]:
    """The directions a sensing task model's features measure, through their primitives, span
    its DOFs to observe (a rank condition), some feature fixes the rotation when it is
    observed, and the template's sensor carries out every primitive."""
    found = []
    for located in kb.sensing_tasks.values():
        template = located.value
        parts = []
        for index, feature in enumerate(template.features):
            primitive = kb.primitives.get(feature.primitive)
            if primitive is None:
                continue
            problem = _not_carried_out(kb, template, primitive.value)
            if problem:
                found.append(
                    located.diagnostic(
                        "sensing/unobservable",
                        f"primitive {feature.primitive!r} is not carried out by {problem}",
                        f"/features/{index}/primitive",
                    )
                )
            try:
                parts.append(
                    measured(
                        primitive.value.measures,
                        direction=feature.direction,
                        plane_normal=feature.plane_normal,
                        axis=feature.axis,
                    )
                )
            except FeatureGeometryError as error:
                found.append(
                    located.diagnostic(
                        "sensing/feature-geometry",
                        f"feature {feature.id!r}: {error}",
                        f"/features/{index}",
                    )
                )
                parts = []
                break
        if not parts:
            continue
        observe = np.array(template.observe.translation, dtype=np.float64).reshape(-1, 3)
        if not measures_all(parts, observe, template.observe.rotation):
            found.append(
                located.diagnostic(
                    "sensing/rank",
                    "the features measure the directions "
                    f"{_rows(np.concatenate([d for d, _ in parts]))}"
                    f"{' and fix the rotation' if any(r for _, r in parts) else ''}, which do not "
                    f"span the DOFs to observe ({template.observe.translation}"
                    f"{' and the rotation' if template.observe.rotation else ''})",
                    "/features",
                )
            )
    return found


def _rows(rows: np.ndarray) -> list[list[float]]:
    return [[round(float(x), 6) + 0.0 for x in row] for row in rows]


def parameter_points(parameters: dict[str, Parameter]) -> list[dict[str, float]]:
    """Parameter values at which a template's expressions are checked, deterministic.

    The full grid of :data:`GRID` values per parameter while it has at most
    ``LIMITS.feasible_samples`` points; beyond that (many parameters), every parameter's
    grid with the others at their middles, the all-minimum and all-maximum corners, and
    seeded random points (half at random corners, half inside) up to the same budget, so
    the cost grows linearly with the number of parameters, never as ``GRID ** n``.
    """
    names = sorted(parameters)
    axes = [np.linspace(parameters[n].min, parameters[n].max, GRID) for n in names]
    if GRID ** len(names) <= LIMITS.feasible_samples:
        grid = itertools.product(*axes)
        return [dict(zip(names, map(float, values), strict=True)) for values in grid]
    low = np.array([a[0] for a in axes])
    high = np.array([a[-1] for a in axes])
    middle = 0.5 * (low + high)
    rows = [low, high, middle]
    for i, axis in enumerate(axes):
        for value in axis:
            row = middle.copy()
            row[i] = value
            rows.append(row)
    rng = np.random.default_rng(0)
    count = max(LIMITS.feasible_samples - len(rows), 0)
    corners = np.where(rng.random((count // 2, len(names))) < 0.5, low, high)
    inside = low + rng.random((count - count // 2, len(names))) * (high - low)
    rows += list(corners) + list(inside)
    return [dict(zip(names, map(float, row), strict=True)) for row in rows]


@rule("feasible-sets-nonempty", "sensing/empty-feasible-set", "expr/domain", "sensing/bound-range")
def feasible_sets_nonempty(kb: KnowledgeBase) -> list[Diagnostic]:
    """At parameter values across each template's declared ranges (:func:`parameter_points`),
    every expression of the template has a value within its physical range, each range's min
    does not exceed its max, and the azimuth range spans at most 360°: what validates, binds
    when planning."""
    found = []
    for template_id, located in kb.sensing_tasks.items():
        compiled = kb.templates.get(template_id)
        if compiled is None:
            continue  # its expressions' own diagnostics say why
        reported: set[str] = set()
        for point in parameter_points(located.value.parameters):
            bound = compiled.bind(point)
            if not isinstance(bound, list):
                continue
            where = ", ".join(f"{k} = {v:g}" for k, v in point.items()) or "always"
            for problem in bound:
                if problem.pointer not in reported:
                    message = f"{problem.message} ({where})"
                    found.append(located.diagnostic(problem.code, message, problem.pointer))
                    reported.add(problem.pointer)
    return found


@rule("scan-pitch-for-laser", "sensing/scan-pitch-unused")
def scan_pitch_for_laser(kb: KnowledgeBase) -> list[Diagnostic]:
    """Only a template for a slit laser gives ``scan_pitch_mm``: a depth camera reads its
    region of interest in one image, so it has no lines to step and would ignore it."""
    found = []
    for located in kb.sensing_tasks.values():
        template = located.value
        if template.feasible_positions.scan_pitch_mm is None:
            continue
        named = kb.sensors.get(template.sensor or "")
        kind = template.sensor_type or (named.value.type if named is not None else None)
        if kind == "depth-camera":
            found.append(
                located.diagnostic(
                    "sensing/scan-pitch-unused",
                    f"a template for {template.sensor_text()} gives scan_pitch_mm, which only "
                    "a slit laser's scan uses: a depth camera reads one image",
                    "/feasible_positions/scan_pitch_mm",
                )
            )
    return found
