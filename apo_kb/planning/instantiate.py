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

from dataclasses import dataclass

import numpy as np

from apo_kb.instance import Instance, PlanningError, template_mismatch
from apo_kb.kb import KnowledgeBase
from apo_kb.models.sensing_task import SensingTaskModel
from apo_kb.sensor_geometry.features import FeatureGeometryError, PlannedFeature, measured
from apo_kb.templates import RANGES

__all__ = ["Feasible", "TemplateMatch", "bind_templates"]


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

    scan_pitch_mm: float | None = None
    """The largest step between the scan's laser lines that the features need (None: the
    sensor's own step decides)."""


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


def bind_templates(kb: KnowledgeBase, op: Instance) -> list[TemplateMatch]:
    """Every template that matches the operation, bound to its dimensions, by id; empty when
    none matches (``op.rejected`` says why).  An instance that names its
    ``sensing_task_model`` gets that one only.

    Raises:
        PlanningError: when the instance's named template does not match (the reason), or
            when every matching template's expressions have no value for the instance's
            dimensions or give an empty feasible set (the first one's reason).
    """
    named = op.entry.sensing_task_model
    sensor = kb.sensors[op.sensor].value
    matching = []
    for template_id, located in sorted(kb.sensing_tasks.items()):
        if named is not None and template_id != named:
            continue
        reason = template_mismatch(located.value, op, sensor)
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
        values = {n: op.entry.dimensions[p.dimension] for n, p in template.parameters.items()}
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


def _bind(
    kb: KnowledgeBase,
    template_id: str,
    template: SensingTaskModel,
    op: Instance,
    values: dict[str, float],
) -> TemplateMatch:
    compiled = kb.templates.get(template_id)
    if compiled is None:
        raise PlanningError(f"template {template_id!r}: its expressions did not compile")
    bound = compiled.bind(values)
    if isinstance(bound, list):
        shown = ", ".join(f"{k} = {v:g}" for k, v in values.items()) or "no parameters"
        raise PlanningError(f"template {template_id!r}: {bound[0].message} (at {shown})")
    features = []
    for b in bound.features:
        f = b.model
        primitive = kb.primitives[f.primitive].value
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
                np.array(b.at_mm),
                b.size_mm,
                None if f.direction is None else np.array(f.direction, dtype=float),
                None if normal is None else np.array(normal, dtype=float) / np.linalg.norm(normal),
                primitive.min_points,
            )
        )
    theta, standoff, elevation = (bound.ranges[name] for name in RANGES)
    # a template for a type of sensor gives its distances as the features allow; the
    # sensor's own range bounds them
    reach = kb.sensors[op.sensor].value.range
    standoff = (max(standoff[0], reach.min_distance_mm), min(standoff[1], reach.max_distance_mm))
    if standoff[0] > standoff[1]:
        raise PlanningError(
            f"template {template_id!r}: its standoff range misses sensor {op.sensor!r}'s "
            f"working range ({reach.min_distance_mm:g} to {reach.max_distance_mm:g} mm)"
        )
    shape = next(s.shape_family for s in op.task.slots if s.role == "manipulated")
    reasons = [
        f"for {template.sensor_text()}, sensor {op.sensor}",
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
        Feasible(theta, standoff, elevation, bound.scan_length_mm, bound.scan_pitch_mm),
        bound.rotation_lever_mm,
    )
