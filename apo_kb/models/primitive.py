"""The ``sensing-primitive`` file: abstract sensing procedures, one per feature kind."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from apo_kb.models.common import Id, Model, RefTo
from apo_kb.models.envelope import Entry
from apo_kb.models.features import FeatureKind, Measures

__all__ = ["SensingPrimitive", "SensingPrimitives"]


class SensingPrimitive(Entry):
    """A sensing primitive (the paper's section 3.1): a feature kind and what it measures."""

    feature: FeatureKind
    """The kind of feature the primitive observes."""

    sensors: Annotated[list[Annotated[Id, RefTo("sensor")]], Field(min_length=1)]
    """Sensors that can carry out the primitive (each must observe ``feature``)."""

    measures: Measures
    """Which directions the primitive measures, as a function of the feature's geometry."""

    min_points: Annotated[int, Field(ge=2, le=100_000)] = 2
    """Fewest measured points (or edge points) the primitive needs for a fit."""


class SensingPrimitives(Model):
    """A file of sensing primitives."""

    schema_version: Literal[1]
    """Version of this file format."""

    kind: Literal["sensing-primitive"]
    """Always ``sensing-primitive``."""

    entries: list[SensingPrimitive]
    """The primitives."""
