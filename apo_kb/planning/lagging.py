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

Which points the fit leaves out depends on the others' errors too: the repeated-median
line turns by up to ``max_turn`` and, through points that scatter by their own errors,
leans towards a point that lags at the end of a long edge (with the screwdriver's slot
wall's seven crossings over 15 mm and one lagging 0.4 to 1.3 mm at the end, the lagging
point lay about 0.17 mm nearer the line than its lag in scans with the bolt turned
alone).  So the points are drawn :data:`LAG_DRAWS` times with their own errors (half the
measured point's noise and the rays' step, each one's variance, as Gaussians; the same
draws for every lag), moved by the lag, and put through the fit's own rule.  The chance
that a point stays, and that enough stay, is then taken relative to the same draws
without a lag, which the prediction does not count elsewhere.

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

from apo_kb.primitives import kind_of
from apo_kb.sensor_geometry.features import PlannedFeature
from apo_kb.sensor_geometry.samples import Samples

__all__ = ["LAG_DRAWS", "LaggingFit"]

FloatArray = NDArray[np.float64]


LAG_DRAWS = 64
"""How many draws of the points' own errors :meth:`LaggingFit.outcomes` takes (seeded:
the same draws at every lag and every call)."""


@dataclass(frozen=True)
class LaggingFit:
    """How one edge's fit treats its passing samples' points when they lag."""

    feature: PlannedFeature
    """The edge feature."""

    passing: Samples
    """Its passing samples, as the prediction measures them."""

    deviation: FloatArray
    """Per sample, the deviation of its point's own error along its measured direction
    (mm)."""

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
        return cls(f, passing, np.sqrt(np.maximum(variances, 0.0)), limit_mm, max_turn)

    def outcomes(self, lags: FloatArray) -> tuple[FloatArray, FloatArray] | None:
        """Per row of ``lags`` (the points' lags along their measured directions): the
        chance that the fit still finds the edge, and each point's chance to stay in it,
        each relative to the same draws without a lag; None where the feature's kind
        leaves no point out by its lag."""
        f, s = self.feature, self.passing
        n = len(s.points)
        if not math.isfinite(self.limit_mm) or not n:
            return None
        own = np.random.default_rng(0).standard_normal((LAG_DRAWS, n)) * self.deviation
        moved = np.concatenate([np.zeros((1, n)), lags])[:, None, :] + own[None]  # lag, draw
        points = s.points[None, None] + moved[..., None] * s.measures[None, None]
        residual = kind_of(f).lag_residuals(f, points.reshape(-1, n, 3), self.max_turn)
        if residual is None:
            return None
        kept = residual.reshape(len(lags) + 1, LAG_DRAWS, n) <= self.limit_mm
        stays = kept.mean(axis=1)
        found = (kept.sum(axis=2) >= f.min_points).mean(axis=1)
        return _relative(found[1:], found[0]), _relative(stays[1:], stays[0])


def _relative(lagging: FloatArray, alone: FloatArray | float) -> FloatArray:
    """``lagging`` over what the draws give without a lag (``alone``), at most one; one
    where those never give it."""
    base = np.broadcast_to(alone, np.shape(lagging))
    ratio = np.divide(lagging, base, out=np.ones(np.shape(lagging)), where=base > 0)
    return np.asarray(np.minimum(ratio, 1.0), dtype=np.float64)
