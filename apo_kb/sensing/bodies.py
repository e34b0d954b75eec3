"""Rays against the trial's rigid bodies: what every simulated sensor casts through.

Rigid bodies can be displaced from their nominal poses (the truth of a trial) by a rigid
transform each; rays are then cast against the nominal mesh in the body's own frame.  A
body is one mesh, so objects that move together (an object and the robot holding it) are
best concatenated into one: each body costs one ray-casting call per query.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import trimesh
from numpy.typing import NDArray

from apo_kb.models.sensor import Sensor
from apo_kb.sensor_geometry.pose import Pose
from apo_kb.sensor_geometry.scene import (
    RayCaster,
    RayEngine,
    default_ray_engine,
    sight_slack,
)

__all__ = ["ScanLine", "SimulatedSensor", "scan_rays"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ScanLine:
    """One line of rays of a scan: a laser line, or a row of a depth image."""

    origin: FloatArray
    """Where the line's rays start."""

    along: FloatArray
    """Position of each ray along the slit (the image's x axis) at the standoff (mm), in
    order."""

    points: FloatArray
    """Measured points (rows), NaN where the ray gave no point."""

    directions: FloatArray
    """Unit direction of each ray (rows)."""

    @property
    def valid(self) -> NDArray[np.bool_]:
        """Rays that gave a point."""
        return np.asarray(~np.isnan(self.points[:, 0]))


def scan_rays(lines: Sequence[ScanLine]) -> tuple[FloatArray, FloatArray]:
    """The rays of a scan's valid points, in the order of their points (line by line):
    where each starts and its unit direction (rows)."""
    if not lines:
        return np.zeros((0, 3)), np.zeros((0, 3))
    origins = [np.broadcast_to(line.origin, line.points.shape)[line.valid] for line in lines]
    directions = [line.directions[line.valid] for line in lines]
    return np.concatenate(origins).reshape(-1, 3), np.concatenate(directions).reshape(-1, 3)


@dataclass
class SimulatedSensor:
    """A sensor over a set of meshes: each kind of sensor scans its own way
    (:meth:`scan`)."""

    sensor: Sensor
    """The sensor model."""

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
        for caster, o, d, _ in self._in_bodies(origins, directions, offsets):
            np.minimum(best, caster.first(o, d)[0], out=best)
        return best

    def _in_bodies(
        self,
        origins: FloatArray,
        directions: FloatArray,
        offsets: Mapping[str, FloatArray] | None,
    ) -> Iterator[tuple[RayCaster, FloatArray, FloatArray, FloatArray | None]]:
        """Each body's caster with the rays in its own (displaced) frame, and its
        transform (None: at its nominal pose)."""
        for name, caster in self._casters.items():
            transform = (offsets or {}).get(name)
            o, d = origins, directions
            if transform is not None:
                inverse = np.linalg.inv(transform)
                o = origins @ inverse[:3, :3].T + inverse[:3, 3]
                d = directions @ inverse[:3, :3].T
            yield caster, o, d, transform

    def first_hits_normals(
        self,
        origins: FloatArray,
        directions: FloatArray,
        offsets: Mapping[str, FloatArray] | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """:meth:`first_hits`, and the unit normal of the surface hit (rows; zero where no
        surface is hit), bodies displaced by ``offsets``."""
        best = np.full(len(origins), np.inf)
        normals = np.zeros((len(origins), 3))
        for caster, o, d, transform in self._in_bodies(origins, directions, offsets):
            distances, faces = caster.first(o, d)
            closer = distances < best
            best[closer] = distances[closer]
            n = caster.face_normals(faces[closer])
            normals[closer] = n if transform is None else n @ transform[:3, :3].T
        return best, normals

    def seen_from(
        self,
        eye: FloatArray,
        points: FloatArray,
        offsets: Mapping[str, FloatArray] | None,
    ) -> NDArray[np.bool_]:
        """Which ``points`` (rows) ``eye`` (one per point) sees: its ray to the point is
        not blocked short of it (:func:`~apo_kb.sensor_geometry.scene.sight_slack`)."""
        to_point = points - eye
        length = np.linalg.norm(to_point, axis=1)
        seen = np.zeros(len(points), dtype=bool)
        if len(points):
            hits = self.first_hits(eye, to_point / length[:, None], offsets)
            seen = hits >= length - sight_slack(length)
        return np.asarray(seen)

    def scan(
        self,
        pose: Pose,
        rng: np.random.Generator | None = None,
        offsets: Mapping[str, FloatArray] | None = None,
    ) -> list[ScanLine]:
        """The lines of a scan at ``pose``, with noise drawn from ``rng`` (without one, the
        noise-free scan a prediction uses)."""
        raise NotImplementedError
