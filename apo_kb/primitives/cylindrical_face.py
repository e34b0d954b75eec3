"""A cylindrical face: a peg's side, a bore's wall.

Each laser plane crosses the cylinder in a curve, of which only the side facing the
laser gives points; its fit is a circle of the known radius through the points'
horizontal projections, whose centre gives the displacement across the axis.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from apo_kb.primitives.base import Measured, ScanFrame, Seen, Surface, centre_measured
from apo_kb.primitives.fits import fit_circle
from apo_kb.sensor_geometry.features import PlannedFeature
from apo_kb.sensor_geometry.pose import Pose, ray_step
from apo_kb.sensor_geometry.samples import Samples, no_samples
from apo_kb.tolerance import TOL

__all__ = ["CYLINDER_ANGLES", "CylindricalFace"]

FloatArray = NDArray[np.float64]

CYLINDER_ANGLES = 24
"""Angles a cylinder is sampled at, per laser line."""

HEIGHT = 0.8
"""Half the height of the cylinder's measured band, as a fraction of its radius."""


class CylindricalFace(Surface):
    """A cylindrical face (``cylindrical_face``) of radius ``size`` about its axis."""

    name = "cylindrical_face"
    fit_at_centre = True
    is_round = True
    facing_side_only = True

    def samples(
        self, frame: ScanFrame, p: Pose, window: float, trim: float, margin: float
    ) -> Samples:
        """Where each laser plane crosses the cylinder within ``±HEIGHT size`` of its centre
        along the axis, at ``CYLINDER_ANGLES`` evenly spaced angles."""
        f, axis, u = frame.feature, frame.normal, frame.across
        rise = float(axis @ frame.plane)
        if abs(rise) <= TOL.planarity:
            return no_samples()
        angles = np.radians(np.arange(CYLINDER_ANGLES) * 360.0 / CYLINDER_ANGLES)
        radial = np.cos(angles)[:, None] * u[0] + np.sin(angles)[:, None] * u[1]
        # (lines, angles)
        height = (frame.offset[:, None] - f.size * (radial @ frame.plane)[None, :]) / rise
        line, angle = np.nonzero(np.abs(height) <= HEIGHT * f.size)
        points = f.centre + f.size * radial[angle] + height[line, angle][:, None] * axis
        # the surface normal at each sample is its radial direction, which it also measures
        normals = radial[angle].reshape(-1, 3)
        # the rays a sample stands for: the length of its share of the curve (the curve's
        # tangent per radian, round the axis and along it) over the rays' step there
        tangent = (-np.sin(angles)[:, None] * u[0] + np.cos(angles)[:, None] * u[1])[angle]
        per_radian = f.size * (tangent - ((tangent @ frame.plane) / rise)[:, None] * axis)
        step = np.linalg.norm(ray_step(points, p.rays_from[line], normals, p), axis=1)
        length = np.linalg.norm(per_radian, axis=1) * 2 * math.pi / CYLINDER_ANGLES
        return Samples(
            points.reshape(-1, 3),
            normals,
            normals,
            p.rays_from[line],
            length / np.maximum(step, TOL.length),
            line.astype(np.intp),
        )

    def measure(self, f: PlannedFeature, seen: Seen, q: FloatArray, rotation: bool) -> Measured:
        """A circle of the known radius through the horizontal projections of the points
        within the search window of the cylinder and of its measured band."""
        c, points = f.centre, seen.points
        radial = np.linalg.norm(points[:, :2] - c[:2], axis=1)
        band = np.abs(points[:, 2] - c[2]) <= HEIGHT * f.size
        chosen = points[(np.abs(radial - f.size) <= seen.window) & band]
        return centre_measured(self, fit_circle(chosen, f.size, c, seen.floor), f, q, rotation)
