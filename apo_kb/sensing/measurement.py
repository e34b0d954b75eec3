"""What measuring a feature from one scan needs besides its fit: how far a point may be off
(to leave another surface's points out) and the noise of several fits together.  Each
kind of feature fits itself (:meth:`apo_kb.primitives.base.Primitive.measure`)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from apo_kb.models.sensor import Noise

__all__ = ["OUTLIER_SIGMAS", "point_sigma"]

FloatArray = NDArray[np.float64]

OUTLIER_SIGMAS = 3.0
"""A face's point this many noise deviations off the median level is not the face's."""


def point_sigma(noise: Noise, spacing_mm: float) -> float:
    """A measured point's deviation in any direction, at most: the noise, and for an edge
    point where the edge falls between two rays ``spacing_mm`` apart (0 for a face)."""
    return math.sqrt(noise.sigma_range_mm**2 + noise.sigma_lateral_mm**2 + spacing_mm**2 / 12)
