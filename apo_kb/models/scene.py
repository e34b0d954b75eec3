"""The ``scene`` file: objects of a work cell as parametric shapes or mesh files."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from apo_kb.models.common import Angle, Id, Model, Positive, Vec3
from apo_kb.models.envelope import Entry

__all__ = [
    "AnnulusShape",
    "Box",
    "CylinderShape",
    "FrameShape",
    "MeshShape",
    "Pose",
    "Scene",
    "SceneObject",
    "Scenes",
    "Shape",
    "ShapeQuantity",
    "measure",
    "measure_object",
]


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


class AnnulusShape(Model):
    """A cylinder with a round hole through it along its local z axis (a plate with a hole)."""

    type: Literal["annulus"]
    """Always ``annulus``."""

    inner_radius_mm: Positive
    """Radius of the hole."""

    outer_radius_mm: Positive
    """Outer radius."""

    height_mm: Positive
    """Height along z."""

    @model_validator(mode="after")
    def _ordered(self) -> AnnulusShape:
        if self.inner_radius_mm >= self.outer_radius_mm:
            raise ValueError("inner_radius_mm must be less than outer_radius_mm")
        return self


class FrameShape(Model):
    """A box with a rectangular opening through it along z (a rectangular hole or a slot)."""

    type: Literal["frame"]
    """Always ``frame``."""

    size_mm: Annotated[list[Positive], Field(min_length=3, max_length=3)]
    """Outer size along x, y, z."""

    opening_mm: Annotated[list[Positive], Field(min_length=2, max_length=2)]
    """Size of the opening along x and y; equal to the outer size, it runs right through
    (two blocks with a slot between them)."""

    @model_validator(mode="after")
    def _inside(self) -> FrameShape:
        if any(o > s for o, s in zip(self.opening_mm, self.size_mm[:2], strict=True)):
            raise ValueError("the opening must fit inside the outer size")
        if all(o == s for o, s in zip(self.opening_mm, self.size_mm[:2], strict=True)):
            raise ValueError("an opening as large as the frame leaves nothing")
        return self


class GearShape(Model):
    """A spur gear along its local z axis, centred on its origin: a prism whose outline has
    ``teeth`` teeth with straight radial flanks (a simplification of the involute profile
    that keeps the flanks as straight edges), tip radius ``m (z / 2 + 1)`` and root radius
    ``m (z / 2 - 1.25)``."""

    type: Literal["gear"]
    """Always ``gear``."""

    teeth: Annotated[int, Field(ge=3, le=2000, strict=True)]
    """Number of teeth ``z``."""

    module_mm: Positive
    """Module ``m``: the pitch radius is ``m z / 2``."""

    height_mm: Positive
    """Face width, along z."""

    phase_deg: Angle = 0.0
    """Angle of the first tooth's leading flank from the local x axis; each tooth spans
    half a pitch counterclockwise from its leading flank."""

    bore_radius_mm: Positive | None = None
    """Radius of a round bore along the axis (the gear slides on a shaft through it); none
    when omitted."""

    @model_validator(mode="after")
    def _bore_inside(self) -> GearShape:
        root = self.module_mm * (self.teeth / 2 - 1.25)
        if self.bore_radius_mm is not None and self.bore_radius_mm >= root:
            raise ValueError(
                f"bore_radius_mm must be less than the root radius m (z / 2 - 1.25) = {root:g}"
            )
        return self


class MeshShape(Model):
    """A triangle mesh read from a file (STL, OBJ or GLB), or a STEP file's solids
    tessellated (with the ``step`` extra: ``pip install "apo-kb[step]"``)."""

    type: Literal["mesh"]
    """Always ``mesh``."""

    path: Annotated[
        str,
        Field(pattern=r"\.([sS][tT][lL]|[oO][bB][jJ]|[gG][lL][bB]|[sS][tT][eE]?[pP])$"),
    ]
    """File path, relative to the scene file."""

    scale: Positive = 1.0
    """Factor from the file's units to millimetres (a STEP file declares its unit, which
    is honoured: keep 1 for it)."""

    node: Annotated[str, Field(min_length=1, max_length=200)] | None = None
    """For a file that holds an assembly (a GLB scene of several parts, an OBJ of several
    objects): the name of the node (or of the mesh) to take, placed by its transform in
    the file; the object's pose then places the assembly's frame.  Without it, every
    mesh of the file is taken together as one."""


ShapeQuantity = Literal[
    "radius_mm",
    "inner_radius_mm",
    "outer_radius_mm",
    "height_mm",
    "size_x_mm",
    "size_y_mm",
    "size_z_mm",
    "opening_x_mm",
    "opening_y_mm",
    "module_mm",
    "pitch_radius_mm",
    "teeth",
    "bore_radius_mm",
    "top_z_mm",
]
"""A size that a parametric shape measures, or (``top_z_mm``) where its object's top lies
in the task frame (see :func:`measure_object`)."""


def measure(shape: object, quantity: str) -> float | None:
    """The value of ``quantity`` for a parametric shape, or None when it has none.

    ``radius_mm`` is a cylinder's radius; ``inner_radius_mm``/``outer_radius_mm`` an
    annulus's; ``size_*_mm`` the outer size of a box, frame or (for z) any prism;
    ``opening_*_mm`` a frame's opening; ``pitch_radius_mm`` a gear's ``m z / 2``;
    ``bore_radius_mm`` a gear's bore.

    Example:
        >>> bolt = FrameShape(type="frame", size_mm=[12, 12, 4], opening_mm=[12, 1.2])
        >>> measure(bolt, "opening_y_mm"), measure(bolt, "radius_mm")
        (1.2, None)
    """
    axes = {"x": 0, "y": 1, "z": 2}
    if isinstance(shape, CylinderShape | AnnulusShape | GearShape) and quantity == "height_mm":
        return shape.height_mm
    if isinstance(shape, CylinderShape) and quantity == "radius_mm":
        return shape.radius_mm
    if isinstance(shape, AnnulusShape) and quantity in ("inner_radius_mm", "outer_radius_mm"):
        return float(getattr(shape, quantity))
    if isinstance(shape, Box | FrameShape) and quantity.startswith("size_"):
        return shape.size_mm[axes[quantity[5]]]
    if isinstance(shape, FrameShape) and quantity.startswith("opening_") and quantity[8] in "xy":
        return shape.opening_mm[axes[quantity[8]]]
    if isinstance(shape, GearShape):
        values = {
            "module_mm": shape.module_mm,
            "teeth": float(shape.teeth),
            "pitch_radius_mm": shape.module_mm * shape.teeth / 2,
            "bore_radius_mm": shape.bore_radius_mm,
        }
        return values.get(quantity)
    return None


def _half_extents(shape: object) -> tuple[float, float, float] | None:
    """Half the size of a parametric shape's bounding box in its own frame."""
    if isinstance(shape, Box | FrameShape):
        x, y, z = shape.size_mm
        return x / 2, y / 2, z / 2
    if isinstance(shape, CylinderShape | AnnulusShape | GearShape):
        radius = (
            shape.radius_mm
            if isinstance(shape, CylinderShape)
            else shape.outer_radius_mm
            if isinstance(shape, AnnulusShape)
            else shape.module_mm * (shape.teeth / 2 + 1)
        )
        return radius, radius, shape.height_mm / 2
    return None


