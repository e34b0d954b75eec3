"""A straight edge: where a face ends along a line (a hole's rim, a block's side).

The scan's laser planes cross it at one point each; its fit is a line through the edge
points across the lines, which gives the edge's offset across it and, when the template
says so, its direction's angle about the vertical.

**The object's displacement** moves where the planes cross it.  A straight edge is where
its object is, which is off by its position error (and rotation error, at the edge's
distance from the axis).  A laser plane with normal ``n`` crosses an edge of direction
``d`` displaced by ``δ`` at ``t − (δ · n) / (d · n)`` along it.  A crossing near an end
of a short edge falls off it when the edge moves, so the count of points is integrated,
exactly, over that Gaussian shift (:meth:`StraightEdge.enough`).  Without it a pose
whose feature had exactly its ``min_points`` was predicted as if the fit could not
fail: on a generated gear's flanks (three crossings of a 0.76 mm edge), predicted
0.934, every one of 20 simulated trials failed its fit (19 with two points, one with
one).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numpy.typing import NDArray

from apo_kb.primitives.base import Edge, Errors, Measured, ScanFrame, Seen, enough_for
from apo_kb.primitives.counts import normal_cdf
from apo_kb.primitives.fits import fit_line, line_residuals, line_residuals_batch
from apo_kb.primitives.level_rule import LevelRule
from apo_kb.sensor_geometry.features import PlannedFeature, edge_span
from apo_kb.sensor_geometry.pose import Pose
from apo_kb.sensor_geometry.samples import Samples, no_samples, with_normal
from apo_kb.tolerance import TOL

__all__ = ["StraightEdge", "edge_trim"]

FloatArray = NDArray[np.float64]


def edge_trim(f: PlannedFeature, errors: Errors) -> float:
    """How far a straight edge's ends may move along it: three deviations of its object's
    ``errors`` (:func:`~apo_kb.sensor_geometry.features.object_errors`) along the edge's
    direction (a turn about the vertical moves both ends along it alike).

    Example:
        >>> f = PlannedFeature("e", "hole", "straight_edge", "straight_edge",
        ...     np.array([[0.0, 1, 0]]), False, np.array([0.0, -5, 0]), 10.0,
        ...     np.array([1.0, 0, 0]))
        >>> round(edge_trim(f, (0.1, 0.0, 0.01)), 6)
        0.33541
    """
    if f.direction is None:
        return 0.0
    xy, z, turn = errors
    u = f.direction / np.linalg.norm(f.direction)
    lever = float(-f.centre[1] * u[0] + f.centre[0] * u[1])  # (z × centre) · u
    return 3 * math.sqrt(xy**2 * (u[0] ** 2 + u[1] ** 2) + z**2 * u[2] ** 2 + (turn * lever) ** 2)


class StraightEdge(Edge):
    """A straight edge (``straight_edge``)."""

    name = "straight_edge"
    measures_angle = True

    def samples(
        self, frame: ScanFrame, p: Pose, window: float, trim: float, margin: float
    ) -> Samples:
        """One point per laser plane that crosses the edge on its
        :func:`~apo_kb.sensor_geometry.features.edge_span` for ``trim``."""
        f = frame.feature
        if f.direction is None:
            return no_samples()
        along = float(f.direction @ frame.plane)
        if abs(along) <= TOL.planarity:
            return no_samples()
        t = frame.offset / along
        on = np.abs(t) <= edge_span(f.size, trim) / 2
        points = f.centre + t[on, None] * f.direction
        return with_normal(
            points,
            np.tile(f.directions[0], (len(points), 1)),
            np.flatnonzero(on),
            p.rays_from,
            frame.normal,
        )

    def reach(self, f: PlannedFeature, errors: Errors) -> float:
        """How far its ends may move along it (:func:`edge_trim`): the points near its
        corners are left out by that much."""
        return edge_trim(f, errors)

    def shift_sigma(self, f: PlannedFeature, p: Pose, errors: Errors) -> float:
        """Standard deviation of where the scan's planes cross the edge, along it, when its
        object is off by ``errors``."""
        if f.direction is None:
            return 0.0
        sigma_xy, sigma_z, sigma_turn_rad = errors
        plane = np.cross(p.view, p.slit)
        plane = plane / np.linalg.norm(plane)
        along = float(f.direction @ plane)
        if abs(along) <= 0.0:
            return 0.0
        turn = -f.centre[1] * plane[0] + f.centre[0] * plane[1]  # n · (z × c)
        variance = (
            sigma_xy**2 * (plane[0] ** 2 + plane[1] ** 2)
            + sigma_z**2 * plane[2] ** 2
            + sigma_turn_rad**2 * turn**2
        )
        return math.sqrt(variance) / abs(along)

    def enough(
        self,
        f: PlannedFeature,
        passing: Samples,
        p: Pose,
        errors: Errors,
        rule: LevelRule | None = None,
    ) -> float:
        """:meth:`enough_shifted` by :meth:`shift_sigma` (an edge's points meet no
        median-level rule)."""
        if f.direction is None:
            return super().enough(f, passing, p, errors, rule)
        return self.enough_shifted(f, passing, self.shift_sigma(f, p, errors))

    def enough_shifted(self, f: PlannedFeature, passing: Samples, shift_sigma: float) -> float:
        """The probability of ``f``'s ``min_points`` crossings when they move along it by a
        Gaussian shift of ``shift_sigma``: its mass over the stretches where enough stay on
        the edge."""
        needed = f.min_points
        assert f.direction is not None
        t = (passing.points - f.centre) @ f.direction
        if shift_sigma <= 0.0 or len(t) < needed:
            return 1.0 if len(t) >= needed else 0.0
        # the count is constant between the shifts at which a crossing enters or leaves
        # the edge: add up the Gaussian's mass over the stretches where it is enough
        cuts = np.sort(np.concatenate([t - f.size / 2, t + f.size / 2]))
        bounds = [-math.inf, *cuts.tolist(), math.inf]
        total = 0.0
        for low, high in itertools.pairwise(bounds):
            if high <= low:
                continue
            middle = (
                (low + high) / 2
                if math.isfinite(low + high)
                else (high - 1.0 if math.isinf(low) else low + 1.0)
            )
            if int((np.abs(t - middle) <= f.size / 2).sum()) >= needed:
                total += normal_cdf(high / shift_sigma) - normal_cdf(low / shift_sigma)
        return total

    def edge_distance(self, f: PlannedFeature, points: FloatArray) -> FloatArray:
        """Distance from the edge's segment (across it, beyond its ends, and in height)."""
        height = np.abs(points[:, 2] - f.centre[2])
        if f.direction is None:
            return super().edge_distance(f, points)
        u = f.direction[:2] / np.linalg.norm(f.direction[:2])
        rel = points[:, :2] - f.centre[:2]
        across = np.abs(rel @ np.array([-u[1], u[0]]))
        beyond = np.maximum(np.abs(rel @ u) - f.size / 2, 0.0)
        return np.asarray(np.hypot(np.hypot(across, beyond), height))

    def lag_residuals(
        self, f: PlannedFeature, points: FloatArray, max_turn: float
    ) -> FloatArray | None:
        """Each point's distance from the repeated-median line of :meth:`measure`
        (:func:`~apo_kb.primitives.fits.line_residuals_batch`, turning no more than
        ``max_turn``).  Where the lagging points are the majority the line is theirs, and
        the others are the ones left out.

        Example (three crossings, the two nearer the edge's start lagging 0.5 mm):
            >>> from apo_kb.sensor_geometry.features import PlannedFeature
            >>> f = PlannedFeature("e", "hole", "straight_edge", "straight_edge",
            ...                    np.array([[0.0, 1.0, 0.0]]), False, np.zeros(3), 3.0,
            ...                    np.array([1.0, 0.0, 0.0]), min_points=3)
            >>> points = np.array([[[-1.0, 0.5, 0], [0, 0.5, 0], [1, 0, 0]]])
            >>> StraightEdge().lag_residuals(f, points, 0.01).round(3)
            array([[0.  , 0.01, 0.48]])
        """
        assert f.direction is not None
        return line_residuals_batch(points, f.direction, max_turn)

    def measure(self, f: PlannedFeature, seen: Seen, q: FloatArray, rotation: bool) -> Measured:
        """A line through the edge points within the search window that lie within
        ``edge_outlier_mm`` of their repeated-median line (:func:`line_residuals`; the
        others are another edge's, and with fewer than ``min_points`` left the edge is not
        found): its offset along each measured direction and, where rows ask for it, its
        angle.  Until 2026-12-25 the points were chosen by their distance from a first
        least-squares line through all of them, which a point of another edge beyond a
        short edge's end turns towards itself (cause 40 in docs/calibration.md).  Until
        2026-12-25 that line could turn any way: on a short edge its slope was the
        few points' (cause 42)."""
        assert f.direction is not None
        c = f.centre
        edges = seen.edges
        chosen = enough_for(f, edges[self.edge_distance(f, edges) <= seen.window], "line")
        near = line_residuals(chosen, f.direction, seen.turn) <= seen.edge_outlier_mm
        line = fit_line(enough_for(f, chosen[near], "line"), seen.floor)
        d = line.direction if line.direction @ f.direction[:2] >= 0 else -line.direction
        at = np.array([*line.point, c[2]])  # the fit's centroid: offset and angle independent
        values = [float(m[:2] @ (line.point - c[:2])) for m in f.directions]
        variances = [line.sigma_offset**2] * len(f.directions)
        rows = self.rows(f, q, rotation, at)
        if len(rows) > len(values):
            nominal = f.direction[:2] / np.linalg.norm(f.direction[:2])
            values.append(math.atan2(nominal[0] * d[1] - nominal[1] * d[0], float(nominal @ d)))
            variances.append(line.sigma_angle**2)
        return rows, np.array(values), np.diag(np.maximum(variances, TOL.round_off))
