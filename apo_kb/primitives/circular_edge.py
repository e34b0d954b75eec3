"""A circular edge: a round hole's rim, a peg's top.

Each laser plane that reaches the circle crosses it at two points; its fit is a circle
of the known radius through the edge points, whose centre gives the feature's
displacement along its measured directions.  A circle's crossings stay on it when its
object moves, so the count of points does not depend on the displacement, except on a
plane near a tangent, which the displacement may take off the circle
(:meth:`CircularEdge.presence`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from apo_kb.primitives.base import (
    Edge,
    LineMargin,
    Measured,
    ScanFrame,
    Seen,
    centre_measured,
    enough_for,
    inliers,
)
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
    is_round = True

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
        lines = np.concatenate([np.flatnonzero(on), np.flatnonzero(on)])
        return with_normal(f.centre + f.size * radial, radial, lines, p.rays_from, frame.normal)

    def line_margins(self, f: PlannedFeature, passing: Samples) -> dict[int, LineMargin]:
        """Per laser plane that crosses the circle twice, how far the circle's centre may
        move before the plane no longer crosses it (which gives
        :meth:`~apo_kb.primitives.base.Primitive.presence`).

        A plane crosses the circle where the circle's centre is less than the radius from
        the plane's line in the circle's plane.  The two crossings of one plane at ``p₁``,
        ``p₂`` lie at ``±σ`` about the direction ``u`` from the centre to that line,
        which is ``R cos σ`` away; the plane's normal ``n`` lies in the span of ``u`` and
        the circle's normal, and moving the centre by ``δ`` moves the line's distance by
        ``−n·δ / (n·u)``.  So the plane still crosses while the centre's move along
        ``−g``, ``g = n / (n · u)``, stays below ``R (1 − cos σ)``: with probability
        ``Φ(R (1 − cos σ) / s)``, ``s²`` its variance under the object's errors (per
        horizontal axis, vertical, and the rotation about the vertical at the centre).
        On the bundled peg's hole, the plane 0.05 mm from the rim's tangent lost both its
        crossings in 30 % of 300 simulated trials (the hole's σ is 0.08 mm); this gives
        27 %.

        Example:
            >>> from types import SimpleNamespace as S
            >>> f = S(centre=np.zeros(3), size=5.0)
            >>> s = S(points=np.array([[3.0, 4.0, 0], [-3.0, 4.0, 0]]),
            ...       origins=np.array([[0.0, 4.0, 100], [0.0, 4.0, 100]]), line=np.array([0, 0]))
            >>> CircularEdge().presence(f, s, (0.5, 0.0, 0.0)).round(3).tolist()
            [0.977, 0.977]
        """
        out: dict[int, LineMargin] = {}
        line = passing.line
        for k in np.unique(line):
            pair = np.flatnonzero(line == k)
            if len(pair) != 2:
                continue
            radial = (passing.points[pair] - f.centre) / f.size
            towards = radial.sum(axis=0)
            if np.linalg.norm(towards) <= TOL.length:
                continue  # a plane through the centre: a displacement cannot take it off
            u = towards / np.linalg.norm(towards)
            origin = passing.origins[pair[0]]
            normal = np.cross(passing.points[pair[0]] - origin, passing.points[pair[1]] - origin)
            normal /= max(float(np.linalg.norm(normal)), TOL.length)
            facing = float(normal @ u)
            if abs(facing) <= TOL.zero:
                continue
            margin = f.size * (1.0 - float(np.clip(radial[0] @ u, -1.0, 1.0)))
            out[int(k)] = LineMargin(-normal / facing, f.centre.copy(), margin)
        return out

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
        circle = fit_circle(enough_for(f, chosen, "circle"), f.size, c, seen.floor)
        radial = np.linalg.norm(chosen[:, :2] - circle.centre, axis=1)
        kept = inliers(chosen, np.abs(radial - f.size), seen.edge_outlier_mm)
        circle = circle if kept is None else fit_circle(kept, f.size, c, seen.floor)
        return centre_measured(self, circle, f, q, rotation)
