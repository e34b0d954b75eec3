"""Where a scan measures a feature: its samples, one per laser plane's crossing of an edge
and several along each crossing of a face (what the planner checks and counts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.subspace import complement_basis
from apo_kb.contact.vectors import cross, unit_rows
from apo_kb.sensor_geometry.features import (
    VERTICAL,
    PlannedFeature,
    edge_span,
    face_patch,
)
from apo_kb.sensor_geometry.pose import Pose
from apo_kb.tolerance import TOL

__all__ = ["CYLINDER_ANGLES", "FACE_SAMPLES_PER_LINE", "Samples", "samples"]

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


def samples(
    f: PlannedFeature, p: Pose, window: float = 0.0, trim: float = 0.0, margin: float = 0.0
) -> Samples:
    """Where the scan at ``p`` measures feature ``f`` (see :class:`Samples`); a planar
    face only on its :func:`~apo_kb.sensor_geometry.features.face_patch` for ``window`` and
    ``margin``, a straight edge only on its :func:`~apo_kb.sensor_geometry.features.edge_span`
    for ``trim``."""
    normal = f.normal if f.normal is not None else VERTICAL
    plane = cross(p.view, p.slit)
    plane = plane / np.linalg.norm(plane)  # normal of every laser plane of the scan
    offset = (p.scan - f.centre) @ plane  # each laser plane's offset from the feature centre
    if f.kind == "straight_edge" and f.direction is not None:
        along = float(f.direction @ plane)
        if abs(along) <= TOL.planarity:
            return _no_samples()
        t = offset / along
        on = np.abs(t) <= edge_span(f.size, trim) / 2
        points = f.centre + t[on, None] * f.direction
        return _samples(points, np.tile(f.directions[0], (len(points), 1)), p.scan[on], normal)
    u = complement_basis(2, unit_rows(normal[None, :]))
    if f.kind == "circular_edge":
        a, b = float(u[0] @ plane), float(u[1] @ plane)
        reach = math.hypot(a, b) * f.size
        if reach <= TOL.length:
            return _no_samples()
        on = np.abs(offset) <= reach
        spread = np.arccos(offset[on] / reach)
        phi = math.atan2(b, a) + np.concatenate([spread, -spread])
        radial = np.cos(phi)[:, None] * u[0] + np.sin(phi)[:, None] * u[1]
        origins = np.concatenate([p.scan[on], p.scan[on]])
        return _samples(f.centre + f.size * radial, radial, origins, normal)
    if f.kind == "planar_face":
        side = face_patch(f.size, window, margin)
        if side <= 0:
            return _no_samples()
        return _face_samples(f, p, plane, offset, normal, u, side)
    return _cylinder_samples(f, p, plane, offset, normal, u)


FACE_SAMPLES_PER_LINE = 5
"""Samples that stand for one laser line's crossing of a face."""


def _face_samples(
    f: PlannedFeature,
    p: Pose,
    plane: FloatArray,
    offset: FloatArray,
    normal: FloatArray,
    u: FloatArray,
    side: float,
) -> Samples:
    """A square patch of side ``side`` about the face's centre: where each laser plane
    crosses it, a segment, sampled evenly, each sample standing for its share of the
    segment's rays."""
    along = cross(plane, normal)
    if float(np.linalg.norm(along)) <= TOL.planarity:
        return _no_samples()
    along = along / np.linalg.norm(along)
    slope = u @ plane  # the laser planes' normal, within the face
    # each plane's foot in the face (from its centre), then the part of its line in the square
    foot = (offset / float(slope @ slope))[:, None] * (slope @ u)[None, :]
    start, direction = foot @ u.T, u @ along  # in the face's axes
    half = side / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - start) / direction
        t2 = (half - start) / direction
    inside = np.abs(start) <= half  # lines parallel to an axis: inside its band, or not
    low = np.where(
        np.isnan(t1) | np.isinf(t1), np.where(inside, -np.inf, np.inf), np.minimum(t1, t2)
    )
    high = np.where(
        np.isnan(t2) | np.isinf(t2), np.where(inside, np.inf, -np.inf), np.maximum(t1, t2)
    )
    low, high = low.max(axis=1), high.min(axis=1)
    crossed = high - low > TOL.length
    share = (high - low)[crossed] / FACE_SAMPLES_PER_LINE
    t = low[crossed, None] + (np.arange(FACE_SAMPLES_PER_LINE) + 0.5)[None, :] * share[:, None]
    points = (f.centre + foot[crossed])[:, None, :] + t[..., None] * along
    count = FACE_SAMPLES_PER_LINE
    return _samples(
        points.reshape(-1, 3),
        np.tile(f.directions[0], (len(share) * count, 1)),
        np.repeat(p.scan[crossed], count, axis=0),
        normal,
        np.repeat(share / p.ray_spacing_mm, count),
    )


CYLINDER_ANGLES = 24
"""Angles a cylinder is sampled at, per laser line."""


def _cylinder_samples(
    f: PlannedFeature,
    p: Pose,
    plane: FloatArray,
    offset: FloatArray,
    axis: FloatArray,
    u: FloatArray,
) -> Samples:
    """A cylinder of radius ``size`` about ``axis`` through the centre, ``±0.8 size`` along
    it: where each laser plane crosses it, at evenly spaced angles."""
    rise = float(axis @ plane)
    if abs(rise) <= TOL.planarity:
        return _no_samples()
    angles = np.radians(np.arange(CYLINDER_ANGLES) * 360.0 / CYLINDER_ANGLES)
    radial = np.cos(angles)[:, None] * u[0] + np.sin(angles)[:, None] * u[1]
    height = (-offset[:, None] - f.size * (radial @ plane)[None, :]) / rise  # (lines, angles)
    line, angle = np.nonzero(np.abs(height) <= 0.8 * f.size)
    points = f.centre + f.size * radial[angle] + height[line, angle][:, None] * axis
    weight = f.size * 2 * math.pi / CYLINDER_ANGLES / p.ray_spacing_mm
    # the surface normal at each sample is its radial direction, which it also measures
    normals = radial[angle].reshape(-1, 3)
    return Samples(
        points.reshape(-1, 3), normals, normals, p.scan[line], np.full(len(line), weight)
    )


def _samples(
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


def _no_samples() -> Samples:
    empty = np.zeros((0, 3))
    return Samples(empty, empty, empty, empty, np.zeros(0))
