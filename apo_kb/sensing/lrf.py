"""A simulated slit-laser range finder: laser and camera rays cast against the scene's meshes.

Each scan position gives one laser line: rays fan out in the laser plane (the plane of
the view direction and the slit), across the slit's width at the standoff.  A ray
measures the first surface it hits when that point is within range, the ray meets the
surface no more steeply than the sensor's ``max_incidence_deg``, and the camera, at the
sensor's baseline, sees it (its own ray to the point is not blocked).  Measured
points get Gaussian noise from the sensor model: ``σ_range`` along the laser ray and
``σ_lateral`` along the slit.  The random generator is passed in, so runs repeat.
Rays are cast against the trial's rigid bodies (:mod:`apo_kb.sensing.bodies`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from apo_kb.models.sensor import SlitLaser
from apo_kb.sensing.bodies import ScanLine, SimulatedSensor
from apo_kb.sensor_geometry.pose import RAYS_PER_LINE, Pose, max_incidence_deg, working_area

__all__ = ["RAYS_PER_LINE", "ScanLine", "SimulatedLRF"]

FloatArray = NDArray[np.float64]


@dataclass
class SimulatedLRF(SimulatedSensor):
    """A laser range finder over a set of meshes."""

    sensor: SlitLaser
    """The sensor model (range, noise, slit width, baseline)."""

    def scan(
        self,
        pose: Pose,
        rng: np.random.Generator | None = None,
        offsets: Mapping[str, FloatArray] | None = None,
    ) -> list[ScanLine]:
        """The laser lines of a scan at ``pose``, with noise drawn from ``rng`` (without
        one, the noise-free scan a prediction uses)."""
        rng_model, noise = self.sensor.range, self.sensor.noise
        width = pose.line_width_mm
        along = np.linspace(-width / 2, width / 2, RAYS_PER_LINE)
        area = working_area(self.sensor, pose)
        directions = pose.view[None, :] + (along / pose.standoff_mm)[:, None] * pose.slit[None, :]
        directions /= np.linalg.norm(directions, axis=1)[:, None]
        # every line's rays in one batch (ray casting per call has a fixed cost)
        lines_count = len(pose.scan)
        origins = np.repeat(pose.rays_from, RAYS_PER_LINE, axis=0)
        all_directions = np.tile(directions, (lines_count, 1))
        # rays outside the working area along the slit give no point: not cast at all
        inside = np.tile(np.abs(along) <= area[0] / 2, lines_count)
        dist = np.full(len(origins), np.inf)
        normals = np.zeros((len(origins), 3))
        dist[inside], normals[inside] = self.first_hits_normals(
            origins[inside], all_directions[inside], offsets
        )
        points = origins + all_directions * np.where(np.isfinite(dist), dist, 0.0)[:, None]
        ok = np.isfinite(dist) & (dist >= rng_model.min_distance_mm)
        # a surface the laser meets more steeply than the sensor's limit gives no point
        facing = np.abs(np.einsum("ij,ij->i", all_directions, normals))
        ok &= facing >= np.cos(np.radians(max_incidence_deg(self.sensor)))
        ok &= dist <= rng_model.max_distance_mm
        ok &= np.abs((points - origins) @ pose.view - pose.standoff_mm) <= area[1] / 2
        cameras = origins + (pose.camera - pose.origin)
        idx = np.flatnonzero(ok)
        ok[idx] = self.seen_from(cameras[idx], points[idx], offsets)
        noisy = points.copy()
        if rng is not None:
            count = len(points)
            noisy += rng.normal(0, noise.sigma_range_mm, (count, 1)) * all_directions
            noisy += rng.normal(0, noise.sigma_lateral_mm, (count, 1)) * pose.slit
        noisy[~ok] = np.nan
        lines = [
            ScanLine(origin, along, noisy[k * RAYS_PER_LINE : (k + 1) * RAYS_PER_LINE], directions)
            for k, origin in enumerate(pose.rays_from)
        ]
        return lines
