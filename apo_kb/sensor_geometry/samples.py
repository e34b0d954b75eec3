"""Where a scan measures a feature: its samples, one per laser plane's crossing of an edge
and several along each crossing of a face (what the planner checks and counts).  Each
kind of feature places its own (:func:`apo_kb.primitives.samples`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Samples", "no_samples", "with_normal"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Samples:
    """Where a scan from one pose measures a feature: one row per sample.

    Every sample lies where one of the scan's laser planes crosses the feature: an edge
    crossing is one edge point; a face's crossing (a segment of a plane's patch, a curve on
    a cylinder) is sampled evenly, each sample standing for its share of the rays there.
    """

    points: FloatArray
    """Sample points on the feature (rows)."""

    normals: FloatArray
    """Surface normal at each sample (for the incidence)."""

    measures: FloatArray
    """Unit direction each sample measures: across a straight edge, radial on a circle or
    cylinder, the normal of a plane."""

    origins: FloatArray
    """Laser origin of the scan line that measures each sample."""

    weight: FloatArray
    """Measured points each sample stands for."""

    def subset(self, keep: NDArray[np.bool_]) -> Samples:
        """The samples where ``keep`` holds."""
        return Samples(
            self.points[keep],
            self.normals[keep],
            self.measures[keep],
            self.origins[keep],
            self.weight[keep],
        )


def with_normal(
    points: FloatArray,
    measures: FloatArray,
    origins: FloatArray,
    normal: FloatArray,
    weight: FloatArray | None = None,
) -> Samples:
    """Samples with one surface normal (weight 1 each unless given)."""
    n = len(points)
    return Samples(
        points.reshape(-1, 3),
        np.tile(normal, (n, 1)),
        measures.reshape(-1, 3),
        origins.reshape(-1, 3),
        np.ones(n) if weight is None else weight,
    )


def no_samples() -> Samples:
    """No samples: the scan does not cross the feature."""
    empty = np.zeros((0, 3))
    return Samples(empty, empty, empty, empty, np.zeros(0))
