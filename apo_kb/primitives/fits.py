"""Least-squares fits of features to measured points, each with the covariance of its
parameters.

* Lines: total least squares through the horizontal projections of edge points: the
  edge's position perpendicular to it and its direction.
* Circles: an algebraic fit; or, when the radius is known from the task, the centre
  alone, by Gauss-Newton on the geometric residuals, which a short arc still determines.
* Planes: a plane through range points; the offset along the normal.

Covariances use the residuals' variance, pooled with the sensor's own noise (``floor``, a
point's variance: :func:`point_sigma` squared) as a prior worth :data:`NOISE_PRIOR_DOF`
residuals: ``σ² = (Σ r² + ν₀ floor) / (n − p + ν₀)`` (:func:`pooled_variance`).  So a
fit through many points says how well it is known from its data, and one through few
points claims about what the sensor's noise gives.  With the residuals alone, a fit whose
few residuals happened to be small claimed to know its parameters to round-off, and the
estimate trusted a line's angle through three points close together as much as anything
(cause 21 in docs/calibration.md).

Example:
    >>> import numpy as np
    >>> fit = fit_line(np.array([[0.0, 1.0], [1.0, 1.0], [2.0, 1.0], [3.0, 1.0]]))
    >>> round(abs(fit.offset), 6), [round(abs(float(x)), 6) for x in fit.direction]
    (1.0, [1.0, 0.0])
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from apo_kb.exceptions import ApoKbError
from apo_kb.models.sensor import Noise
from apo_kb.tolerance import TOL

__all__ = [
    "GAUSS_NEWTON_STEPS",
    "NOISE_PRIOR_DOF",
    "CircleFit",
    "FittingError",
    "LineFit",
    "PlaneFit",
    "fit_circle",
    "fit_line",
    "fit_plane",
    "line_residuals",
    "line_residuals_batch",
    "point_sigma",
    "pooled_variance",
]

FloatArray = NDArray[np.float64]
T = TypeVar("T", float, FloatArray)


class FittingError(ApoKbError, ValueError):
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


NOISE_PRIOR_DOF = 2.0
"""How many residuals the sensor's noise model weighs as in a fit's claimed variance
(:func:`pooled_variance`)."""


def pooled_variance(rss: T, dof: float, floor: float) -> T:
    """A fit's claimed variance per point: the residual sum of squares ``rss`` over ``dof``
    residuals, pooled with the sensor's point variance ``floor`` worth
    :data:`NOISE_PRIOR_DOF` residuals (the residuals' alone when ``floor`` is 0).

    Example:
        >>> pooled_variance(0.0, 1.0, 0.03), pooled_variance(0.4, 4.0, 0.0)
        (0.02, 0.1)
    """
    prior = NOISE_PRIOR_DOF if floor > 0 else 0.0
    return (rss + prior * floor) / max(dof + prior, 1.0)


def point_sigma(noise: Noise, spacing_mm: float) -> float:
    """A measured point's deviation in any direction, at most: the noise, and for an edge
    point where the edge falls between two rays ``spacing_mm`` apart (0 for a face)."""
    return math.sqrt(noise.sigma_range_mm**2 + noise.sigma_lateral_mm**2 + spacing_mm**2 / 12)


def fit_line(points: FloatArray, floor: float = 0.0) -> LineFit:
    """Total-least-squares line through 2-D points (``floor``: the sensor's variance of a
    point, :func:`pooled_variance`).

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
    var = pooled_variance(float(residual @ residual), n - 2, floor)
    return LineFit(
        centre,
        direction,
        normal,
        float(normal @ centre),
        math.sqrt(var / n),
        math.sqrt(var / max(float(along @ along), TOL.round_off)),
        n,
    )


def line_residuals(
    points: FloatArray, direction: FloatArray, max_turn: float = math.inf
) -> FloatArray:
    """Each 2-D point's distance from Siegel's repeated-median line through them, in the
    frame of ``direction`` (the edge's expected direction): the slope across it is the
    median over the points of each one's median slope to the others, the offset the median
    of what the slope leaves.  The line stays the majority's while up to half the points
    are another edge's; a least-squares first fit does not (on a short edge, one point of
    another edge far off its end turns the fitted line towards it, and every point then
    lies near it).

    The line turns no more than ``max_turn`` (rad) from ``direction``: the edge's object
    turns no more than that.  A few points give the slope no majority: of three, two of
    the edge's and one of another's 1 mm across, each point's median slope is the mean
    of its two, and the line passed within 0.14 mm of the third (cause 42 in
    docs/calibration.md).

    Example:
        >>> pts = np.array([[0.0, 0.0], [1, 0.01], [2, -0.01], [3, 0.0], [3.2, 1.5]])
        >>> line_residuals(pts, np.array([1.0, 0.0])).round(3).tolist()
        [0.0, 0.005, 0.02, 0.015, 1.484]
        >>> three = np.array([[0.257, -0.001], [0.19, 0.023], [0.456, 0.999]])
        >>> line_residuals(three, np.array([1.0, 0.0])).round(3).tolist()
        [0.071, 0.0, 0.14]
        >>> line_residuals(three, np.array([1.0, 0.0]), max_turn=0.05).round(3).tolist()
        [0.027, 0.0, 0.961]

    Raises:
        FittingError: ``direction`` has no horizontal part (an upright edge, which a line
            in the horizontal plane cannot follow).
    """
    batch = line_residuals_batch(np.asarray(points, dtype=np.float64)[None], direction, max_turn)
    return np.asarray(batch[0], dtype=np.float64)


def line_residuals_batch(
    points: FloatArray, direction: FloatArray, max_turn: float = math.inf
) -> FloatArray:
    """:func:`line_residuals` of each of a batch of point sets at once (``points``: sets,
    points, coordinates; the residuals: sets, points).

    Example:
        >>> pts = np.array([[[0.0, 0.0], [1, 0.0], [2, 0.0]], [[0.0, 0.0], [1, 0.0], [2, 0.5]]])
        >>> line_residuals_batch(pts, np.array([1.0, 0.0]), max_turn=0.0).round(3).tolist()
        [[0.0, 0.0, 0.0], [0.0, 0.0, 0.5]]

    Raises:
        FittingError: ``direction`` has no horizontal part.
    """
    xy = np.asarray(points, dtype=np.float64)[:, :, :2]
    d = np.asarray(direction, dtype=np.float64)[:2]
    length = float(np.linalg.norm(d))
    if not length > TOL.length:
        raise FittingError("the edge is upright: its points give no line in the horizontal plane")
    d = d / length
    u, v = xy @ d, xy @ np.array([-d[1], d[0]])
    du, dv = u[:, None, :] - u[:, :, None], v[:, None, :] - v[:, :, None]
    apart = np.abs(du) > TOL.length
    slopes = np.where(apart, dv / np.where(apart, du, 1.0), np.nan)
    count = apart.sum(axis=2)
    # each point's median slope to the others: its row sorted, the NaNs last
    ranked, k = np.sort(slopes, axis=2), np.maximum(count, 1)[:, :, None]
    middle = np.take_along_axis(ranked, np.concatenate([(k - 1) // 2, k // 2], axis=2), axis=2)
    own = np.where(count > 0, middle.mean(axis=2), np.nan)
    has = count > 0
    ordered = np.sort(np.where(has, own, np.inf), axis=1)  # the points' medians, the none last
    n = has.sum(axis=1)
    m = np.maximum(n, 1)[:, None]
    halves = np.take_along_axis(ordered, np.concatenate([(m - 1) // 2, m // 2], axis=1), axis=1)
    slope = np.where(n > 0, halves.mean(axis=1), 0.0)
    if max_turn < math.pi / 2:
        steepest = math.tan(max(max_turn, 0.0))
        slope = np.clip(slope, -steepest, steepest)
    offset = np.median(v - slope[:, None] * u, axis=1)
    residual = np.abs(v - slope[:, None] * u - offset[:, None]) / np.hypot(1.0, slope)[:, None]
    return np.asarray(residual, dtype=np.float64)


def fit_circle(
    points: FloatArray,
    radius: float | None = None,
    guess: FloatArray | None = None,
    floor: float = 0.0,
) -> CircleFit:
    """Circle through 2-D points: an algebraic fit, or, with ``radius`` known, the centre
    that minimises the geometric residuals (Gauss-Newton from ``guess``, default the
    algebraic centre: a short arc's algebraic centre can lie on the wrong side, so pass
    the expected centre when there is one); covariance from the geometric residuals (the
    radius's variance is 0 when it is known), their variance pooled with ``floor``.

    Raises:
        FittingError: too few points (4, or 3 with the radius known), or points that
            determine no circle.
    """
    xy = np.asarray(points, dtype=np.float64)[:, :2]
    n = len(xy)
    need = 4 if radius is None else 3
    if n < need:
        raise FittingError(f"a circle fit needs at least {need} points, got {n}")
    if radius is None:
        centre, fitted = _algebraic_circle(xy)
        jac_columns = 3
    else:
        centre, fitted = _centre_of_known_radius(xy, radius, guess), radius
        jac_columns = 2
    diff = xy - centre
    dist = np.linalg.norm(diff, axis=1)
    if np.any(dist <= TOL.length):
        raise FittingError("the points determine no circle")
    jac = np.column_stack([-diff / dist[:, None], -np.ones(n)])[:, :jac_columns]
    residual = dist - fitted
    var = pooled_variance(float(residual @ residual), n - jac_columns, floor)
    covariance = np.zeros((3, 3))
    covariance[:jac_columns, :jac_columns] = var * np.linalg.pinv(jac.T @ jac)
    return CircleFit(centre, fitted, covariance, n)


def _algebraic_circle(xy: FloatArray) -> tuple[FloatArray, float]:
    a = np.column_stack([xy, np.ones(len(xy))])
    b = (xy**2).sum(axis=1)
    solution, *_ = np.linalg.lstsq(a, b, rcond=None)
    centre = solution[:2] / 2
    r2 = solution[2] + centre @ centre
    if not np.isfinite(r2) or r2 <= 0 or np.linalg.matrix_rank(a) < 3:
        raise FittingError("the points determine no circle")
    return np.asarray(centre, dtype=np.float64), math.sqrt(float(r2))


GAUSS_NEWTON_STEPS = 10
"""Iterations of the known-radius circle fit (it converges in a few)."""


def _centre_of_known_radius(xy: FloatArray, radius: float, guess: FloatArray | None) -> FloatArray:
    if guess is not None:
        centre = np.asarray(guess, dtype=np.float64)[:2]
    else:
        try:
            centre, _ = _algebraic_circle(xy)
        except FittingError:
            centre = xy.mean(axis=0)
    for _ in range(GAUSS_NEWTON_STEPS):
        diff = xy - centre
        dist = np.maximum(np.sqrt((diff**2).sum(axis=1)), TOL.length)
        jac = -diff / dist[:, None]
        normal = jac.T @ jac
        if abs(float(np.linalg.det(normal))) <= TOL.round_off:
            raise FittingError("the points determine no circle")
        step = np.linalg.solve(normal, jac.T @ (radius - dist))
        centre = centre + step
        if float(step @ step) <= TOL.length**2:
            break
    return np.asarray(centre, dtype=np.float64)


def fit_plane(points: FloatArray, floor: float = 0.0) -> PlaneFit:
    """Least-squares plane through 3-D points (``floor``: the sensor's variance of a point,
    :func:`pooled_variance`).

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
    var = pooled_variance(float(residual @ residual), n - 3, floor)
    return PlaneFit(normal, float(normal @ centre), math.sqrt(var / n), n)
