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
from apo_kb.contact.vectors import (
    as_directions,
    cross,
    exact_integer_batch,
    pair_indices,
    unit_rows,
)
from apo_kb.tolerance import TOL

__all__ = [
    "Cones",
    "TranslationAnalysis",
    "analyse_checked_normals",
    "analyse_translation",
    "working_normals",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.int64]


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


def working_normals(
    normals: FloatArray, integer_rows: FloatArray | None = None
) -> tuple[FloatArray, FloatArray, BoolArray]:
    """The rows the polynomials are evaluated on, the zero threshold, and exactness.

    ``normals`` is ``(b, k, 3)``: ``b`` configurations of ``k`` contacts each.
    Exact configurations get primitive integer rows and threshold 0; others unit
    rows and :attr:`Tolerance.zero`.  ``integer_rows``, if given, are the
    normals' primitive integer rows (zero where there are none).
    """
    if integer_rows is None:
        rows, exact = exact_integer_batch(normals, TOL.exact_max_translation)
    else:
        rows = integer_rows
        largest = np.abs(rows).max(axis=(1, 2))  # zero only where there are no integer rows
        exact = (largest > 0) & (largest <= TOL.exact_max_translation)
    w = np.where(exact[:, None, None], rows, unit_rows(normals))
    return w, np.where(exact, 0.0, TOL.zero), exact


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
    return Cones.of(n[None]).item(0)


@dataclass(frozen=True, eq=False)
class Cones:
    """The translational analyses of ``b`` configurations of ``k`` contacts each, as arrays.

    One configuration is the case ``b = 1``; :meth:`item` gives the analysis of one.
    """

    triplets: IntArray
    """``(b, 3)``: the triplet of each configuration."""

    implicit: BoolArray
    """``(b, k)``: whether each normal is an implicit equality of its cone."""

    exact: BoolArray
    """``(b,)``: whether each configuration was decided in exact arithmetic."""

    working: FloatArray
    """``(b, k, 3)``: the normals the decisions were made on."""

    rays: FloatArray
    """``(b, r, 3)``: candidate rays; those flagged in :attr:`feasible` generate ``C'``."""

    feasible: BoolArray
    """``(b, r)``: which candidate rays are feasible."""

    @classmethod
    def of(cls, normals: FloatArray, integer_rows: FloatArray | None = None) -> Cones:
        """Analyse ``(b, k, 3)`` checked normals (non-zero, finite).

        ``integer_rows`` may pass their primitive integer rows (zero where there
        are none), as :func:`~apo_kb.contact.vectors.exact_integer_batch` gives.
        """
        b, k = normals.shape[:2]
        if k == 0:
            triplets = np.tile(np.array([3, 0, 0]), (b, 1))
            empty = np.zeros((b, 0), bool)
            return cls(triplets, empty, np.ones(b, bool), normals, np.zeros((b, 0, 3)), empty)
        w, eps, exact = working_normals(normals, integer_rows)
        first, position = _distinct_rows(w)
        if first.all():  # no repeated normal
            triplets, implicit, rays, feasible = _cones(w, eps, None)
            return cls(triplets, implicit, exact, w, rays, feasible)
        # Each configuration's distinct rows first, in order; the rest are masked out.
        counts = first.sum(axis=1)
        width = int(counts.max())
        order = np.argsort(~first, axis=1, kind="stable")[:, :width]
        distinct = np.take_along_axis(w, order[:, :, None], axis=1)
        rows = np.arange(width) < counts[:, None]
        triplets, distinct_implicit, rays, feasible = _cones(distinct, eps, rows)
        implicit = np.take_along_axis(distinct_implicit, position, axis=1)
        return cls(triplets, implicit, exact, w, rays, feasible)

    def item(self, index: int) -> TranslationAnalysis:
        """The analysis of configuration ``index``."""
        t = self.triplets[index]
        return TranslationAnalysis(
            triplet=(int(t[0]), int(t[1]), int(t[2])),
            implicit=self.implicit[index],
            exact=bool(self.exact[index]),
            working_normals=self.working[index],
            feasible_rays=self.rays[index][self.feasible[index]],
        )


def _distinct_rows(w: FloatArray) -> tuple[BoolArray, NDArray[np.intp]]:
    """Per configuration, which rows are the first of their value, and each row's distinct index.

    Equal normals are one constraint, so the cone is computed on the distinct
    rows (in the order they first occur); ``position[b, i]`` is the index of row
    ``i``'s value among them.
    """
    k = w.shape[1]
    same = (w[:, :, None, :] == w[:, None, :, :]).all(axis=3)
    earlier = np.tril(np.ones((k, k), dtype=bool), -1)
    first = ~(same & earlier).any(axis=2)
    origin = np.argmax(same, axis=2)  # the first row with the same value
    position = np.take_along_axis(np.cumsum(first, axis=1) - 1, origin, axis=1)
    return first, position


