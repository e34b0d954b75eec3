"""Candidate sensor poses, checked against the scene (the paper's section 5).

The laser range finder looks at the features from azimuth ``theta`` (the
direction of the laser, about the vertical, from the task's x axis) and
elevation ``elevation`` below the horizontal, at distance ``standoff`` from the
features' centre; during a scan it moves parallel to the insertion direction
(the task's z).  Candidates are ``theta`` every :data:`THETA_STEP_DEG` degrees
across the feasible range, at the lower end, middle and upper end of the
elevation range, at the middle of the standoff range.

A candidate is rejected, with its reason, when the sensor body, grown to hold
its whole scan, collides with the scene (other robots included), or when a feature
has fewer than its primitive's ``min_points`` sample points that are within
range and field of view, reached by the laser, seen by the camera, and not too
steeply inclined to the laser.
"""

from __future__ import annotations

import itertools
from collections import Counter
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.vectors import cross
from apo_kb.models.sensor import Sensor
from apo_kb.planning.features import PlannedFeature
from apo_kb.planning.geometry import SceneGeometry
from apo_kb.planning.instantiate import Feasible
from apo_kb.tolerance import TOL

__all__ = ["THETA_STEP_DEG", "Candidate", "Pose", "candidates", "pose"]

FloatArray = NDArray[np.float64]

THETA_STEP_DEG = 5.0
"""Spacing of the candidate azimuths."""

SCAN_POSITIONS = 11
"""Laser lines per scan (positions along the insertion direction)."""


@dataclass(frozen=True)
class Pose:
    """A sensor pose at the middle of its scan."""

    theta_deg: float
    """Azimuth of the laser."""

    elevation_deg: float
    """Angle of the view below the horizontal."""

    standoff_mm: float
    """Distance to the target."""

    origin: FloatArray
    """Laser origin."""

    view: FloatArray
    """Unit view direction (towards the target)."""

    slit: FloatArray
    """Unit direction of the laser line (horizontal, across the view)."""

    camera: FloatArray
    """Camera position (at the baseline from the laser, off the laser plane)."""

    scan: FloatArray
    """Laser origins of the scan (rows), parallel to the insertion direction."""


@dataclass
class Candidate:
    """A candidate pose and what the checks found."""

    pose: Pose
    """The pose."""

    rejected: str = ""
    """Why it was rejected ("" when feasible)."""

    seen: dict[str, int] = field(default_factory=dict)
    """Feature id → sample points that pass every check."""

    incidence_deg: dict[str, float] = field(default_factory=dict)
    """Feature id → mean incidence angle of the laser on its passing points."""

    probability: float | None = None
    """Predicted success probability (set by the evaluation)."""

    sigma: dict[str, float] = field(default_factory=dict)
    """Predicted standard deviation of each observed DOF after sensing (by name)."""

    @property
    def feasible(self) -> bool:
        """Whether no check rejected the candidate."""
        return not self.rejected


def pose(
    target: FloatArray,
    theta: float,
    elevation: float,
    standoff: float,
    sensor: Sensor,
    scan_length: float,
) -> Pose:
    """The pose looking at ``target`` from ``theta``/``elevation`` at ``standoff``."""
    t, e = np.radians(theta), np.radians(elevation)
    view = np.array([np.cos(e) * np.cos(t), np.cos(e) * np.sin(t), -np.sin(e)])
    slit = np.array([-np.sin(t), np.cos(t), 0.0])
    origin = target - standoff * view
    off_plane = cross(view, slit)
    # The camera sits off the laser plane, on its lower side: it looks at the features at a
    # shallower angle than the laser, under whatever holds the manipulated object.
    camera = origin - (sensor.baseline_mm or 0.0) * off_plane / np.linalg.norm(off_plane)
    offsets = np.linspace(-0.5, 0.5, SCAN_POSITIONS)[:, None] * scan_length * np.array([0, 0, 1])
    return Pose(theta, elevation, standoff, origin, view, slit, camera, origin + offsets)


def _swept_size(sensor: Sensor, scan_length: float, p: Pose) -> list[float]:
    """The body box grown to hold the whole scan (the motion is vertical; in the body's frame
    it has components along its x and z axes)."""
    x, y, z = sensor.mount.body_size_mm
    up = np.array([0.0, 0.0, 1.0])
    along_x = abs(float(cross(p.slit, p.view) @ up)) * scan_length
    along_z = abs(float(p.view @ up)) * scan_length
    return [x + along_x, y, z + along_z]


