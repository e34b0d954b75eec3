"""Checked 3-vectors, and the exact integer form of decimal directions.

Every contact question is decided by the sign of a polynomial in the input
coordinates (see :mod:`apo_kb.tolerance`).  This module turns user vectors into
the arrays those polynomials are evaluated on.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from apo_kb.exceptions import ApoKbError
from apo_kb.tolerance import TOL

__all__ = [
    "DegenerateGeometryError",
    "as_directions",
    "as_points",
    "cross",
    "decimal_integer_batch",
    "decimal_integers",
    "exact_integer_batch",
    "exact_integer_rows",
    "pair_indices",
    "primitive_integer_batch",
    "primitive_integer_rows",
    "shaped_rows",
    "unit_rows",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

# Largest magnitude whose product with the decimal scale is still an exact integer in float64.
_MAX_EXACT_MAGNITUDE = 2.0**52 / TOL.decimal_scale


class DegenerateGeometryError(ApoKbError, ValueError):
    """Geometry that has no meaning: a zero or non-finite vector, coincident points, ...

    Attributes:
        code: The diagnostic code's second part (``zero-vector``, ``non-finite``,
            ``coincident-points``, ``collinear``, ``non-planar``, ``parallel``,
            ``bad-size``), so loaders can report it as ``geometry/<code>``.
        field: Name of the offending input (``normal``, ``polygon``, ...), if known.
        index: Position of the offending item in its list, when there is one.
    """

    def __init__(
        self,
        message: str,
        index: int | None = None,
        *,
        code: str = "zero-vector",
        field: str | None = None,
    ) -> None:
        super().__init__(message)
        self.index = index
        self.code = code
        self.field = field


def _as_rows(values: ArrayLike | Sequence[Sequence[float]], what: str) -> FloatArray:
    array = shaped_rows(values, what)
    if not np.isfinite(array).all():  # the common case costs one reduction
        finite = np.asarray(np.isfinite(array).all(axis=1))
        _reject_first(array, ~finite, what, "non-finite", "is not finite")
    return array


def shaped_rows(values: ArrayLike | Sequence[Sequence[float]], what: str) -> FloatArray:
    """``values`` as a ``(k, 3)`` float array (one 3-vector is one row), not yet checked for
    finiteness.

    Raises:
        DegenerateGeometryError: when ``values`` are not numbers or not 3-vectors.
    """
    try:
        array = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise DegenerateGeometryError(
            f"{what}s must be numbers: {error}", code="non-finite", field=what
        ) from error
    if array.size == 0:
        return np.zeros((0, 3))
    if array.ndim == 1:
        array = array.reshape(1, -1)
    if array.ndim != 2 or array.shape[1] != 3:
        raise DegenerateGeometryError(
            f"{what}s must be 3-vectors, got shape {array.shape}", code="non-finite", field=what
        )
    return array


def _reject_first(
    array: FloatArray, bad: NDArray[np.bool_], what: str, code: str, problem: str
) -> None:
    """Raise for the first row flagged in ``bad``, if any."""
    if bad.any():
        index = int(np.argmax(bad))
        raise DegenerateGeometryError(
            f"{what} {index} {problem}: {array[index].tolist()}", index, code=code, field=what
        )


def as_points(values: ArrayLike, what: str = "point") -> FloatArray:
    """Return ``values`` as a ``(k, 3)`` float array of finite points.

    Raises:
        DegenerateGeometryError: when a row is not a finite 3-vector.

    Example:
        >>> as_points([[0, 0, 1]]).shape
        (1, 3)
    """
    return _as_rows(values, what)


def as_directions(values: ArrayLike, what: str = "normal") -> FloatArray:
    """Return ``values`` as a ``(k, 3)`` float array of finite, non-zero directions.

    A direction shorter than :attr:`~apo_kb.tolerance.Tolerance.length` is zero.

    Raises:
        DegenerateGeometryError: when a row is not finite or is (nearly) zero.

    Example:
        >>> as_directions([[0, 0, 2]]).tolist()
        [[0.0, 0.0, 2.0]]
    """
    array = _as_rows(values, what)
    norms = np.sqrt(np.einsum("ij,ij->i", array, array))
    _reject_first(array, norms <= TOL.length, what, "zero-vector", "is a zero vector")
    return array


@lru_cache(maxsize=64)
def pair_indices(count: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Indices ``(i, j)`` of all pairs ``i < j`` of ``count`` items (cached).

    Example:
        >>> [a.tolist() for a in pair_indices(3)]
        [[0, 0, 1], [1, 2, 2]]
    """
    first, second = np.triu_indices(count, 1)
    first.flags.writeable = False
    second.flags.writeable = False
    return first, second


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product of 3-vectors along the last axis, with broadcasting (a lean np.cross).

    Example:
        >>> cross(np.array([1.0, 0, 0]), np.array([0.0, 1, 0])).tolist()
        [0.0, 0.0, 1.0]
    """
    result: FloatArray = a[..., _NEXT] * b[..., _AFTER] - a[..., _AFTER] * b[..., _NEXT]
    return result


_NEXT = np.array([1, 2, 0])
_AFTER = np.array([2, 0, 1])


def unit_rows(array: FloatArray) -> FloatArray:
    """Scale each non-zero row (last axis) to unit length (zero rows stay zero).

    The result does not depend on the memory layout of ``array`` (C or Fortran order).

    Example:
        >>> unit_rows(np.array([[3.0, 4.0, 0.0]])).tolist()
        [[0.6, 0.8, 0.0]]
    """
    array = np.ascontiguousarray(array)  # einsum's rounding depends on the memory layout
    norms = np.sqrt(np.einsum("...j,...j->...", array, array))[..., None]
    unit: FloatArray = np.divide(array, norms, out=np.zeros_like(array), where=norms > 0)
    return unit


def decimal_integers(array: FloatArray) -> FloatArray | None:
    """``array`` times :attr:`Tolerance.decimal_scale` when that is exactly integer, else None.

    Example:
        >>> decimal_integers(np.array([0.25, -3.0])).tolist()
        [250000.0, -3000000.0]
    """
    scaled, ok = decimal_integer_batch(array[None])
    return scaled[0] if ok[0] else None


def decimal_integer_batch(array: FloatArray) -> tuple[FloatArray, BoolArray]:
    """:func:`decimal_integers` of each ``array[b]`` at once: the scaled array, and which are exact.

    Example:
        >>> scaled, ok = decimal_integer_batch(np.array([[0.25], [1e-7]]))
        >>> ok.tolist()
        [True, False]
    """
    flat = array.reshape(len(array), -1)
    small = np.abs(flat).max(axis=1, initial=0.0) < _MAX_EXACT_MAGNITUDE
    scaled = array * TOL.decimal_scale
    flat_scaled = scaled.reshape(len(array), -1)
    ok: BoolArray = small & (flat_scaled == np.rint(flat_scaled)).all(axis=1)
    return scaled, ok


def exact_integer_rows(array: FloatArray, max_entry: int) -> FloatArray | None:
    """Positive multiples of each row with small integer entries, or None.

    Each row is read as a decimal (at most six digits after the point), scaled
    by a positive factor to a primitive integer vector (greatest common divisor
    one), and returned as integer-valued float64.  When any row is not such a
    decimal, or an entry of a primitive row exceeds ``max_entry``, there is no
    exact form and the result is None.  Zero rows stay zero.

    Example:
        >>> exact_integer_rows(np.array([[0.6, 0.8, 0.0], [0.0, 0.0, -2.5]]), 4096).tolist()
        [[3.0, 4.0, 0.0], [0.0, 0.0, -1.0]]
    """
    rows, ok = exact_integer_batch(array[None], max_entry)
    return rows[0] if ok[0] else None


def exact_integer_batch(array: FloatArray, max_entry: int) -> tuple[FloatArray, BoolArray]:
    """:func:`exact_integer_rows` of each ``array[b]`` (rows on the last axis) at once.

    Returns the primitive integer rows (zero where ``array[b]`` has no exact
    form) and, per ``b``, whether it has one.
    """
    scaled, ok = decimal_integer_batch(array)
    return primitive_integer_batch(scaled, ok, max_entry)


def primitive_integer_rows(integers: FloatArray, max_entry: int) -> FloatArray | None:
    """Divide each integer-valued row by the gcd of its entries; None if an entry exceeds max_entry.

    Example:
        >>> primitive_integer_rows(np.array([[4.0, -6.0, 0.0]]), 10).tolist()
        [[2.0, -3.0, 0.0]]
    """
    rows, ok = primitive_integer_batch(integers[None], np.ones(1, bool), max_entry)
    return rows[0] if ok[0] else None


def primitive_integer_batch(
    integers: FloatArray, ok: BoolArray, max_entry: int
) -> tuple[FloatArray, BoolArray]:
    """:func:`primitive_integer_rows` of each ``integers[b]`` for which ``ok[b]``, at once.

    Entries ``b`` that are not ``ok`` (not integer-valued) come back as zeros, not ok.
    """
    mask = ok.reshape((-1,) + (1,) * (integers.ndim - 1))
    values = np.where(mask, integers, 0.0).astype(np.int64)
    divisor = np.gcd.reduce(np.abs(values), axis=-1)
    divisor[divisor == 0] = 1
    values //= divisor[..., None]
    flat = np.abs(values).reshape(len(values), -1)
    within: BoolArray = ok & (flat.max(axis=1, initial=0) <= max_entry)
    return values.astype(np.float64), within