def _cones(
    w: FloatArray, eps: FloatArray, rows: BoolArray | None
) -> tuple[IntArray, BoolArray, FloatArray, BoolArray]:
    """Triplets, implicit equalities, candidate rays and their feasibility.

    ``rows`` flags the distinct normals (None: all are); the others repeat one
    of them, so they change no product's sign and give no candidate ray.
    """
    rank, crosses, nonzero = _rank_and_crosses(w, eps, rows)
    candidates, valid = _candidates(w, eps, rank, crosses, nonzero, rows)
    rays = np.concatenate([candidates, -candidates], axis=1)
    valid = np.concatenate([valid, valid], axis=1)
    products = w @ rays.transpose(0, 2, 1)
    feasible = (products >= -eps[:, None, None]).all(axis=1) & valid
    on_boundary = np.abs(products) <= eps[:, None, None]
    implicit: BoolArray = np.asarray((on_boundary | ~feasible[:, None, :]).all(axis=2))
    dim_k = _rank_and_crosses(w, eps, implicit if rows is None else implicit & rows)[0]
    triplets = np.stack([3 - rank, rank - dim_k, dim_k], axis=1)
    return triplets, implicit, rays, feasible


def _candidates(
    w: FloatArray,
    eps: FloatArray,
    rank: IntArray,
    crosses: FloatArray,
    nonzero: BoolArray,
    rows: BoolArray | None,
) -> tuple[FloatArray, BoolArray]:
    """Candidate rays of ``C'`` (up to sign) per configuration, and which are real.

    Rank 1: the first normal.  Rank 2: ``w × n_i`` with ``w`` the largest cross
    product (spanning ``L``).  Rank 3: the non-zero pairwise cross products.
    """
    b, k = w.shape[:2]
    pairs = crosses.shape[1]
    candidates = np.zeros((b, max(k, pairs), 3))
    valid = np.zeros((b, max(k, pairs)), bool)
    one, two, three = rank == 1, rank == 2, rank == 3
    candidates[one, 0] = w[one, 0]
    valid[one, 0] = True
    if two.any():
        score = np.where(nonzero[two], np.abs(crosses[two]).max(axis=2), -1.0)
        null_dir = crosses[two][np.arange(int(two.sum())), np.argmax(score, axis=1)]
        spread = cross(null_dir[:, None, :], w[two])
        candidates[two, :k] = _unit_in_float_mode(spread, eps[two])
        valid[two, :k] = True if rows is None else rows[two]
    candidates[three, :pairs] = crosses[three]
    valid[three, :pairs] = nonzero[three]
    return candidates, valid


def _rank_and_crosses(
    vectors: FloatArray, eps: FloatArray, rows: BoolArray | None
) -> tuple[IntArray, FloatArray, BoolArray]:
    """Rank of the rows flagged in ``rows`` (None: all), and their pairwise cross products.

    Per configuration: rank 0 without rows, 1 when every cross product is zero,
    3 when a triple product is non-zero, else 2 — all polynomial sign tests,
    exact on the exact path.  The cross products are zeroed where they are zero
    or involve an unflagged row, and scaled to unit length in float mode.
    """
    first, second = pair_indices(vectors.shape[1])
    crosses = cross(vectors[:, first], vectors[:, second])
    nonzero = np.abs(crosses).max(axis=2, initial=0.0) > eps[:, None]
    if rows is not None:
        nonzero &= rows[:, first] & rows[:, second]
        vectors = np.where(rows[:, :, None], vectors, 0.0)
    crosses = np.where(nonzero[:, :, None], crosses, 0.0)
    crosses = _unit_in_float_mode(crosses, eps)
    triple = (np.abs(vectors @ crosses.transpose(0, 2, 1)) > eps[:, None, None]).any(axis=(1, 2))
    rank = np.where(~nonzero.any(axis=1), 1, np.where(triple, 3, 2))
    if rows is not None:
        rank[~rows.any(axis=1)] = 0
    return rank, crosses, nonzero


def _unit_in_float_mode(vectors: FloatArray, eps: FloatArray) -> FloatArray:
    """``vectors[b]`` scaled to unit rows where configuration ``b`` is in float mode."""
    if not eps.any():
        return vectors
    if eps.all():
        return unit_rows(vectors)
    return np.where(eps[:, None, None] > 0, unit_rows(vectors), vectors)
