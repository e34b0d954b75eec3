"""Linear subspaces of R^3 as canonical orthonormal bases, and exact rank.

A subspace is given by an orthonormal basis, one row per basis vector.  The
basis is *canonical*: the projections of the coordinate axes x, y, z are taken
greedily (largest remaining component first, ties to the earlier axis) and
orthonormalised, so an axis-aligned subspace gets an axis-aligned basis and the
same subspace always gets the same rows.

Example:
    >>> import numpy as np
    >>> span_basis(np.array([[0.0, 0.0, 5.0], [0.0, 2.0, 2.0]]), 2).tolist()
    [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from fractions import Fraction

import numpy as np
from numpy.typing import NDArray

from apo_kb.tolerance import TOL

__all__ = [
    "canonical_basis",
    "complement_basis",
    "exact_rank",
    "exact_row_space",
    "float_rank",
    "projector",
    "span_basis",
]

FloatArray = NDArray[np.float64]
_EYE = np.eye(3)


def projector(basis: FloatArray) -> FloatArray:
    """Orthogonal projector onto the span of the orthonormal rows of ``basis``."""
    return basis.T @ basis if basis.size else np.zeros((3, 3))


def canonical_basis(proj: FloatArray, dim: int) -> FloatArray:
    """Canonical orthonormal basis (``dim`` rows) of the range of projector ``proj``."""
    rows: list[FloatArray] = []
    for _ in range(dim):
        residuals = proj @ _EYE  # column j: projection of axis j
        for row in rows:
            residuals = residuals - np.outer(row, row @ residuals)
        norms = np.linalg.norm(residuals, axis=0)
        best = int(np.argmax(norms >= norms.max() * (1.0 - TOL.round_off)))
        vector = residuals[:, best] / norms[best]
        rows.append(vector)
    basis = np.array(rows).reshape(dim, 3)
    basis[np.abs(basis) <= TOL.round_off] = 0.0
    return basis + 0.0  # turns -0.0 into 0.0


def span_basis(vectors: FloatArray, dim: int) -> FloatArray:
    """Canonical orthonormal basis of the span of ``vectors``, whose dimension is ``dim``.

    The dimension is decided by the caller (exactly, where it can be); this
    function only builds the basis of that dimension.
    """
    if dim == 0 or vectors.size == 0:
        return np.zeros((0, 3))
    _, _, vt = np.linalg.svd(vectors)
    top = vt[:dim]
    return canonical_basis(projector(top), dim)


def complement_basis(dim: int, *bases: FloatArray) -> FloatArray:
    """Canonical orthonormal basis of the orthogonal complement of the given bases.

    ``bases`` must be mutually orthogonal orthonormal bases; ``dim`` is the
    dimension of the complement.
    """
    if dim == 0:
        return np.zeros((0, 3))
    proj = np.eye(3)
    for basis in bases:
        proj = proj - projector(basis)
    return canonical_basis(proj, dim)


def exact_rank(matrix: FloatArray) -> int:
    """Rank of an integer-valued matrix, exactly (fraction-free Bareiss elimination on ints).

    Example:
        >>> exact_rank(np.array([[1.0, 2.0], [2.0, 4.0]]))
        1
    """
    rows = [[int(v) for v in row] for row in matrix.tolist()]
    ncols = len(rows[0]) if rows else 0
    rank, previous = 0, 1
    for col in range(ncols):
        pivot = next((r for r in range(rank, len(rows)) if rows[r][col] != 0), None)
        if pivot is None:
            continue
        rows[rank], rows[pivot] = rows[pivot], rows[rank]
        top = rows[rank]
        for r in range(rank + 1, len(rows)):
            row = rows[r]
            rows[r] = [(top[col] * row[j] - row[col] * top[j]) // previous for j in range(ncols)]
        previous = top[col]
        rank += 1
    return rank


def exact_row_space(rows: Iterable[Sequence[float]]) -> tuple[tuple[Fraction, ...], ...]:
    """The row space of integer-valued rows, as its reduced row echelon form (exact).

    Two sets of rows span the same subspace exactly when their forms are equal,
    so the form is a key for the subspace.

    Example:
        >>> exact_row_space([[2, 0, 0], [0, 0, 3]]) == exact_row_space([[1, 0, 1], [1, 0, 0]])
        True
        >>> len(exact_row_space([[1, 2, 3], [2, 4, 6]]))
        1
    """
    matrix = [[Fraction(int(v)) for v in row] for row in rows]
    ncols = len(matrix[0]) if matrix else 0
    rank = 0
    for col in range(ncols):
        pivot = next((r for r in range(rank, len(matrix)) if matrix[r][col] != 0), None)
        if pivot is None:
            continue
        matrix[rank], matrix[pivot] = matrix[pivot], matrix[rank]
        lead = matrix[rank][col]
        matrix[rank] = [v / lead for v in matrix[rank]]
        for r in range(len(matrix)):
            if r != rank and matrix[r][col] != 0:
                factor = matrix[r][col]
                matrix[r] = [v - factor * p for v, p in zip(matrix[r], matrix[rank], strict=True)]
        rank += 1
    return tuple(tuple(row) for row in matrix[:rank])


def float_rank(matrix: FloatArray) -> int:
    """Numerical rank: singular values above :attr:`Tolerance.zero` times the largest."""
    if matrix.size == 0:
        return 0
    singular = np.linalg.svd(matrix, compute_uv=False)
    if singular[0] == 0.0:
        return 0
    return int((singular > TOL.zero * singular[0]).sum())
