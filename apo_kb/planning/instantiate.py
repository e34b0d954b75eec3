"""Instantiation: the operation's DOFs to observe, and the sensing task model that matches it.

A template matches an instantiated task model when it is for the instance's
sensor, lists the instance's task model, has the group the engine derives for
that task model, is parameterised for the manipulated object's shape family,
and every parameter's dimension is given and within range.  Each test is
reported, so the strategy says which template matched and why the others did
not.  The matched template's features and feasible set are then evaluated with
the bound parameters.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from apo_kb.exceptions import ApoKbError
from apo_kb.expressions import ExpressionDomainError
from apo_kb.facts import group_names, task_need
from apo_kb.kb import KnowledgeBase
from apo_kb.models.sensing_task import SensingTaskModel, span_problem, value_problem
from apo_kb.models.task_instance import TaskInstance
from apo_kb.models.task_model import TaskModel
from apo_kb.sensor_geometry.features import FeatureGeometryError, PlannedFeature, measured
from apo_kb.transitions.groups import group_key
from apo_kb.transitions.vision import VisionNeed

__all__ = [
    "Feasible",
    "Operation",
    "PlanningError",
    "TemplateMatch",
    "bind_templates",
    "operation",
    "template_mismatch",
]


class PlanningError(ApoKbError, ValueError):
    """The operation cannot be planned: say why (a missing entry, an empty feasible set, ...)."""


@dataclass(frozen=True)
class Feasible:
    """The feasible sensor position set, evaluated."""

    theta_deg: tuple[float, float]
    """Range of the laser's azimuth."""

    standoff_mm: tuple[float, float]
    """Range of the distance to the features."""

    elevation_deg: tuple[float, float]
    """Range of the view direction's angle below the horizontal."""

    scan_length_mm: float
    """Length of the scan parallel to the insertion direction."""


@dataclass
class TemplateMatch:
    """A template that matched, with its bound parameters, features and feasible set."""

    template_id: str
    """The sensing task model's id."""

    reasons: list[str]
    """Why it matched."""

    values: dict[str, float]
    """Parameter values."""

    features: list[PlannedFeature]
    """Its features, placed."""

    feasible: Feasible
    """Its feasible position set."""

    rotation_lever_mm: float | None
    """Lever of the rotation, when the rotation is observed."""


@dataclass
class Operation:
    """What is known about the operation before choosing features and poses."""

    instance_id: str
    """The instantiated task model."""

    instance: TaskInstance
    """Its values."""

    task: TaskModel
    """Its abstract task model."""

    need: VisionNeed
    """The vision rule applied to the task model's transition."""

    group: str | None
    """The derived group name (Fig. 5 letter where the paper has one)."""

    rejected: list[tuple[str, str]] = field(default_factory=list)
    """Templates that did not match, with the first reason."""

    @property
    def manipulated(self) -> str:
        """The manipulated slot's name."""
        return next(s.name for s in self.task.slots if s.role == "manipulated")

    @property
    def environment(self) -> str:
        """The first environment slot's name."""
        return next(s.name for s in self.task.slots if s.role == "environment")


def operation(kb: KnowledgeBase, instance_id: str) -> Operation:
    """Resolve an instance, its task model, and the DOFs its transition must observe.

    Raises:
        PlanningError: an unknown instance, task model or configuration.
    """
    if instance_id not in kb.instances:
        raise PlanningError(f"no task-instance has id {instance_id!r}")
    instance = kb.instances[instance_id].value
    task_located = kb.task_models.get(instance.task_model)
    if task_located is None:
        raise PlanningError(f"task model {instance.task_model!r} is not in the catalogue")
    task = task_located.value
    need = task_need(kb, task.id)
    if need is None:
        raise PlanningError(f"task model {task.id!r}: its configurations cannot be analysed")
    return Operation(instance_id, instance, task, need, group_names(kb).name(group_key(need)))


def template_mismatch(template: SensingTaskModel, op: Operation) -> str:
    """Why ``template`` does not serve the operation (sensor, task model, group, shape family,
    dimensions in range), or "" when it does."""
    inst, task = op.instance, op.task
    shape = next(s.shape_family for s in task.slots if s.role == "manipulated")
    if template.sensor != inst.sensor:
        return f"for sensor {template.sensor!r}, not {inst.sensor!r}"
    if task.id not in template.task_models:
        return f"does not serve task model {task.id!r}"
    if template.group != op.group:
        return f"group {template.group!r}, the operation is in {op.group!r}"
    if template.shape_family != shape:
        return f"for shape family {template.shape_family!r}, not {shape!r}"
    for name, p in template.parameters.items():
        value = inst.dimensions.get(p.dimension)
        if value is None:
            return f"parameter {name!r} needs dimension {p.dimension!r}, which the instance lacks"
        if not p.min <= value <= p.max:
            return f"{p.dimension} = {value:g} is outside [{p.min:g}, {p.max:g}]"
    return ""


