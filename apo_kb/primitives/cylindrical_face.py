"""A cylindrical face: a peg's side, a bore's wall.

Each laser plane crosses the cylinder in a curve, of which only the side facing the
laser gives points; its fit is a circle of the known radius through the points'
horizontal projections, whose centre gives the displacement across the axis.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.vectors import cross
from apo_kb.models.sensor import Sensor
from apo_kb.primitives.base import (
    Measured,
    ScanFrame,
    Seen,
    Surface,
    centre_measured,
    enough_for,
)
from apo_kb.primitives.fits import fit_circle
from apo_kb.sensor_geometry.features import PlannedFeature
from apo_kb.sensor_geometry.pose import Pose, pixel_rays, ray_step, too_steep
from apo_kb.sensor_geometry.samples import Samples, no_samples
from apo_kb.tolerance import TOL

__all__ = ["CYLINDER_ANGLES", "PIXEL_PHASES", "CylindricalFace"]

FloatArray = NDArray[np.float64]

CYLINDER_ANGLES = 24
"""Angles a cylinder is sampled at, per laser line."""

HEIGHT = 0.8
"""Half the height of the cylinder's measured band, as a fraction of its radius."""

PIXEL_PHASES = 16
"""Where the image may fall along its rows, in even fractions of a pixel, at which a depth
camera's pixels on the side are worked out (:meth:`CylindricalFace.phase_errors`)."""


def _cylinder_hits(
    origin: FloatArray, directions: FloatArray, centre: FloatArray, axis: FloatArray, radius: float
) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
    """Where rays from ``origin`` (unit ``directions``, rows) first meet the infinite
    cylinder of ``radius`` about ``axis`` through ``centre``: whether they do, the points
    and the outward normals there."""
    rel = origin - centre
    d_perp = directions - np.outer(directions @ axis, axis)
    r_perp = rel - (rel @ axis) * axis
    a = np.einsum("ij,ij->i", d_perp, d_perp)
    b = 2 * d_perp @ r_perp
    c = float(r_perp @ r_perp) - radius**2
    disc = b * b - 4 * a * c
    hit = (disc >= 0) & (a > TOL.zero)
    t = (-b - np.sqrt(np.maximum(disc, 0.0))) / np.maximum(2 * a, TOL.zero)
    hit &= t > 0
    points = origin + directions * np.where(hit, t, 0.0)[:, None]
    off = points - centre
    radial = off - np.outer(off @ axis, axis)
    normals = radial / np.maximum(np.linalg.norm(radial, axis=1), TOL.length)[:, None]
    return hit, points, normals


