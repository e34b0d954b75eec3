"""A circular edge: a round hole's rim, a peg's top.

Each laser plane that reaches the circle crosses it at two points; its fit is a circle
of the known radius through the edge points, whose centre gives the feature's
displacement along its measured directions.  A circle's crossings stay on it when its
object moves, so the count of points does not depend on the displacement.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from apo_kb.primitives.base import Edge, Measured, ScanFrame, Seen, centre_measured, inliers
from apo_kb.primitives.fits import fit_circle
from apo_kb.sensor_geometry.features import PlannedFeature
from apo_kb.sensor_geometry.pose import Pose
from apo_kb.sensor_geometry.samples import Samples, no_samples, with_normal
from apo_kb.tolerance import TOL

__all__ = ["CircularEdge"]

FloatArray = NDArray[np.float64]


class CircularEdge(Edge):
    """A circular edge (``circular_edge``) of radius ``size`` about its normal."""

    name = "circular_edge"
    fit_at_centre = True

    def samples(
        self, frame: ScanFrame, p: Pose, window: float, trim: float, margin: float
    ) -> Samples:
        """Two points per laser plane that reaches the circle (one where it only touches)."""
        f, u = frame.feature, frame.across
        a, b = float(u[0] @ frame.plane), float(u[1] @ frame.plane)
        reach = math.hypot(a, b) * f.size
        if reach <= TOL.length:
            return no_samples()
        on = np.abs(frame.offset) <= reach
        spread = np.arccos(frame.offset[on] / reach)
        phi = math.atan2(b, a) + np.concatenate([spread, -spread])
        radial = np.cos(phi)[:, None] * u[0] + np.sin(phi)[:, None] * u[1]
        origins = np.concatenate([p.scan[on], p.scan[on]])
        return with_normal(f.centre + f.size * radial, radial, origins, frame.normal)

    def edge_distance(self, f: PlannedFeature, points: FloatArray) -> FloatArray:
        """Distance from the circle (radially and in height)."""
        height = np.abs(points[:, 2] - f.centre[2])
        radial = np.abs(np.linalg.norm(points[:, :2] - f.centre[:2], axis=1) - f.size)
        return np.asarray(np.hypot(radial, height))

    def measure(self, f: PlannedFeature, seen: Seen, q: FloatArray, rotation: bool) -> Measured:
        """A circle of the known radius through the edge points within the search window
        (and again through those within ``edge_outlier_mm`` of the first circle)."""
        c, edges = f.centre, seen.edges
        chosen = edges[self.edge_distance(f, edges) <= seen.window]
        circle = fit_circle(chosen, f.size, c)
        radial = np.linalg.norm(chosen[:, :2] - circle.centre, axis=1)
        kept = inliers(chosen, np.abs(radial - f.size), seen.edge_outlier_mm)
        circle = circle if kept is None else fit_circle(kept, f.size, c)
        return centre_measured(self, circle, f, q, rotation)