def measure_object(obj: SceneObject, quantity: str) -> float | None:
    """:func:`measure` of the object's shape, and ``top_z_mm``: the highest z of the shape's
    bounding box in the task frame, its pose applied (exact for an upright prism).

    Example:
        >>> gear = SceneObject(id="g", role="part", pose=Pose(position_mm=[0, 0, -13]),
        ...     shape=GearShape(type="gear", teeth=40, module_mm=1, height_mm=10))
        >>> measure_object(gear, "top_z_mm"), measure_object(gear, "pitch_radius_mm")
        (-8.0, 20.0)
    """
    if quantity != "top_z_mm":
        return measure(obj.shape, quantity)
    half = _half_extents(obj.shape)
    if half is None:
        return None
    a, b = (math.radians(v) for v in obj.pose.rotation_deg[:2])
    # z of R_z R_y R_x applied to a corner: -sin b x + cos b (sin a y + cos a z)
    rows = (-math.sin(b), math.cos(b) * math.sin(a), math.cos(b) * math.cos(a))
    return obj.pose.position_mm[2] + sum(abs(r) * h for r, h in zip(rows, half, strict=True))


Shape = Annotated[
    Box | CylinderShape | AnnulusShape | FrameShape | GearShape | MeshShape,
    Field(discriminator="type"),
]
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
