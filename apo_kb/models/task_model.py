"""The ``task-model`` file: abstract task models (the paper's section 4.1)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from apo_kb.models.common import Expression, Id, Model, RefTo
from apo_kb.models.envelope import Entry
from apo_kb.models.scene import ShapeQuantity

__all__ = [
    "MotionMacro",
    "Relation",
    "Sextuplet",
    "ShapeFamily",
    "Slot",
    "StateTransition",
    "TaskModel",
    "TaskModels",
]

Sextuplet = Annotated[list[Annotated[int, Field(ge=0, le=3)]], Field(min_length=6, max_length=6)]
"""Six DOF counts: translational (maintaining, detaching, constraining), then rotational."""

ShapeFamily = Literal["rectangular_block", "cylinder", "blade", "gear", "pinned_shaft"]
"""Typical shapes for which parameterised sensing task models are prepared."""


class StateTransition(Model):
    """The contact-state transition an operation causes."""

    initial: Annotated[Id, RefTo("contact-configuration")]
    """Contact configuration before the operation."""

    final: Annotated[Id, RefTo("contact-configuration")]
    """Contact configuration after it."""

    sextuplet_change: Annotated[list[Sextuplet], Field(min_length=2, max_length=2)]
    """Declared sextuplets before and after; checked against the engine's analysis."""


class Slot(Model):
    """An object the operation involves."""

    name: Id
    """Slot name, used by relations, features and instances."""

    role: Literal["manipulated", "environment"]
    """The one manipulated object, or a stationary environment object."""

    shape_family: ShapeFamily
    """The slot's typical shape."""

    measures: dict[Id, ShapeQuantity] = {}
    """Dimensions of the instance that the bound object's scene shape measures: dimension
    name → quantity of the shape (e.g. ``radius_mm: radius_mm`` for a peg,
    ``hole_width_mm: opening_x_mm`` for a rectangular hole).  ``validate`` checks that
    the two agree, and that a mesh is in millimetres."""


class Relation(Model):
    """A geometric relation the operation achieves."""

    type: Literal["face_contact", "coaxial", "in_mesh"]
    """Kind of relation."""

    between: Annotated[list[Id], Field(min_length=2, max_length=2)]
    """The two slots."""


class MotionMacro(Model):
    """The robot motion that performs the operation, and its parameters."""

    name: Literal["approach_insert", "approach_rotate", "approach_push"]
    """The macro."""

    parameters: Annotated[list[Id], Field(min_length=1)]
    """Names of the positions the macro needs (e.g. grasp, depart, approach)."""


class TaskModel(Entry):
    """An abstract task model: a state transition and the assembly task that causes it."""

    task: Literal["insert", "place", "mate", "turn"]
    """The assembly task."""

    transition: StateTransition
    """The contact-state transition."""

    slots: Annotated[list[Slot], Field(min_length=1)]
    """Objects involved."""

    relations: list[Relation] = []
    """Geometric relations achieved."""

    motion_macro: MotionMacro
    """How the robot does it."""

    dimensions: list[Id] = []
    """Dimensions every instance of this task model must give (others may be added)."""

    clearance_mm: Expression | None = None
    """The clearance per side as an expression over :attr:`dimensions` (e.g.
    ``"hole_radius_mm - radius_mm"``).  ``validate`` refuses an instance whose
    dimensions give no positive clearance (an interference fit), or whose declared
    ``clearance_mm`` disagrees with this one."""


class TaskModels(Model):
    """A file of abstract task models."""

    schema_version: Literal[1]
    """Version of this file format."""

    kind: Literal["task-model"]
    """Always ``task-model``."""

    entries: list[TaskModel]
    """The task models."""
