"""Lagging edge points that an edge's fit leaves out.

Where another object's shadow covers an edge point, the scan shows the shadow's boundary,
which stays where it was while the edge moves on: the point lags the edge
(:func:`~apo_kb.planning.evaluation.predict` integrates that lag over the objects'
relative displacement).  A straight edge's fit keeps only the points within
``edge_outlier_mm`` of its points' repeated-median line
(:meth:`~apo_kb.primitives.straight_edge.StraightEdge.measure`), so a point that lags by
more than that is left out, or, where the lagging points are the majority, the others
are; with fewer than ``min_points`` left the edge is not found and the observation fails.
A lag within the limit stays in the fit and moves the estimate.

Each point's distance from that line is its lag's
(:meth:`~apo_kb.primitives.base.Primitive.lag_residuals`) plus its own error: half its
measured point's noise and the rays' step, uniform (the module docs of
:mod:`~apo_kb.planning.evaluation`), less the line's share of it, which for a line through
``n`` points leaves ``n / (n − 1)`` of a point's variance.  The chance that a point is
left out is that of its distance passing the limit less that of its own error alone
(which a point that lags nowhere has too, and which the prediction does not count
elsewhere), and the points are left out independently.

Until 2026-12-25 a lagging point was always taken to stay in the fit: on the laser's
gears, whose fixed gear's flank has just the three crossings its fit needs and two of
them lie 0.04 mm from the other gear's shadow, 2 % to 5 % of the simulated first fits
failed where the plan counted none (cause 49 in docs/calibration.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

from apo_kb.primitives import kind_of
from apo_kb.primitives.counts import at_least
from apo_kb.sensor_geometry.features import PlannedFeature
from apo_kb.sensor_geometry.samples import Samples
from apo_kb.tolerance import TOL

__all__ = ["LaggingFit"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class LaggingFit:
    """How one edge's fit treats its passing samples' points when they lag."""

    feature: PlannedFeature
    """The edge feature."""

    passing: Samples
    """Its passing samples, as the prediction measures them."""

    deviation: FloatArray
    """Per sample, the deviation of its point's distance from the fit's line by its own
    error (mm)."""

    limit_mm: float
    """How far from the line a point may lie and stay in the fit (the trial's
    ``edge_outlier_mm``)."""

    max_turn: float
    """How far the fit's line may turn from the edge's direction (rad; the trial's turn
    limit for the feature's object)."""

    @classmethod
    def of(
        cls,
        f: PlannedFeature,
        passing: Samples,
        variances: FloatArray,
        limit_mm: float,
        max_turn: float,
    ) -> LaggingFit:
        """``f``'s fit over ``passing``, whose points' own errors have ``variances``."""
        n = len(passing.points)
        share = n / (n - 1) if n > 1 else 1.0
        return cls(f, passing, np.sqrt(np.maximum(variances, 0.0) * share), limit_mm, max_turn)

    def outcomes(self, lags: FloatArray) -> tuple[FloatArray, FloatArray] | None:
        """Per row of ``lags`` (the points' lags along their measured directions): the
        chance that the fit still finds the edge, and each point's chance to stay in it;
        None where the feature's kind leaves no point out by its lag."""
        f = self.feature
        residual = kind_of(f).lag_residuals(f, self.passing, lags, self.max_turn)
        if residual is None or not math.isfinite(self.limit_mm):
            return None
        sigma = np.maximum(self.deviation, TOL.length)[None, :]

        def beyond(distance: FloatArray) -> FloatArray:
            return np.asarray(
                ndtr((distance - self.limit_mm) / sigma) + ndtr((-distance - self.limit_mm) / sigma)
            )

        out = np.clip(beyond(residual) - beyond(np.zeros_like(residual)), 0.0, 1.0)
        stays = 1.0 - out
        found = np.array([at_least(row, f.min_points) for row in stays])
        return found, stays
