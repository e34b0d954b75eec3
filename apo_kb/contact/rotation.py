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
    decimal_integer_batch,
    exact_integer_batch,
    exact_integer_rows,
    primitive_integer_batch,
    unit_rows,
)
from apo_kb.tolerance import TOL

__all__ = [
    "RotationAnalysis",
    "Rotations",
    "analyse_rotation",
    "rotation_rate_batch",
    "rotation_rates",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class RotationAnalysis:
    """The rotational part of a contact state."""

    triplet: tuple[int, int, int]
    """``(1,0,0)`` maintaining, ``(0,1,0)`` detaching or ``(0,0,1)`` constraining."""

    signs: NDArray[np.int8]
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
    if exact_normals is None:
        rows, ok = exact_integer_batch(normals[None], TOL.exact_max_rotation)
    else:
        rows, ok = exact_normals[None], np.ones(1, bool)
    rates, eps, exact = rotation_rate_batch(points[None], normals[None], axis, reference, rows, ok)
    return rates[0], float(eps[0]), bool(exact[0])


def rotation_rate_batch(
    points: FloatArray,
    normals: FloatArray,
    axis: FloatArray,
    reference: FloatArray,
    exact_normals: FloatArray,
    normals_exact: BoolArray,
) -> tuple[FloatArray, FloatArray, BoolArray]:
    """:func:`rotation_rates` of ``b`` configurations of ``k`` contacts at once.

    ``points`` and ``normals`` are ``(b, k, 3)``; ``exact_normals`` their
    primitive integer rows (entries at most :attr:`Tolerance.exact_max_rotation`)
    where ``normals_exact``.  Returns ``(b, k)`` rates, ``(b,)`` thresholds and
    exactness.
    """
    b, k = points.shape[:2]
    if k == 0:
        return np.zeros((b, 0)), np.zeros(b), np.ones(b, bool)
    limit = TOL.exact_max_rotation
    exact = normals_exact.copy()
    a = _exact_axis(tuple(axis.tolist()))
    rates = np.zeros((b, k))
    if a is not None and exact.any():
        with_reference = np.concatenate([points, np.broadcast_to(reference, (b, 1, 3))], axis=1)
        scaled, decimal = decimal_integer_batch(with_reference)
        arms, exact = primitive_integer_batch(
            scaled[:, :-1] - scaled[:, -1:], exact & decimal, limit
        )
        rates = np.einsum("bkj,bkj->bk", exact_normals, cross(a[0], arms))
    else:
        exact[:] = False
    if not exact.all():
        arms = points - reference
        size = np.abs(arms).max(axis=(1, 2))
        arms = arms / np.where(size > 0, size, 1.0)[:, None, None]
        unit_axis = unit_rows(axis[None, :])[0]
        float_rates = np.einsum("bkj,bkj->bk", unit_rows(normals), cross(unit_axis, arms))
        rates = np.where(exact[:, None], rates, float_rates)
    return rates, np.where(exact, 0.0, TOL.zero), exact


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
    return Rotations.of(rates[None], np.array([eps]), np.array([exact])).item(0)


@dataclass(frozen=True, eq=False)
class Rotations:
    """The rotational analyses of ``b`` configurations, as arrays (:meth:`item` gives one)."""

    triplets: IntArray
    """``(b, 3)``: the rotational triplet of each configuration."""

    signs: NDArray[np.int8]
    """``(b, k)``: the sign of each ``s_i``."""

    exact: BoolArray
    """``(b,)``: whether the signs were decided in exact arithmetic."""

    @classmethod
    def of(cls, rates: FloatArray, eps: FloatArray, exact: BoolArray) -> Rotations:
        """Classify from ``(b, k)`` rates and their ``(b,)`` thresholds."""
        e = eps[:, None]
        signs = np.where(rates > e, 1, np.where(rates < -e, -1, 0)).astype(np.int8)
        positive, negative = (signs > 0).any(axis=1), (signs < 0).any(axis=1)
        kind = np.where(positive & negative, 2, np.where(positive | negative, 1, 0))
        return cls(np.eye(3, dtype=np.int64)[kind], signs, exact)

    def item(self, index: int) -> RotationAnalysis:
        """The analysis of configuration ``index``."""
        t = self.triplets[index]
        triplet = (int(t[0]), int(t[1]), int(t[2]))
        return RotationAnalysis(triplet, self.signs[index], bool(self.exact[index]))
