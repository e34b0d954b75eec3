"""A straightforward linear-programming formulation of the translational triplet.

This is the formulation a user would write first, kept as an independent
reference: tests compare the engine against it, and the benchmark uses it as
its baseline.  It needs scipy (a development dependency), imported on call.

* ``dim L = 3 - rank(N)`` (numerical rank by SVD);
* normal ``i`` is an implicit equality when the LP
  ``max n_i · v  s.t.  N v >= 0, -1 <= v <= 1`` has optimum 0 (one LP per normal,
  HiGHS);
* ``dim K`` is the rank of the implicit normals; ``dim D = 3 - dim L - dim K``.

Example:
    >>> lp_triplet([[1, 0, 0], [-1, 0, 0]])
    (2, 0, 1)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from apo_kb.contact.subspace import float_rank
from apo_kb.contact.vectors import unit_rows
from apo_kb.tolerance import TOL

__all__ = ["lp_triplet"]


def lp_triplet(normals: ArrayLike) -> tuple[int, int, int]:
    """The translational triplet by one LP per normal (scipy's HiGHS)."""
    from scipy.optimize import linprog

    n = unit_rows(np.asarray(normals, dtype=np.float64).reshape(-1, 3))
    if len(n) == 0:
        return (3, 0, 0)
    dim_l = 3 - float_rank(n)
    implicit = []
    for row in n:
        result = linprog(-row, A_ub=-n, b_ub=np.zeros(len(n)), bounds=[(-1, 1)] * 3, method="highs")
        if result.fun is None:  # cannot happen: v = 0 is always feasible and the box bounds it
            raise RuntimeError(f"HiGHS found no optimum: {result.message}")
        implicit.append(-result.fun <= TOL.lp_feasibility)
    dim_k = float_rank(n[np.array(implicit)]) if any(implicit) else 0
    return (dim_l, 3 - dim_l - dim_k, dim_k)
