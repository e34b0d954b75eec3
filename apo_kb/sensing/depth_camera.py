"""A simulated structured-light depth camera: pixel rays and projector rays cast against the
scene's meshes.

Each row of the image's region of interest (:func:`~apo_kb.sensor_geometry.pose.pose`) is
one line: every pixel's ray runs from the camera's centre through the pixel on the image
plane.  A pixel gives a depth where its ray meets a surface within the working distances
(along the optical axis), the projector at the baseline lights that point (its ray to it
is not blocked), and neither ray meets the surface more steeply than
``max_incidence_deg`` (dropout).  The depth gets Gaussian noise ``σ_z = a + b z²`` along
the optical axis, the point moving along the pixel's ray.

With ``mixed_pixels``, a pixel integrates its footprint: its depth is the mean of two
rays at a quarter pixel to either side of its centre along the row (of the one that gives
a depth, when only one does), so a pixel across a depth discontinuity returns a depth
between the two surfaces.  Rays are cast against the trial's rigid bodies
(:mod:`apo_kb.sensing.bodies`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.vectors import cross
from apo_kb.models.sensor import DepthCamera
from apo_kb.sensing.bodies import ScanLine, SimulatedSensor
from apo_kb.sensor_geometry.pose import Pose, pixel_rays
from apo_kb.tolerance import TOL

__all__ = ["SimulatedCamera"]

FloatArray = NDArray[np.float64]


@dataclass
class SimulatedCamera(SimulatedSensor):
    """A structured-light depth camera over a set of meshes."""

    sensor: DepthCamera
    """The sensor model (image, working distances, noise, baseline, dropout)."""

    def scan(
        self,
        pose: Pose,
        rng: np.random.Generator | None = None,
        offsets: Mapping[str, FloatArray] | None = None,
    ) -> list[ScanLine]:
        """The rows of the depth image's region of interest at ``pose``, with noise drawn
        from ``rng`` (without one, the noise-free image a prediction uses)."""
        cam, n = self.sensor, pose.rays_per_line
        down = cross(pose.view, pose.slit)
        down = down / np.linalg.norm(down)
        along = np.asarray((np.arange(n) - 0.5 * (n - 1)) * pose.ray_spacing_mm, dtype=np.float64)
        rows = (pose.scan - pose.origin) @ down  # each row's offset on the image plane
        shifts = cam.subrays()
        depth = np.zeros((len(shifts), len(rows) * n))
        valid = np.zeros((len(shifts), len(rows) * n), dtype=bool)
        centre = pixel_rays(pose, along, rows)
        for k, shift in enumerate(shifts):
            rays = (
                centre
                if shift == 0.0
                else pixel_rays(pose, along + shift * pose.ray_spacing_mm, rows)
            )
            depth[k], valid[k] = self._depths(pose, rays, offsets)
        count = valid.sum(axis=0)
        z = np.where(valid, depth, 0.0).sum(axis=0) / np.maximum(count, 1)
        ok = count > 0
        if rng is not None:
            z = z + rng.normal(0.0, 1.0, len(z)) * cam.sigma_range_mm(z)
        points = pose.origin + centre * (z / (centre @ pose.view))[:, None]
        points[~ok] = np.nan
        return [
            ScanLine(
                pose.rays_from[k],
                along,
                points[k * n : (k + 1) * n],
                centre[k * n : (k + 1) * n],
            )
            for k in range(len(rows))
        ]

    def _depths(
        self,
        pose: Pose,
        directions: FloatArray,
        offsets: Mapping[str, FloatArray] | None,
    ) -> tuple[FloatArray, NDArray[np.bool_]]:
        """Per pixel ray (unit ``directions`` from the camera's centre): its depth along the
        optical axis, and whether it gives one (in range, lit, not too steep)."""
        cam = self.sensor
        origins = np.broadcast_to(pose.origin, directions.shape)
        dist, normals = self.first_hits_normals(origins, directions, offsets)
        points = origins + directions * np.where(np.isfinite(dist), dist, 0.0)[:, None]
        z = (points - pose.origin) @ pose.view
        ok = np.isfinite(dist) & (z >= cam.range.min_distance_mm) & (z <= cam.range.max_distance_mm)
        limit = np.cos(np.radians(cam.max_incidence_deg))
        facing = np.einsum("ij,ij->i", directions, normals)
        ok &= np.abs(facing) >= limit
        projector = np.broadcast_to(pose.camera, directions.shape)
        lit = points - projector
        lit /= np.maximum(np.linalg.norm(lit, axis=1), TOL.length)[:, None]
        lit_facing = np.einsum("ij,ij->i", lit, normals)
        ok &= (np.abs(lit_facing) >= limit) & (np.sign(lit_facing) == np.sign(facing))
        idx = np.flatnonzero(ok)
        ok[idx] = self.seen_from(projector[idx], points[idx], offsets)
        return z, ok
