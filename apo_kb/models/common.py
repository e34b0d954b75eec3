"""Field types shared by the catalogue models."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["Id", "Model", "Vec3"]

FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]

Vec3 = Annotated[list[FiniteFloat], Field(min_length=3, max_length=3)]
"""A 3-vector as a list of three finite numbers (a list, not a tuple, for editors)."""

Id = Annotated[str, Field(pattern=r"^[a-z][a-z0-9_]*$", max_length=80)]
"""An entry id: snake_case, starting with a letter."""


class Model(BaseModel):
    """Base of every catalogue model: unknown keys are errors, docstrings document fields."""

    model_config = ConfigDict(
        extra="forbid",
        strict=True,  # YAML gives real types; "1" or true is never a number
        use_attribute_docstrings=True,
        validate_default=False,
        frozen=True,
    )