def bind_templates(kb: KnowledgeBase, op: Operation) -> list[TemplateMatch]:
    """Every template that matches the operation, bound to its dimensions, by id; empty when
    none matches (``op.rejected`` says why).  An instance that names its
    ``sensing_task_model`` gets that one only.

    Raises:
        PlanningError: when the instance's named template does not match (the reason), or
            when every matching template's expressions have no value for the instance's
            dimensions or give an empty feasible set (the first one's reason).
    """
    named = op.instance.sensing_task_model
    matching = []
    for template_id, located in sorted(kb.sensing_tasks.items()):
        if named is not None and template_id != named:
            continue
        reason = template_mismatch(located.value, op)
        if reason:
            op.rejected.append((template_id, reason))
        else:
            matching.append(template_id)
    if named is not None and not matching:
        reason = dict(op.rejected).get(named, "it is not in the catalogue")
        raise PlanningError(f"the instance's sensing_task_model {named!r} does not match: {reason}")
    matches, errors = [], []
    for template_id in matching:
        template = kb.sensing_tasks[template_id].value
        values = {n: op.instance.dimensions[p.dimension] for n, p in template.parameters.items()}
        try:
            match = _bind(kb, template_id, template, op, values)
        except PlanningError as error:
            errors.append(error)
            op.rejected.append((template_id, str(error)))
            continue
        if named is not None:
            match.reasons.append("named by the instance (sensing_task_model)")
        matches.append(match)
    if errors and not matches:
        raise errors[0]
    return matches


def _value(kb: KnowledgeBase, template_id: str, pointer: str, values: dict[str, float]) -> float:
    compiled = kb.expressions.get(("sensing-task-model", template_id, pointer))
    if compiled is None:
        raise PlanningError(f"template {template_id!r}: {pointer} did not compile")
    try:
        value = compiled.evaluate(values)
    except ExpressionDomainError as error:
        raise PlanningError(f"template {template_id!r}: {error}") from error
    problem = value_problem(pointer, value)
    if problem:
        raise PlanningError(f"template {template_id!r}: {compiled.text!r} gives {problem}")
    return value


def _bind(
    kb: KnowledgeBase,
    template_id: str,
    template: SensingTaskModel,
    op: Operation,
    values: dict[str, float],
) -> TemplateMatch:
    features = []
    for index, f in enumerate(template.features):
        primitive = kb.primitives[f.primitive].value
        at = np.array(
            [_value(kb, template_id, f"/features/{index}/at_mm/{k}", values) for k in range(3)]
        )
        size = _value(kb, template_id, f"/features/{index}/size_mm", values)
        try:
            directions, rotation = measured(
                primitive.measures, direction=f.direction, plane_normal=f.plane_normal, axis=f.axis
            )
        except FeatureGeometryError as error:
            raise PlanningError(f"template {template_id!r}, feature {f.id!r}: {error}") from error
        normal = f.plane_normal if f.plane_normal is not None else f.axis
        features.append(
            PlannedFeature(
                f.id,
                f.on,
                primitive.feature,
                f.primitive,
                directions,
                rotation,
                at,
                size,
                None if f.direction is None else np.array(f.direction, dtype=float),
                None if normal is None else np.array(normal, dtype=float) / np.linalg.norm(normal),
                primitive.min_points,
            )
        )
    bounds = {}
    for name in ("theta_deg", "standoff_mm", "elevation_deg"):
        low = _value(kb, template_id, f"/feasible_positions/{name}/min", values)
        high = _value(kb, template_id, f"/feasible_positions/{name}/max", values)
        if low > high:
            shown = ", ".join(f"{k} = {v:g}" for k, v in values.items())
            raise PlanningError(f"template {template_id!r}: {name} is empty for {shown}")
        if name == "theta_deg" and (problem := span_problem(low, high)):
            raise PlanningError(f"template {template_id!r}: {problem}")
        bounds[name] = (low, high)
    scan = _value(kb, template_id, "/feasible_positions/scan_length_mm", values)
    lever = (
        _value(kb, template_id, "/observe/rotation_lever_mm", values)
        if template.observe.rotation_lever_mm is not None
        else None
    )
    shape = next(s.shape_family for s in op.task.slots if s.role == "manipulated")
    reasons = [
        f"sensor {template.sensor}",
        f"serves task model {op.task.id}",
        f"group {template.group}",
        f"shape family {shape}",
        "parameters " + ", ".join(f"{k} = {v:g}" for k, v in values.items()),
    ]
    return TemplateMatch(
        template_id,
        reasons,
        values,
        features,
        Feasible(bounds["theta_deg"], bounds["standoff_mm"], bounds["elevation_deg"], scan),
        lever,
    )
