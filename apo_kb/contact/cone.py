"""The translational DOF triplet: the cone of feasible translations and its subspaces.

Point contact ``i`` with environment normal ``n_i`` allows the translations
``v`` with ``n_i · v >= 0``; together they form the polyhedral cone ``C``.
R^3 splits into (DESIGN.md section 1):

* maintaining ``L = {v : n_i · v = 0 for all i}``;
* constraining ``K = span{n_i : n_i · v = 0 for every v in C}`` (the implicit
  equalities of ``C``);
* detaching ``D = (L + K)^⊥``.

**How it is computed.**  Let ``r`` be the rank of the normals.  The cone is
``C = L ⊕ C'`` with ``C'`` pointed inside ``span{n_i}``; every extreme ray of
``C'`` lies on the boundary of at least ``r - 1`` independent constraints, so
it is, up to sign, one of a small set of candidate rays: ``±n`` (rank 1),
``±(w × n_i)`` with ``w`` spanning ``L`` (rank 2), ``±(n_i × n_j)`` (rank 3).
The feasible candidates generate ``C'``; a normal is an implicit equality
exactly when it is orthogonal to every feasible candidate.  All decisions are
signs of polynomials of degree at most four in the normals, evaluated exactly
for exact inputs (see :mod:`apo_kb.tolerance`).

Example:
    >>> import numpy as np
    >>> slot = analyse_translation(np.array([[1, 0, 0], [-1, 0, 0]]))
    >>> slot.triplet, slot.region
    ((2, 0, 1), 'great circle')
    >>> slot.constraining.tolist()
    [[1.0, 0.0, 0.0]]
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from apo_kb.contact.regions import region_name
from apo_kb.contact.subspace import complement_basis, span_basis
from apo_kb.contact.vectors import as_directions, cross, exact_integer_rows, pair_indices, unit_rows
from apo_kb.tolerance import TOL

__all__ = [
    "TranslationAnalysis",
    "analyse_checked_normals",
    "analyse_translation",
    "working_normals",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class TranslationAnalysis:
    """The translational part of a contact state.

    The triplet and the implicit equalities are computed at once; the three
    orthonormal bases on first access (most callers need only the triplet).
    """

    triplet: tuple[int, int, int]
    """``(dim L, dim D, dim K)``: maintaining, detaching and constraining DOFs."""

    implicit: BoolArray
    """Per contact: whether its normal is an implicit equality of the cone."""

    exact: bool
    """Whether every decision was made in exact arithmetic."""

    working_normals: FloatArray
    """The normals the decisions were made on (integer rows on the exact path)."""

    feasible_rays: FloatArray
    """Rays that, with ``L``, generate the cone of feasible translations."""

    @cached_property
    def unit_normals(self) -> FloatArray:
        """The contact normals, scaled to unit length."""
        return unit_rows(self.working_normals)

    @cached_property
    def generators(self) -> FloatArray:
        """Unit rays that, with ``L``, generate the cone of feasible translations."""
        return unit_rows(self.feasible_rays)

    @property
    def region(self) -> str:
        """Name of the admissible region on the Gaussian sphere."""
        return region_name(self.triplet)

    @cached_property
    def maintaining(self) -> FloatArray:
        """Canonical orthonormal basis (rows) of the maintaining subspace ``L``."""
        dim_l = self.triplet[0]
        return complement_basis(dim_l, span_basis(self.unit_normals, 3 - dim_l))

    @cached_property
    def constraining(self) -> FloatArray:
        """Canonical orthonormal basis (rows) of the constraining subspace ``K``."""
        return span_basis(self.unit_normals[self.implicit], self.triplet[2])

    @cached_property
    def detaching(self) -> FloatArray:
        """Canonical orthonormal basis (rows) of the detaching subspace ``D``."""
        return complement_basis(self.triplet[1], self.maintaining, self.constraining)


def working_normals(normals: FloatArray) -> tuple[FloatArray, float, bool]:
    """The rows the polynomials are evaluated on, the zero threshold, and exactness.

    Exact inputs give primitive integer rows and threshold 0; others give unit
    rows and :attr:`Tolerance.zero`.
    """
    exact = exact_integer_rows(normals, TOL.exact_max_translation)
    if exact is not None:
        return exact, 0.0, True
    return unit_rows(normals), TOL.zero, False


def _nonzero_rows(vectors: FloatArray, eps: float) -> BoolArray:
    return np.asarray(np.abs(vectors).max(axis=1) > eps) if vectors.size else np.zeros(0, bool)


def analyse_translation(normals: ArrayLike) -> TranslationAnalysis:
    """Compute the DOF triplet and the three subspaces of a set of contact normals.

    Args:
        normals: ``(k, 3)`` environment normals, pointing towards the manipulated
            object.  Their lengths do not matter; an empty list means no contact.

    Returns:
        The triplet, the canonical orthonormal bases of ``L``, ``D`` and ``K``,
        and which normals are implicit equalities.

    Raises:
        DegenerateGeometryError: when a normal is zero or not finite.
    """
    return analyse_checked_normals(as_directions(normals))


def analyse_checked_normals(n: FloatArray) -> TranslationAnalysis:
    """:func:`analyse_translation` for normals already checked by :func:`as_directions`."""
    k = len(n)
    if k == 0:
        return TranslationAnalysis((3, 0, 0), np.zeros(0, bool), True, n, np.zeros((0, 3)))
    w, eps, exact = working_normals(n)

    rank, crosses = _rank_and_crosses(w, eps)
    if rank == 1:
        candidates = w[:1]
    elif rank == 2:
        null_dir = crosses[int(np.argmax(np.abs(crosses).max(axis=1)))]
        candidates = cross(null_dir, w)
        if eps:
            candidates = unit_rows(candidates)
    else:
        candidates = crosses
    rays = np.concatenate([candidates, -candidates])
    products = w @ rays.T
    feasible = (products >= -eps).all(axis=0)
    implicit = (np.abs(products[:, feasible]) <= eps).all(axis=1)
    dim_k = _rank_and_crosses(w[implicit], eps)[0]
    dim_l = 3 - rank
    dim_d = 3 - dim_l - dim_k

    return TranslationAnalysis(
        triplet=(dim_l, dim_d, dim_k),
        implicit=implicit,
        exact=exact,
        working_normals=w,
        feasible_rays=rays[feasible],
    )


def _rank_and_crosses(vectors: FloatArray, eps: float) -> tuple[int, FloatArray]:
    """Rank of non-zero rows, and their non-zero pairwise cross products (unit in float mode).

    Rank 1 needs one row; rank 2 a non-zero cross product; rank 3 a non-zero
    triple product: all polynomial sign tests, exact on the exact path.
    """
    if len(vectors) == 0:
        return 0, np.zeros((0, 3))
    a, b = pair_indices(len(vectors))
    crosses = cross(vectors[a], vectors[b])
    crosses = crosses[_nonzero_rows(crosses, eps)]
    if len(crosses) == 0:
        return 1, crosses
    if eps:
        crosses = unit_rows(crosses)
    return (3 if (np.abs(vectors @ crosses.T) > eps).any() else 2), crosses
