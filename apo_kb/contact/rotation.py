"""The rotational DOF triplet about one axis (DESIGN.md section 2).

Rotation by ``w`` about axis ``a`` through the reference point ``o``, with
translation held at zero, moves contact point ``p_i`` by ``w * a × (p_i − o)``;
contact ``i`` allows ``w`` where ``w * s_i >= 0`` with
``s_i = n_i · (a × (p_i − o))``.  All ``s_i`` zero: maintaining ``(1, 0, 0)``;
the non-zero ones of one sign: detaching ``(0, 1, 0)``; both signs:
constraining ``(0, 0, 1)``.

Example:
    >>> import numpy as np
    >>> wall = analyse_rotation(
    ...     np.array([[1.0, -1, 0], [1, 1, 0]]), np.array([[-1.0, 0, 0]] * 2),
    ...     np.array([0.0, 0, 1]), np.zeros(3))
    >>> wall.triplet
    (0, 0, 1)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.vectors import (
    cross,
    decimal_integers,
    exact_integer_rows,
    primitive_integer_rows,
    unit_rows,
)
from apo_kb.tolerance import TOL

__all__ = ["RotationAnalysis", "analyse_rotation", "rotation_rates"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int8]


@dataclass(frozen=True, eq=False)
class RotationAnalysis:
    """The rotational part of a contact state."""

    triplet: tuple[int, int, int]
    """``(1,0,0)`` maintaining, ``(0,1,0)`` detaching or ``(0,0,1)`` constraining."""

    signs: IntArray
    """Per contact, the sign (-1, 0, +1) of ``s_i``: positive rotation detaches it."""

    exact: bool
    """Whether the signs were decided in exact arithmetic."""

    @property
    def kind(self) -> str:
        """``"maintaining"``, ``"detaching"`` or ``"constraining"``."""
        return ("maintaining", "detaching", "constraining")[self.triplet.index(1)]

    @property
    def free_sense(self) -> int:
        """+1 or -1: the sense of the detaching rotation; 0 unless detaching."""
        if self.triplet != (0, 1, 0):
            return 0
        return int(self.signs[self.signs != 0][0])


@lru_cache(maxsize=32)
def _exact_axis(axis: tuple[float, ...]) -> FloatArray | None:
    """Integer form of an axis (cached: configurations usually share one axis)."""
    rows = exact_integer_rows(np.array([axis], dtype=np.float64), TOL.exact_max_rotation)
    if rows is not None:
        rows.flags.writeable = False
    return rows


def rotation_rates(
    points: FloatArray,
    normals: FloatArray,
    axis: FloatArray,
    reference: FloatArray,
    exact_normals: FloatArray | None = None,
) -> tuple[FloatArray, float, bool]:
    """The values ``s_i`` (up to a positive factor each), the zero threshold, and exactness.

    On the exact path (decimal inputs, see :mod:`apo_kb.tolerance`) each factor
    of ``s_i`` is scaled to a primitive integer vector and the threshold is 0.
    Otherwise unit normals and axis are used, lever arms are divided by the
    largest one, and the threshold is :attr:`Tolerance.zero`.  ``exact_normals``
    may pass integer rows of the normals that the caller already has.
    """
    if len(points) == 0:
        return np.zeros(0), 0.0, True
    limit = TOL.exact_max_rotation
    n = exact_normals if exact_normals is not None else exact_integer_rows(normals, limit)
    a = _exact_axis(tuple(axis.tolist())) if n is not None else None
    scaled = (
        decimal_integers(np.concatenate([points, reference[None, :]])) if a is not None else None
    )
    if n is not None and a is not None and scaled is not None:
        arms = primitive_integer_rows(scaled[:-1] - scaled[-1], limit)
        if arms is not None:
            return np.einsum("ij,ij->i", n, cross(a[0], arms)), 0.0, True
    arms = points - reference
    size = float(np.abs(arms).max())
    arms = arms / size if size > 0 else arms
    rates = np.einsum("ij,ij->i", unit_rows(normals), cross(unit_rows(axis[None, :])[0], arms))
    return rates, TOL.zero, False


def analyse_rotation(
    points: FloatArray,
    normals: FloatArray,
    axis: FloatArray,
    reference: FloatArray,
    exact_normals: FloatArray | None = None,
) -> RotationAnalysis:
    """Classify rotation about ``axis`` through ``reference`` under the given contacts.

    Inputs must already be checked (finite, non-zero normals and axis), as
    :func:`apo_kb.contact.analysis.analyse` does.
    """
    rates, eps, exact = rotation_rates(points, normals, axis, reference, exact_normals)
    signs = np.where(rates > eps, 1, np.where(rates < -eps, -1, 0)).astype(np.int8)
    positive, negative = bool((signs > 0).any()), bool((signs < 0).any())
    if positive and negative:
        triplet = (0, 0, 1)
    elif positive or negative:
        triplet = (0, 1, 0)
    else:
        triplet = (1, 0, 0)
    return RotationAnalysis(triplet, signs, exact)
