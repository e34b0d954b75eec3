"""Rules on the fit of an instance: its dimensions, its clearance and its scene agree.

An abstract task model may say how the clearance per side follows from the dimensions
(``clearance_mm: "hole_radius_mm - radius_mm"``) and which dimension each slot's scene
shape measures (``measures: {radius_mm: radius_mm}``).  These rules check every instance
against them, so that physically impossible input (a peg wider than its hole, a clearance
that the parts do not have, a scene cylinder of another radius, a mesh in metres) is an
error at ``validate`` time, not a confident plan.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from apo_kb.diagnostics import Diagnostic
from apo_kb.expressions import ExpressionDomainError
from apo_kb.kb import KnowledgeBase, Located
from apo_kb.models.scene import Scene, SceneObject, measure_object
from apo_kb.models.task_instance import TaskInstance
from apo_kb.models.task_model import TaskModel
from apo_kb.rules.registry import rule
from apo_kb.tolerance import TOL

__all__ = ["UNITS", "agrees", "instances_fit"]

UNITS = {"metres": 1000.0, "inches": 25.4, "centimetres": 10.0}
"""Units a mesh may have been exported in, by their factor to millimetres."""


def agrees(declared: float, derived: float) -> bool:
    """Whether two sizes agree within ``TOL.fit_mm`` or ``TOL.fit_relative``.

    Example:
        >>> agrees(0.05, 0.0500004), agrees(0.5, 0.02)
        (True, False)
    """
    return abs(declared - derived) <= max(TOL.fit_mm, TOL.fit_relative * abs(derived))


@rule(
    "instances-fit",
    "fit/interference",
    "fit/clearance-mismatch",
    "fit/dimension-mismatch",
    "sensing/missing-dimension",
    "expr/domain",
    "scene/mesh-units",
)
def instances_fit(kb: KnowledgeBase) -> list[Diagnostic]:
    """Each instance gives its task model's dimensions; they give a positive clearance (no
    interference fit) equal to the declared ``clearance_mm``; and each scene shape that a
    slot ``measures`` has the size of its dimension (a mesh: in millimetres)."""
    found: list[Diagnostic] = []
    for located in kb.instances.values():
        task = kb.task_models.get(located.value.task_model)
        if task is None:
            continue  # reported by references-resolve
        found += _clearance(kb, located, task)
        found += _measures(kb, located, task.value)
    return found


def _clearance(
    kb: KnowledgeBase, located: Located[TaskInstance], task: Located[TaskModel]
) -> list[Diagnostic]:
    instance, model = located.value, task.value
    missing = [d for d in model.dimensions if d not in instance.dimensions]
    found = [
        located.diagnostic(
            "sensing/missing-dimension",
            f"task model {model.id!r} needs dimension {name!r}",
            "/dimensions",
        )
        for name in missing
    ]
    compiled = kb.expressions.get(("task-model", model.id, "/clearance_mm"))
    if compiled is None or missing:
        return found
    try:
        derived = compiled.evaluate(instance.dimensions)
    except ExpressionDomainError as error:
        return [*found, located.diagnostic("expr/domain", str(error), "/dimensions")]
    shown = ", ".join(f"{d} = {instance.dimensions[d]:g}" for d in model.dimensions)
    if derived <= 0:
        message = (
            f"the dimensions give a clearance of {derived:g} mm per side "
            f"({compiled.text!r} with {shown}): the part does not fit (an interference fit)"
        )
        return [*found, located.diagnostic("fit/interference", message, "/dimensions")]
    if not agrees(instance.clearance_mm, derived):
        message = (
            f"clearance_mm is {instance.clearance_mm:g} but the dimensions give {derived:g} mm "
            f"per side ({compiled.text!r} with {shown})"
        )
        found.append(located.diagnostic("fit/clearance-mismatch", message, "/clearance_mm"))
    return found


def _measures(
    kb: KnowledgeBase, located: Located[TaskInstance], task: TaskModel
) -> list[Diagnostic]:
    instance = located.value
    scene = kb.scenes.get(instance.scene)
    if scene is None:
        return []  # reported by references-resolve
    objects = {o.id: o for o in scene.value.objects}
    bound = {b.slot: objects.get(b.object) for b in instance.bindings}
    found = []
    for slot in task.slots:
        obj = bound.get(slot.name)
        wanted = {d: q for d, q in slot.measures.items() if d in instance.dimensions}
        if obj is None or not wanted:
            continue
        if obj.shape.type == "mesh":  # sizes only: where a mesh's top lies is not checked
            sizes = {d: q for d, q in wanted.items() if q != "top_z_mm"}
            found += _mesh_units(kb, located, scene, obj, sizes)
            continue
        for dimension, quantity in wanted.items():
            value, size = instance.dimensions[dimension], measure_object(obj, quantity)
            if size is None:
                message = (
                    f"slot {slot.name!r} measures {dimension} as the {quantity} of its object, "
                    f"but object {obj.id!r} is a {obj.shape.type}, which has none"
                )
            elif not agrees(value, size):
                message = (
                    f"{dimension} = {value:g}, but object {obj.id!r} of scene "
                    f"{instance.scene!r} has {quantity} = {size:g}"
                )
            else:
                continue
            found.append(
                located.diagnostic("fit/dimension-mismatch", message, f"/dimensions/{dimension}")
            )
    return found


def _mesh_units(
    kb: KnowledgeBase,
    located: Located[TaskInstance],
    scene: Located[Scene],
    obj: SceneObject,
    wanted: Mapping[str, str],
) -> list[Diagnostic]:
    """A mesh whose sizes match the dimensions only once multiplied by a unit's factor."""
    from apo_kb.sensor_geometry.scene import checked_mesh

    assert obj.shape.type == "mesh"
    path = kb.mesh_file(scene, obj.shape.path)
    if not path.exists() or not kb.mesh_allowed(path):
        return []  # reported by scenes-consistent
    mesh = checked_mesh(kb, path, obj.shape.scale, obj.shape.node)
    if isinstance(mesh, str):
        return []  # reported by scenes-consistent
    extents = np.asarray(mesh.extents, dtype=float)
    sizes = [e for e in np.concatenate([extents, extents / 2]) if e > 0]
    found = []
    for dimension in wanted:
        value = located.value.dimensions[dimension]
        if value <= 0 or not sizes:
            continue

        def error(factor: float, value: float = value) -> float:
            return min(abs(math.log(value / (factor * s))) for s in sizes)

        if error(1.0) <= math.log(1.25):
            continue
        unit, factor = min(UNITS.items(), key=lambda kv: error(kv[1]))
        if error(factor) <= math.log(1.25):
            message = (
                f"mesh {obj.shape.path!r} of object {obj.id!r} is about {factor:g} times "
                f"smaller than {dimension} = {value:g}: it is probably in {unit}; "
                f"set scale: {factor * obj.shape.scale:g}"
            )
            found.append(
                located.diagnostic("scene/mesh-units", message, f"/dimensions/{dimension}")
            )
    return found
