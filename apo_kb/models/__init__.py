"""Pydantic models of apo_kb's files: the one source of truth for ``schemas/``."""

from apo_kb.models.contact_configuration import (
    ContactConfiguration,
    CylinderContact,
    CylinderSpec,
    FaceContact,
    PointContact,
)

__all__ = [
    "ContactConfiguration",
    "CylinderContact",
    "CylinderSpec",
    "FaceContact",
    "PointContact",
]
