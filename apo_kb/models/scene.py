"""The ``scene`` file: objects of a work cell as parametric shapes or mesh files."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from apo_kb.models.common import Angle, Id, Model, Positive, Vec3
from apo_kb.models.envelope import Entry

__all__ = ["Box", "CylinderShape", "MeshShape", "Pose", "Scene", "SceneObject", "Scenes", "Shape"]


class Pose(Model):
    """Position and orientation of an object in the task frame."""

    position_mm: Vec3
    """Position of the object's origin."""

    rotation_deg: Annotated[list[Angle], Field(min_length=3, max_length=3)] = [0.0, 0.0, 0.0]
    """Rotation about the fixed x, then y, then z axes."""


class Box(Model):
    """A box centred on its origin."""

    type: Literal["box"]
    """Always ``box``."""

    size_mm: Annotated[list[Positive], Field(min_length=3, max_length=3)]
    """Edge lengths along x, y, z."""


class CylinderShape(Model):
    """A cylinder along its local z axis, centred on its origin."""

    type: Literal["cylinder"]
    """Always ``cylinder``."""

    radius_mm: Positive
    """Radius."""

    height_mm: Positive
    """Height along z."""


class MeshShape(Model):
    """A triangle mesh read from a file (STL, OBJ or GLB)."""

    type: Literal["mesh"]
    """Always ``mesh``."""

    path: Annotated[str, Field(pattern=r"\.([sS][tT][lL]|[oO][bB][jJ]|[gG][lL][bB])$")]
    """File path, relative to the scene file."""

    scale: Positive = 1.0
    """Factor from the file's units to millimetres."""


Shape = Annotated[Box | CylinderShape | MeshShape, Field(discriminator="type")]
"""A parametric shape or a mesh."""


class SceneObject(Model):
    """One object of the scene."""

    id: Id
    """Unique within the scene."""

    role: Literal["part", "fixture", "obstacle", "robot"]
    """What the object is: a part of the assembly, a fixture, or something to avoid."""

    shape: Shape
    """Its shape."""

    pose: Pose
    """Its pose."""


class Scene(Entry):
    """A work cell: the objects that a sensor may collide with or be hidden by."""

    objects: Annotated[list[SceneObject], Field(min_length=1)]
    """The objects."""


class Scenes(Model):
    """A file of scenes."""

    schema_version: Literal[1]
    """Version of this file format."""

    kind: Literal["scene"]
    """Always ``scene``."""

    entries: list[Scene]
    """The scenes."""
