"""Dimensions and clearance of a derived task instance, measured on the geometry.

Two kinds of dimension are measured:

* what a task model's slot **measures** (``radius_mm: radius_mm``): the size of the
  bound object's parametric shape (:func:`~apo_kb.models.scene.measure_object`, the same
  that ``validate`` checks against), or for a mesh the size its derived surfaces give
  (a cylinder's radius, the bounding box's extent, the distance between the opening's
  opposite contact faces);
* the **named dimensions** of the bundled catalogue's templates that no slot measures,
  each with one geometric definition (:data:`NAMED`).

Anything else a template needs is left for the user to add, and said so.

Example:
    >>> sorted(NAMED)
    ['blade_thickness_mm', 'bolt_head_radius_mm', 'depth_mm', 'gripper_width_mm']
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from apo_kb.derivation.contacts import SceneParts
from apo_kb.derivation.states import DerivedState, stretches
from apo_kb.models.contact_configuration import FaceContact
from apo_kb.models.scene import Scene, SceneObject, measure_object
from apo_kb.models.task_instance import Binding
from apo_kb.models.task_model import TaskModel
from apo_kb.tolerance import TOL

__all__ = ["NAMED", "Geometry", "clearance", "measured_dimensions"]

FloatArray = NDArray[np.float64]

_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Geometry:
    """What a dimension is measured on."""

    scene: Scene
    """The scene as assembled."""

    parts: SceneParts
    """Its moving side and environment."""

    final: DerivedState
    """The assembled contact state."""

    direction: FloatArray
    """The approach, a unit vector."""

    partner: str
    """The environment object the object mates with."""


def _depth(g: Geometry) -> float | None:
    found = stretches(g.final.contacts, g.direction)
    return max(found) if found else None


def _gripper_width(g: Geometry) -> float | None:
    sizes = [float(min(m.extents[:2])) for m in g.parts.holders.values()]
    return min(sizes) if sizes else None


def _blade_thickness(g: Geometry) -> float | None:
    mesh = next(iter(g.parts.moving.values()))
    normals = [
        np.asarray(c.normal, dtype=np.float64)
        for c in g.final.contacts.configuration.contacts
        if isinstance(c, FaceContact)
    ]
    if not normals:
        return None
    return min(float(np.ptp(mesh.vertices @ (n / np.linalg.norm(n)))) for n in normals)


def _bolt_head_radius(g: Geometry) -> float | None:
    mesh = g.parts.environment.get(g.partner)
    return None if mesh is None else float(max(mesh.extents[:2])) / 2


NAMED: dict[str, tuple[str, Callable[[Geometry], float | None]]] = {
    "depth_mm": (
        "how far the object goes in: the longest stretch of its final contacts along the approach",
        _depth,
    ),
    "gripper_width_mm": (
        "the smaller horizontal extent of the robot holding the object (a robot whose "
        "bounding box meets the object's)",
        _gripper_width,
    ),
    "blade_thickness_mm": (
        "the object's extent along the normal of its final face contacts (the smallest)",
        _blade_thickness,
    ),
    "bolt_head_radius_mm": (
        "half the larger horizontal extent of the environment object it mates with",
        _bolt_head_radius,
    ),
}
"""Dimensions that templates need and no slot measures: name → (definition, measure)."""


def measured_dimensions(
    task: TaskModel, bindings: list[Binding], needed: set[str], g: Geometry, notes: list[str]
) -> dict[str, float]:
    """The dimensions the task model's slots measure and the ``needed`` ones (the task
    model's own and its templates' parameters), each rounded to a micrometre's
    thousandth; what cannot be measured is said in ``notes``."""
    objects = {o.id: o for o in g.scene.objects}
    bound = {b.slot: objects[b.object] for b in bindings}
    out: dict[str, float] = {}
    for slot in task.slots:
        obj = bound.get(slot.name)
        if obj is None:
            continue
        for dimension, quantity in slot.measures.items():
            value = _slot_measure(obj, quantity, slot.role == "manipulated", g)
            if value is None:
                notes.append(f"{dimension} (the {quantity} of {obj.id!r}) could not be measured")
                continue
            out[dimension] = round(value, 6) + 0.0
    for dimension in sorted(needed - set(out)):
        named = NAMED.get(dimension)
        value = None if named is None else named[1](g)
        if value is None:
            notes.append(f"{dimension} is needed but not measured from the geometry: add it")
            continue
        out[dimension] = round(value, 6) + 0.0
        notes.append(f"{dimension} = {value:g}: {named[0] if named else ''}")
    return out


def _slot_measure(obj: SceneObject, quantity: str, moving: bool, g: Geometry) -> float | None:
    """A parametric shape's own size, else the size its derived surfaces give."""
    if obj.shape.type != "mesh":
        return measure_object(obj, quantity)
    mesh = (g.parts.moving if moving else g.parts.environment)[obj.id]
    if quantity.startswith("size_"):
        return float(mesh.extents[_AXES[quantity[5]]])
    if quantity == "top_z_mm":
        return float(mesh.bounds[1][2])
    if quantity in ("radius_mm", "inner_radius_mm", "bore_radius_mm"):
        surfaces = g.parts.moving_surfaces if moving else g.parts.environment_surfaces
        convex = quantity == "radius_mm"
        radii = [c.radius for c in surfaces.cylinders if c.owner == obj.id and c.convex == convex]
        if not radii:
            return None
        return max(radii) if convex else min(radii)
    if quantity.startswith("opening_"):
        return _opening(obj.id, np.eye(3)[_AXES[quantity[8]]], g)
    return None


def _opening(owner: str, axis: FloatArray, g: Geometry) -> float | None:
    """The distance between the two opposite final face contacts of ``owner`` along
    ``axis``, and their gaps: the width of the opening the object sits in."""
    found = g.final.contacts
    sides = [
        (float(np.asarray(c.polygon[0]) @ axis), gap)
        for c, gap, partner in zip(
            found.configuration.contacts, found.gaps_mm, found.partners, strict=True
        )
        if partner == owner
        and isinstance(c, FaceContact)
        and abs(float(np.asarray(c.normal) @ axis)) >= math.cos(math.radians(TOL.facing_deg))
    ]
    if len(sides) < 2:
        return None
    low, high = min(sides), max(sides)
    return high[0] - low[0] + low[1] + high[1]


def clearance(
    task: TaskModel, dimensions: dict[str, float], final: DerivedState, notes: list[str]
) -> float | None:
    """The task model's clearance expression on the dimensions, else the smallest positive
    gap of the final contacts, else None."""
    if task.clearance_mm is not None:
        from apo_kb.expressions import compile_expression

        compiled, _ = compile_expression(task.clearance_mm, frozenset(dimensions))
        if compiled is not None and compiled.names <= set(dimensions):
            value = compiled.evaluate(dimensions)
            if value > 0:
                return round(value, 6) + 0.0
        notes.append(
            "the clearance is the final contacts' smallest gap (the task model's expression "
            "has no positive value on the measured dimensions)"
        )
    gaps = [gap for gap in final.contacts.gaps_mm if gap > 0]
    return round(min(gaps), 6) + 0.0 if gaps else None
