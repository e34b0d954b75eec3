"""Field types shared by the catalogue models."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from apo_kb.limits import LIMITS

_SHORTEST, _LONGEST = LIMITS.length_mm

__all__ = [
    "Angle",
    "Expression",
    "FiniteFloat",
    "Id",
    "Model",
    "NonNegative",
    "Positive",
    "RefTo",
    "SigmaDeg",
    "SigmaMm",
    "Vec3",
]

FiniteFloat = Annotated[float, Field(ge=-_LONGEST, le=_LONGEST, allow_inf_nan=False)]
"""A finite number of magnitude at most 1e6 (``LIMITS.length_mm``): a coordinate in
millimetres, a parameter bound, a dimension.  NaN and infinities are errors."""

Positive = Annotated[float, Field(ge=_SHORTEST, le=_LONGEST, allow_inf_nan=False)]
"""A length or size in millimetres, or a positive factor: from 1e-6 to 1e6
(``LIMITS.length_mm``)."""

NonNegative = Annotated[float, Field(ge=0, le=_LONGEST, allow_inf_nan=False)]
"""A finite number from 0 to 1e6."""

SigmaMm = Annotated[float, Field(ge=0, le=LIMITS.sigma_mm, allow_inf_nan=False)]
"""A standard deviation of a position in millimetres, from 0 to ``LIMITS.sigma_mm``."""

SigmaDeg = Annotated[float, Field(ge=0, le=LIMITS.sigma_deg, allow_inf_nan=False)]
"""A standard deviation of an angle in degrees, from 0 to ``LIMITS.sigma_deg``."""

Angle = Annotated[float, Field(ge=-360, le=360, allow_inf_nan=False)]
"""An angle in degrees, within ±360."""

Vec3 = Annotated[list[FiniteFloat], Field(min_length=3, max_length=3)]
"""A 3-vector as a list of three finite numbers of magnitude at most 1e6 (a list, not a
tuple, for editors)."""

Id = Annotated[str, Field(pattern=r"^[a-z][a-z0-9_]*$", max_length=80)]
"""An entry id: snake_case, starting with a letter."""


@dataclass(frozen=True)
class RefTo:
    """Marks a string field as a reference to an entry of ``kind``, resolved by id."""

    kind: str


@dataclass(frozen=True)
class ExpressionMark:
    """Marks a string field as an arithmetic expression over the entry's parameters."""


Expression = Annotated[str, ExpressionMark(), Field(min_length=1, max_length=500)]
"""An arithmetic expression over named parameters, e.g. ``"r + 2 * clearance"``."""


class Model(BaseModel):
    """Base of every catalogue model: unknown keys are errors, docstrings document fields."""

    model_config = ConfigDict(
        extra="forbid",
        strict=True,  # YAML gives real types; "1" or true is never a number
        use_attribute_docstrings=True,
        validate_default=False,
        frozen=True,
    )
