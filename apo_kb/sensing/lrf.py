"""A simulated slit-laser range finder: laser and camera rays cast against the scene's meshes.

Each scan position gives one laser line: rays fan out in the laser plane (the plane of
the view direction and the slit), across the slit's width at the standoff.  A ray
measures the first surface it hits when that point is within range and the camera, at
the sensor's baseline, sees it (its own ray to the point is not blocked).  Measured
points get Gaussian noise from the sensor model: ``σ_range`` along the laser ray and
``σ_lateral`` along the slit.  The random generator is passed in, so runs repeat.

Rigid bodies can be displaced from their nominal poses (the truth of a trial) by a rigid
transform each; rays are then cast against the nominal mesh in the body's own frame.  A
body is one mesh, so objects that move together (an object and the robot holding it) are
best concatenated into one: each body costs one ray-casting call per query.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import trimesh
from numpy.typing import NDArray

from apo_kb.models.sensor import Sensor
from apo_kb.sensor_geometry.pose import RAYS_PER_LINE, Pose, working_area
from apo_kb.sensor_geometry.scene import RayCaster, RayEngine, default_ray_engine
from apo_kb.tolerance import TOL

__all__ = ["RAYS_PER_LINE", "ScanLine", "SimulatedLRF"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ScanLine:
    """One laser line of a scan."""

    origin: FloatArray
    """Laser origin of the line."""

    along: FloatArray
    """Position of each ray along the slit at the standoff (mm), in order."""

    points: FloatArray
    """Measured points (rows), NaN where the ray gave no point."""

    directions: FloatArray
    """Unit direction of each ray (rows)."""

    @property
    def valid(self) -> NDArray[np.bool_]:
        """Rays that gave a point."""
        return np.asarray(~np.isnan(self.points[:, 0]))


@dataclass
class SimulatedLRF:
    """A laser range finder over a set of meshes."""

    sensor: Sensor
    """The sensor model (range, noise, slit width, baseline)."""

    meshes: Mapping[str, trimesh.Trimesh]
    """Meshes at their nominal poses, by rigid body (the names ``offsets`` use)."""

    engine: RayEngine = field(default_factory=default_ray_engine)
    """Ray engine: ``embree`` or ``trimesh``."""

    @cached_property
    def _casters(self) -> dict[str, RayCaster]:
        return {k: RayCaster(m, self.engine) for k, m in self.meshes.items()}

    def build(self) -> None:
        """Build the ray casters now (otherwise built at the first scan), so that worker
        processes that inherit this simulator by forking only query them
        (:mod:`apo_kb.parallel`)."""
        _ = self._casters

    def first_hits(
        self,
        origins: FloatArray,
        directions: FloatArray,
        offsets: Mapping[str, FloatArray] | None = None,
    ) -> FloatArray:
        """Distance to the first surface along each unit ray (inf: none), bodies displaced
        by ``offsets`` (4x4 rigid transforms from their nominal poses)."""
        best = np.full(len(origins), np.inf)
        for name, caster in self._casters.items():
            transform = (offsets or {}).get(name)
            o, d = origins, directions
            if transform is not None:
                inverse = np.linalg.inv(transform)
                o = origins @ inverse[:3, :3].T + inverse[:3, 3]
                d = directions @ inverse[:3, :3].T
            np.minimum(best, caster.first(o, d)[0], out=best)
        return best

    def scan(
        self,
        pose: Pose,
        rng: np.random.Generator | None = None,
        offsets: Mapping[str, FloatArray] | None = None,
    ) -> list[ScanLine]:
        """The laser lines of a scan at ``pose``, with noise drawn from ``rng`` (without
        one, the noise-free scan a prediction uses)."""
        rng_model, noise = self.sensor.range, self.sensor.noise
        width = pose.ray_spacing_mm * (RAYS_PER_LINE - 1)
        along = np.linspace(-width / 2, width / 2, RAYS_PER_LINE)
        area = working_area(self.sensor, pose)
        directions = pose.view[None, :] + (along / pose.standoff_mm)[:, None] * pose.slit[None, :]
        directions /= np.linalg.norm(directions, axis=1)[:, None]
        # every line's rays in one batch (ray casting per call has a fixed cost)
        lines_count = len(pose.scan)
        origins = np.repeat(pose.scan, RAYS_PER_LINE, axis=0)
        all_directions = np.tile(directions, (lines_count, 1))
        # rays outside the working area along the slit give no point: not cast at all
        inside = np.tile(np.abs(along) <= area[0] / 2, lines_count)
        dist = np.full(len(origins), np.inf)
        dist[inside] = self.first_hits(origins[inside], all_directions[inside], offsets)
        points = origins + all_directions * np.where(np.isfinite(dist), dist, 0.0)[:, None]
        ok = np.isfinite(dist) & (dist >= rng_model.min_distance_mm)
        ok &= dist <= rng_model.max_distance_mm
        ok &= np.abs((points - origins) @ pose.view - pose.standoff_mm) <= area[1] / 2
        cameras = origins + (pose.camera - pose.origin)
        to_point = points - cameras
        length = np.linalg.norm(to_point, axis=1)
        idx = np.flatnonzero(ok)
        if len(idx):
            hits = self.first_hits(cameras[idx], to_point[idx] / length[idx, None], offsets)
            ok[idx] = hits >= length[idx] * (1 - TOL.visibility)
        noisy = points.copy()
        if rng is not None:
            count = len(points)
            noisy += rng.normal(0, noise.sigma_range_mm, (count, 1)) * all_directions
            noisy += rng.normal(0, noise.sigma_lateral_mm, (count, 1)) * pose.slit
        noisy[~ok] = np.nan
        lines = [
            ScanLine(origin, along, noisy[k * RAYS_PER_LINE : (k + 1) * RAYS_PER_LINE], directions)
            for k, origin in enumerate(pose.scan)
        ]
        return lines
