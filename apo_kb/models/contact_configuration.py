"""The ``contact-configuration`` file: face contacts between the manipulated object and its
environment, as point, planar and cylindrical contacts."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Discriminator, Field, Tag, model_validator

from apo_kb.limits import LIMITS
from apo_kb.models.common import Id, Model, NonNegative, Positive, Vec3

__all__ = [
    "CONTACT_TAGS",
    "Contact",
    "ContactConfiguration",
    "CylinderContact",
    "CylinderSpec",
    "FaceContact",
    "PointContact",
]


class PointContact(Model):
    """One point contact."""

    point: Vec3
    """A point of the contact patch, in the task frame."""

    normal: Vec3
    """Normal of the environment surface there, pointing towards the manipulated object."""

    label: str | None = None
    """Optional name of the contact (e.g. the paper's ``f1-f1'``)."""


class FaceContact(Model):
    """A planar face contact: the contact polygon and the environment face normal."""

    normal: Vec3
    """Normal of the environment face, pointing towards the manipulated object."""

    polygon: Annotated[list[Vec3], Field(min_length=3)]
    """Vertices of the contact polygon, in order; planar and perpendicular to ``normal``."""

    label: str | None = None
    """Optional name of the contact."""


class CylinderSpec(Model):
    """A cylindrical face contact in one of the paper's three cases."""

    axis_point: Vec3
    """A point on the cylinder axis, at one end of the contact."""

    axis: Vec3
    """Axis direction; the contact extends ``length`` along it from ``axis_point``."""

    radius: Positive
    """Cylinder radius (same unit as the coordinates)."""

    length: NonNegative = 0.0
    """Contact length along the axis; 0 gives one circle of contact points."""

    contact: Literal["none", "half", "full"]
    """The paper's three cases: no contact, half of the surface, all of it."""

    towards: Vec3 | None = None
    """For ``half``: direction from the axis to the middle of the contacted half."""

    arc: Literal["open", "closed"] = "open"
    """For ``half``: ``open`` (shorter than a half circle; both perpendicular translations
    detaching, the paper's reading) or ``closed`` (end points included: one constraining)."""

    surface: Literal["hole", "shaft"] = "hole"
    """``hole``: the environment surrounds the object's cylinder (normals point to the axis);
    ``shaft``: the object surrounds the environment's cylinder (normals point away)."""

    @model_validator(mode="after")
    def _half_needs_towards(self) -> CylinderSpec:
        if self.contact == "half" and self.towards is None:
            raise ValueError("a 'half' contact needs 'towards', the middle of the contacted half")
        return self


class CylinderContact(Model):
    """A cylindrical contact entry."""

    cylinder: CylinderSpec
    """The cylinder and its contact case."""

    label: str | None = None
    """Optional name of the contact."""


def _contact_tag(value: Any) -> str | None:
    if isinstance(value, dict):
        for key in ("cylinder", "polygon"):
            if key in value:
                return f"{key}-contact"
        return "point-contact"
    if isinstance(value, Model):
        return CONTACT_TAGS.get(type(value))
    return None


CONTACT_TAGS: dict[type[Model], str] = {
    PointContact: "point-contact",
    FaceContact: "polygon-contact",
    CylinderContact: "cylinder-contact",
}
"""Union tags of the contact kinds (they appear in pydantic error locations only)."""

Contact = Annotated[
    Annotated[PointContact, Tag("point-contact")]
    | Annotated[FaceContact, Tag("polygon-contact")]
    | Annotated[CylinderContact, Tag("cylinder-contact")],
    Discriminator(_contact_tag),
]
"""A contact: a point (``point``), a planar face (``polygon``) or a cylinder (``cylinder``)."""


class ContactConfiguration(Model):
    """The face contacts of the manipulated object in one contact state."""

    schema_version: Literal[1]
    """Version of this file format."""

    kind: Literal["contact-configuration"]
    """Always ``contact-configuration``."""

    id: Id | None = None
    """Optional snake_case id."""

    title: str | None = None
    """Optional one-line description."""

    description: str | None = None
    """Optional paragraph: what the configuration shows."""

    rotation_axis: Vec3 = [0.0, 0.0, 1.0]
    """Axis of the one allowed rotation; default vertical."""

    reference_point: Vec3 = [0.0, 0.0, 0.0]
    """The manipulated object's reference point, on the rotation axis."""

    contacts: Annotated[list[Contact], Field(max_length=LIMITS.point_contacts)] = []
    """The contacts; an empty list is a free object."""
