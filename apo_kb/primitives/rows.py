"""Measurement rows: how a measured direction at a point depends on its object's
displacement in the observed directions and its rotation about the vertical.  The
prediction (one row per passing sample) and the simulated execution (one row per
fitted parameter) use the same rows, so they update the same beliefs."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from apo_kb.sensor_geometry.features import VERTICAL

__all__ = ["direction_rows"]

FloatArray = NDArray[np.float64]


def direction_rows(
    measures: FloatArray, points: FloatArray, q: FloatArray, rotation: bool
) -> FloatArray:
    """One row per measured direction ``m`` at point ``p``: ``[Q m, m · (z × p)]`` (a point
    off the axis sees the rotation as a displacement); ``q``: the observed directions
    (rows), ``rotation``: the rotation about the vertical is an unknown too.

    Example:
        >>> m, p = np.array([[1.0, 0, 0]]), np.array([[0.0, 2, 0]])
        >>> direction_rows(m, p, np.eye(3)[:2], True).tolist()
        [[1.0, 0.0, -2.0]]
    """
    rows = measures @ q.T
    if rotation:
        rows = np.column_stack([rows, np.einsum("ij,ij->i", measures, np.cross(VERTICAL, points))])
    return np.asarray(rows, dtype=np.float64).reshape(len(measures), len(q) + int(rotation))
