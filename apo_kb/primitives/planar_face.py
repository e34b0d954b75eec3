"""A planar face: a block's top, a wall.

Each laser plane crosses the face's patch in a segment; its fit is a plane through the
range points on the patch, whose offset gives the displacement along the face's normal.
The patch is a square inside the face
(:func:`~apo_kb.sensor_geometry.features.face_patch`), so the count of points does not
depend on the displacement; it does depend on each point's own error along its line
(:meth:`PlanarFace.point_noise`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.subspace import complement_basis
from apo_kb.contact.vectors import cross
from apo_kb.primitives.base import Measured, ScanFrame, Seen, Surface
from apo_kb.primitives.fits import fit_plane
from apo_kb.sensor_geometry.features import PlannedFeature, face_patch
from apo_kb.sensor_geometry.pose import Pose, ray_step
from apo_kb.sensor_geometry.samples import Samples, no_samples, with_normal
from apo_kb.tolerance import TOL

__all__ = ["FACE_SAMPLES_PER_LINE", "PlanarFace"]

FloatArray = NDArray[np.float64]

FACE_SAMPLES_PER_LINE = 5
"""Samples that stand for one laser line's crossing of a face."""


class PlanarFace(Surface):
    """A planar face (``planar_face``) of side ``size`` with its normal."""

    name = "planar_face"
    fit_parameters = 3

    def samples(
        self, frame: ScanFrame, p: Pose, window: float, trim: float, margin: float
    ) -> Samples:
        """A square patch of side :func:`~apo_kb.sensor_geometry.features.face_patch` about
        the face's centre: where each laser plane crosses it, a segment, sampled evenly,
        each sample standing for its share of the segment's rays."""
        f, normal, u = frame.feature, frame.normal, frame.across
        side = face_patch(f.size, window, margin)
        if side <= 0:
            return no_samples()
        along = cross(frame.plane, normal)
        if float(np.linalg.norm(along)) <= TOL.planarity:
            return no_samples()
        along = along / np.linalg.norm(along)
        slope = u @ frame.plane  # the laser planes' normal, within the face
        # each plane's foot in the face (from its centre), then the part of its line in the
        # square
        foot = (frame.offset / float(slope @ slope))[:, None] * (slope @ u)[None, :]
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
        steps = (np.arange(FACE_SAMPLES_PER_LINE) + 0.5)[None, :]
        t = low[crossed, None] + steps * share[:, None]
        points = (f.centre + foot[crossed])[:, None, :] + t[..., None] * along
        count = FACE_SAMPLES_PER_LINE
        lines = np.repeat(np.flatnonzero(crossed), count)
        flat = points.reshape(-1, 3)
        # the rays a sample's share of the segment holds: its length over the rays' step
        # where they meet the face (longer than their spacing at the standoff where the
        # face is farther or slants along the line)
        step = np.linalg.norm(
            ray_step(flat, p.rays_from[lines], np.tile(normal, (len(flat), 1)), p), axis=1
        )
        return with_normal(
            flat,
            np.tile(f.directions[0], (len(share) * count, 1)),
            lines,
            p.rays_from,
            normal,
            np.repeat(share, count) / np.maximum(step, TOL.length),
        )

    def point_noise(
        self, f: PlannedFeature, p: Pose, sigma_range_mm: float, sigma_lateral_mm: float
    ) -> float:
        """The deviation of a measured point along its laser line, in ray steps: the
        range error along the view and the lateral error along the slit, each projected on
        the line's direction in the face, over the rays' step where the ray to the face's
        centre meets it (:func:`~apo_kb.sensor_geometry.pose.ray_step`)."""
        if f.normal is None:
            return 0.0
        plane = np.cross(p.view, p.slit)
        along = np.cross(plane, f.normal)
        length = float(np.linalg.norm(along))
        if length <= 0.0:
            return 0.0
        along = along / length
        sigma = math.hypot(
            sigma_range_mm * float(p.view @ along), sigma_lateral_mm * float(p.slit @ along)
        )
        step = ray_step(f.centre[None, :], p.origin[None, :], f.normal[None, :], p)
        return sigma / max(float(np.linalg.norm(step)), TOL.length)

    def measure(self, f: PlannedFeature, seen: Seen, q: FloatArray, rotation: bool) -> Measured:
        """A plane through the points on the patch, shrunk by the window so that no
        neighbouring surface of a displaced object falls in it, without those off the
        points' median level (a neighbouring face's, as long as most are the face's)."""
        assert f.normal is not None
        n, c, points = f.normal, f.centre, seen.points
        rel = points - c
        half = face_patch(f.size, seen.window, seen.margin) / 2
        in_plane = np.abs(rel @ complement_basis(2, n[None, :]).T).max(axis=1)
        chosen = points[(np.abs(rel @ n) <= seen.window) & (in_plane <= half)]
        level = (chosen - c) @ n
        if len(level):
            chosen = chosen[np.abs(level - np.median(level)) <= seen.outlier_mm]
        plane = fit_plane(chosen, seen.floor)
        at = chosen.mean(axis=0)  # on the fitted plane: its displacement along the normal
        return (
            self.rows(f, q, rotation, at),
            np.array([float(f.directions[0] @ (at - c))]),  # the row's direction, not n's sign
            np.array([[max(plane.sigma_offset**2, TOL.round_off)]]),
        )