def _round_angle(offsets: FloatArray, axis: FloatArray, zero: FloatArray) -> FloatArray:
    """The angle (rad, in ``(-π, π]``) of each offset (rows) round ``axis``, from the
    direction ``zero`` (perpendicular to the axis, not necessarily unit)."""
    u0 = zero / np.linalg.norm(zero)
    u1 = cross(axis, u0)
    return np.asarray(np.arctan2(offsets @ u1, offsets @ u0))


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

    def phase_errors(
        self, f: PlannedFeature, p: Pose, sensor: Sensor, passing: Samples
    ) -> FloatArray | None:
        """Per passing sample (rows), at each of :data:`PIXEL_PHASES` even fractions of a
        pixel by which the image may fall along the rows (columns): the radial error, in
        mm, that its pixels add to its points' mean.  None for a sensor whose pixels do not
        mix depths (one ray each, a laser's).

        A depth camera's pixel gives the mean depth of its two sub-rays that give one,
        along its own centre ray (``subrays``).  Where the camera's or the projector's
        ray meets the side at the sensor's limit, one pixel of a row may have one sub-ray
        lit and the other not: it takes the lit one's depth, a point off the side, which
        pixel and by how much changing with where the image falls.  On a peg of 2 mm
        radius such a column of points lay 0.05-0.06 mm off the side and moved its fitted
        centre by 0.015 mm over the phase, twice the noise's share.  Worked out on the
        nominal cylinder (its shadows by other objects left out), each pixel's error is
        given to the passing sample of its row nearest it round the axis."""
        shifts = sensor.subrays()
        if len(shifts) < 2 or f.normal is None or not len(passing.points):
            return None
        axis, spacing = f.normal, p.ray_spacing_mm
        lines = np.unique(passing.line)
        down = cross(p.view, p.slit)
        rows = (p.scan[lines] - p.origin) @ (down / np.linalg.norm(down))
        # the pixels about the passing samples' extent along each row, beyond it by a
        # sample's arc (where the lit side ends between two samples) and two pixels
        rel = passing.points - p.origin
        at = (rel @ p.slit) * p.standoff_mm / (rel @ p.view) / spacing
        n = p.rays_per_line
        pixel = np.arange(n) - 0.5 * (n - 1)
        reach = 2 * math.pi * f.size / CYLINDER_ANGLES / spacing + 2
        near = (pixel >= at.min() - reach) & (pixel <= at.max() + reach)
        along = pixel[near] * spacing
        if not len(along):
            return None
        centres = (np.arange(PIXEL_PHASES) + 0.5) / PIXEL_PHASES - 0.5
        errors = np.zeros((len(passing.points), PIXEL_PHASES))
        centre_ray = pixel_rays(p, along, rows)
        subs = [pixel_rays(p, along + offset * spacing, rows) for offset in shifts]
        # the passing samples by row and angle round the axis, from the side facing the
        # camera (the lit side: no angle there wraps round), for the pixels to be given to
        facing_you = -(p.view - (p.view @ axis) * axis)
        rank = np.searchsorted(lines, passing.line)
        sample_keys = rank * 10.0 + _round_angle(passing.points - f.centre, axis, facing_you)
        order = np.argsort(sample_keys, kind="stable")
        keys = np.concatenate([sample_keys[order], [np.inf]])
        order = np.concatenate([order, order[-1:]])
        row = np.repeat(np.arange(len(lines)), len(along))
        for m, phase in enumerate(centres):
            # the image moved by the phase is the cylinder moved the other way
            c = f.centre - phase * spacing * p.slit
            depths, lit = [], []
            for d in subs:
                hit, point, normal = _cylinder_hits(p.origin, d, c, axis, f.size)
                light = point - p.camera
                light /= np.maximum(np.linalg.norm(light, axis=1), TOL.length)[:, None]
                ok = hit & ~too_steep(sensor, d, normal, light)
                depths.append(np.where(ok, (point - p.origin) @ p.view, 0.0))
                lit.append(np.where(hit, ok, np.nan))
            valid = np.array(lit)
            count = np.nansum(valid, axis=0)
            # a sub-ray past the side meets another surface: the pixel is no point of it
            whole = ~np.isnan(valid).any(axis=0) & (count > 0)
            z = np.sum(depths, axis=0) / np.maximum(count, 1)
            points = p.origin + centre_ray * (z / (centre_ray @ p.view))[:, None]
            off = points - c
            radial = np.linalg.norm(off - np.outer(off @ axis, axis), axis=1) - f.size
            height = np.abs(off @ axis)
            used = whole & (height <= HEIGHT * f.size)
            pick = np.flatnonzero(used)
            if not len(pick):
                continue
            # each pixel to its row's passing sample nearest round the axis
            key = row[pick] * 10.0 + _round_angle(points[pick] - c, axis, facing_you)
            at_sample = np.clip(np.searchsorted(keys, key), 1, len(keys) - 1)
            nearer = np.abs(keys[at_sample] - key) > np.abs(keys[at_sample - 1] - key)
            nearest = order[at_sample - nearer]
            np.add.at(errors[:, m], nearest, radial[pick] / passing.weight[nearest])
        return errors

    def measure(self, f: PlannedFeature, seen: Seen, q: FloatArray, rotation: bool) -> Measured:
        """A circle of the known radius through the horizontal projections of the points
        within the search window of the cylinder and of its measured band."""
        c, points = f.centre, seen.points
        radial = np.linalg.norm(points[:, :2] - c[:2], axis=1)
        band = np.abs(points[:, 2] - c[2]) <= HEIGHT * f.size
        chosen = points[(np.abs(radial - f.size) <= seen.window) & band]
        circle = fit_circle(enough_for(f, chosen, "circle"), f.size, c, seen.floor)
        return centre_measured(self, circle, f, q, rotation)
