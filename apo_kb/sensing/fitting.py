"""Feature fitting from measured points, each fit with the covariance of its parameters.

* Straight edges: depth discontinuities along each laser line give edge points (the
  point on the upper side of a height step); a line fitted to them across lines gives
  the edge's position perpendicular to it and its direction.
* Circular edges: a circle fitted to edge points (algebraic fit, then one geometric
  Gauss-Newton step for the covariance).
* Planes: a plane fitted to range points; the offset along the normal.
* Vertical cylinders: a circle fitted to the points' horizontal projections.

Covariances use the residuals' own variance (``σ² = Σ r² / (n − p)``), so a fit says how
well it is known from its data alone.

Example:
    >>> import numpy as np
    >>> fit = fit_line(np.array([[0.0, 1.0], [1.0, 1.0], [2.0, 1.0], [3.0, 1.0]]))
    >>> round(abs(fit.offset), 6), [round(abs(float(x)), 6) for x in fit.direction]
    (1.0, [1.0, 0.0])
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from apo_kb.sensing.lrf import ScanLine
from apo_kb.tolerance import TOL

__all__ = [
    "CircleFit",
    "EdgeEvents",
    "FittingError",
    "LineFit",
    "PlaneFit",
    "edge_events",
    "edge_points",
    "fit_circle",
    "fit_line",
    "fit_plane",
    "near_circle",
    "near_line",
]

FloatArray = NDArray[np.float64]


MAX_GAP_RAYS = 8
"""Widest run of rays without a point that an edge step may span."""


class FittingError(ValueError):
    """Too few points, or points that determine no such feature."""


@dataclass(frozen=True)
class LineFit:
    """A line in the horizontal plane."""

    point: FloatArray
    """A point on the line (the points' centroid)."""

    direction: FloatArray
    """Unit direction."""

    normal: FloatArray
    """Unit normal (the direction rotated by +90°)."""

    offset: float
    """``normal · point``: the line's position perpendicular to itself."""

    sigma_offset: float
    """Standard deviation of ``offset``."""

    sigma_angle: float
    """Standard deviation of the direction's angle (radians)."""

    count: int
    """Points used."""


@dataclass(frozen=True)
class CircleFit:
    """A circle in the horizontal plane."""

    centre: FloatArray
    """Centre (x, y)."""

    radius: float
    """Radius."""

    covariance: FloatArray
    """Covariance of (x, y, r)."""

    count: int
    """Points used."""


@dataclass(frozen=True)
class PlaneFit:
    """A plane."""

    normal: FloatArray
    """Unit normal (upwards when nearly horizontal)."""

    offset: float
    """``normal · x`` for points x of the plane."""

    sigma_offset: float
    """Standard deviation of ``offset``."""

    count: int
    """Points used."""


def edge_points(lines: Sequence[ScanLine], min_step_mm: float) -> FloatArray:
    """Edge points at height steps larger than ``min_step_mm`` between neighbouring rays.

    The edge lies between the last ray on the upper surface and where its neighbour on the
    lower side would have met that surface; its estimate is the midpoint of the two, which
    removes the bias of taking the upper point (half the ray spacing) on average.  Rays
    with no point between the step's two sides (the shadow an edge casts for the camera)
    are allowed, up to :data:`MAX_GAP_RAYS`; a longer run without points (a hole the
    camera cannot see into) makes both its ends rim points.
    """
    found = []

    def estimate(line: ScanLine, upper: FloatArray, beside: int) -> None:
        ray = line.directions[beside]  # the upper ray's neighbour on the lower side
        if abs(ray[2]) > 0:
            meet = line.origin + ray * (upper[2] - line.origin[2]) / ray[2]
            found.append(0.5 * (upper + meet))

    for line in lines:
        idx = np.flatnonzero(line.valid)
        if len(idx) < 2:
            continue
        pts = line.points[idx]
        for a, b, ia, ib in zip(pts[:-1], pts[1:], idx[:-1], idx[1:], strict=True):
            if ib - ia > MAX_GAP_RAYS:  # a hole or a drop out of sight: both sides are rims
                estimate(line, a, ia + 1)
                estimate(line, b, ib - 1)
            elif abs(a[2] - b[2]) > min_step_mm:
                upper, beside = (a, ia + 1) if a[2] > b[2] else (b, ib - 1)
                estimate(line, upper, beside)
    return np.array(found).reshape(-1, 3)


def near_circle(points: FloatArray, centre: FloatArray, radius: float, window: float) -> FloatArray:
    """The points whose horizontal distance from ``centre`` is within ``window`` of ``radius``:
    the edge points that belong to an expected circular edge."""
    d = np.linalg.norm(points[:, :2] - np.asarray(centre)[:2], axis=1)
    chosen: FloatArray = points[np.abs(d - radius) <= window]
    return chosen


def near_line(
    points: FloatArray, point: FloatArray, direction: FloatArray, window: float
) -> FloatArray:
    """The points within ``window`` (horizontally) of the line through ``point`` along
    ``direction``: the edge points that belong to an expected straight edge."""
    u = np.asarray(direction, dtype=np.float64)[:2]
    u = u / np.linalg.norm(u)
    n = np.array([-u[1], u[0]])
    chosen: FloatArray = points[np.abs((points[:, :2] - np.asarray(point)[:2]) @ n) <= window]
    return chosen


@dataclass(frozen=True)
class EdgeEvents:
    """Every step along the laser lines, with both of its sides, for model-based matching."""

    points: FloatArray
    """Edge point estimates (rows)."""

    line: NDArray[np.intp]
    """Index of the laser line of each point."""

    ray: NDArray[np.intp]
    """Index, along its line, of the last ray on the point's own surface."""

    side: NDArray[np.intp]
    """+1 when the ray index grows across the step from this point, -1 when it falls."""


def edge_events(lines: Sequence[ScanLine], min_step_mm: float) -> EdgeEvents:
    """Both sides of every height step and of every run of rays without points (a slot, a
    hole, a shadow), each estimated as in :func:`edge_points` at its own height.  Which of
    them belong to a feature is decided by matching with a predicted scan."""
    points, line_of, ray_of, side_of = [], [], [], []
    for k, line in enumerate(lines):
        idx = np.flatnonzero(line.valid)
        for ia, ib in itertools.pairwise(idx):
            a, b = line.points[ia], line.points[ib]
            if ib - ia == 1 and abs(a[2] - b[2]) <= min_step_mm:
                continue  # the same surface, or one too gently stepped
            for point, own, beside, sign in ((a, ia, ia + 1, 1), (b, ib, ib - 1, -1)):
                ray = line.directions[beside]
                if abs(ray[2]) > 0:
                    meet = line.origin + ray * (point[2] - line.origin[2]) / ray[2]
                    points.append(0.5 * (point + meet))
                    line_of.append(k)
                    ray_of.append(own)
                    side_of.append(sign)
    return EdgeEvents(
        np.array(points).reshape(-1, 3),
        np.array(line_of, dtype=np.intp),
        np.array(ray_of, dtype=np.intp),
        np.array(side_of, dtype=np.intp),
    )


def fit_line(points: FloatArray) -> LineFit:
    """Total-least-squares line through 2-D points.

    Raises:
        FittingError: fewer than 3 points, or all points coincide.
    """
    xy = np.asarray(points, dtype=np.float64)[:, :2]
    n = len(xy)
    if n < 3:
        raise FittingError(f"a line fit needs at least 3 points, got {n}")
    centre = xy.mean(axis=0)
    _, singular, vt = np.linalg.svd(xy - centre)
    if singular[0] == 0:
        raise FittingError("the points coincide")
    direction = vt[0]
    normal = np.array([-direction[1], direction[0]])
    residual = (xy - centre) @ normal
    along = (xy - centre) @ direction
    var = float(residual @ residual) / max(n - 2, 1)
    return LineFit(
        centre,
        direction,
        normal,
        float(normal @ centre),
        math.sqrt(var / n),
        math.sqrt(var / max(float(along @ along), TOL.round_off)),
        n,
    )


def fit_circle(points: FloatArray) -> CircleFit:
    """Circle through 2-D points (algebraic fit; covariance from the geometric residuals).

    Raises:
        FittingError: fewer than 4 points, or collinear points.
    """
    xy = np.asarray(points, dtype=np.float64)[:, :2]
    n = len(xy)
    if n < 4:
        raise FittingError(f"a circle fit needs at least 4 points, got {n}")
    a = np.column_stack([xy, np.ones(n)])
    b = (xy**2).sum(axis=1)
    solution, *_ = np.linalg.lstsq(a, b, rcond=None)
    centre = solution[:2] / 2
    r2 = solution[2] + centre @ centre
    if not np.isfinite(r2) or r2 <= 0 or np.linalg.matrix_rank(a) < 3:
        raise FittingError("the points determine no circle")
    radius = math.sqrt(float(r2))
    diff = xy - centre
    dist = np.linalg.norm(diff, axis=1)
    jac = np.column_stack([-diff / dist[:, None], -np.ones(n)])
    residual = dist - radius
    var = float(residual @ residual) / max(n - 3, 1)
    covariance = var * np.linalg.pinv(jac.T @ jac)
    return CircleFit(centre, radius, covariance, n)


def fit_plane(points: FloatArray) -> PlaneFit:
    """Least-squares plane through 3-D points.

    Raises:
        FittingError: fewer than 3 points, or collinear points.
    """
    pts = np.asarray(points, dtype=np.float64)
    n = len(pts)
    if n < 3:
        raise FittingError(f"a plane fit needs at least 3 points, got {n}")
    centre = pts.mean(axis=0)
    _, singular, vt = np.linalg.svd(pts - centre)
    if singular[1] <= singular[0] * TOL.zero:
        raise FittingError("the points are collinear")
    normal = vt[2] if vt[2][2] >= 0 else -vt[2]
    residual = (pts - centre) @ normal
    var = float(residual @ residual) / max(n - 3, 1)
    return PlaneFit(normal, float(normal @ centre), math.sqrt(var / n), n)