def _body_transform(p: Pose, origin: FloatArray, depth: float) -> FloatArray:
    """The sensor body box: local z along the view, y along the slit, behind the origin."""
    x = cross(p.slit, p.view)
    matrix = np.eye(4)
    matrix[:3, 0], matrix[:3, 1], matrix[:3, 2] = x, p.slit, p.view
    matrix[:3, 3] = origin - 0.5 * depth * p.view
    return matrix


@dataclass
class _Check:
    """The sample points of one feature seen from one candidate, through the checks."""

    candidate: Candidate
    feature: PlannedFeature
    points: FloatArray
    ok: NDArray[np.bool_]
    incidence: FloatArray
    failures: list[str]


def _local_checks(feature: PlannedFeature, c: Candidate, sensor: Sensor) -> _Check:
    """Range, field of view and incidence (no ray casting)."""
    points, normals = feature.sampled
    p, rng = c.pose, sensor.range
    rays = points - p.origin
    dist = np.linalg.norm(rays, axis=1)
    unit = rays / dist[:, None]
    failures: list[str] = []
    in_range = (dist >= rng.min_distance_mm) & (dist <= rng.max_distance_mm)
    failures += ["out of range"] * int((~in_range).sum())
    ok = in_range
    in_view = np.degrees(np.arccos(np.clip(unit @ p.view, -1, 1))) <= rng.fov_deg / 2
    failures += ["outside the field of view"] * int((ok & ~in_view).sum())
    ok = ok & in_view
    facing = np.einsum("ij,ij->i", unit, normals)
    incidence = np.degrees(np.arccos(np.clip(np.abs(facing), 0, 1)))
    steep = incidence > rng.max_incidence_deg
    if feature.kind == "cylindrical_face":  # only the side of the cylinder facing the laser
        steep |= facing > 0
    failures += ["incidence too steep"] * int((ok & steep).sum())
    return _Check(c, feature, points, ok & ~steep, incidence, failures)


def _lines_of_sight(checks: list[_Check], geometry: SceneGeometry, who: str) -> None:
    """Cast every remaining ray from the laser (or the camera) in one batch; mark blocked."""
    parts = [(check, np.flatnonzero(check.ok)) for check in checks]
    parts = [(check, idx) for check, idx in parts if len(idx)]
    if not parts:
        return
    o = np.concatenate(
        [
            np.tile(
                c.candidate.pose.origin if who == "laser" else c.candidate.pose.camera,
                (len(idx), 1),
            )
            for c, idx in parts
        ]
    )
    t = np.concatenate([c.points[idx] for c, idx in parts])
    length = np.linalg.norm(t - o, axis=1)
    hits, objects = geometry.first_hits(o, (t - o) / length[:, None])
    blocked = hits < length * (1 - TOL.visibility)
    start = 0
    for check, idx in parts:
        mine = blocked[start : start + len(idx)]
        for j in np.flatnonzero(mine):
            check.ok[idx[j]] = False
            check.failures.append(f"{who} line of sight blocked by {objects[start + j]}")
        start += len(idx)


def candidates(
    features: list[PlannedFeature], feasible: Feasible, sensor: Sensor, geometry: SceneGeometry
) -> list[Candidate]:
    """Every candidate pose of the feasible set, checked."""
    target = np.mean([f.centre for f in features], axis=0)
    low, high = feasible.theta_deg
    thetas = np.arange(low, high + TOL.round_off, THETA_STEP_DEG) if high > low else np.array([low])
    e_low, e_high = feasible.elevation_deg
    elevations = sorted({e_low, 0.5 * (e_low + e_high), e_high})
    standoff = 0.5 * sum(feasible.standoff_mm)
    depth = sensor.mount.body_size_mm[2]
    found, checks = [], []
    for theta, elevation in itertools.product(thetas, elevations):
        p = pose(target, float(theta), elevation, standoff, sensor, feasible.scan_length_mm)
        c = Candidate(p)
        found.append(c)
        hit = geometry.collides(
            _swept_size(sensor, feasible.scan_length_mm, p), _body_transform(p, p.origin, depth)
        )
        if hit:
            c.rejected = f"sensor body collides with {', '.join(hit)}"
        if not c.rejected:
            checks += [_local_checks(f, c, sensor) for f in features]
    _lines_of_sight(checks, geometry, "laser")
    _lines_of_sight(checks, geometry, "camera")
    for check in checks:
        c, f = check.candidate, check.feature
        count = int(check.ok.sum())
        c.seen[f.id] = count
        c.incidence_deg[f.id] = float(check.incidence[check.ok].mean()) if count else 90.0
        if count < f.min_points and not c.rejected:
            failure = Counter(check.failures).most_common(1)[0][0] if check.failures else ""
            c.rejected = f"feature {f.id}: {count} of its points pass (needs {f.min_points})" + (
                f"; {failure}" if failure else ""
            )
    return found
