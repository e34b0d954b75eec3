"""A sensor pose and its scan: where the sensor is, where it looks, and where its lines
of rays lie (the paper's section 5).

The laser range finder looks at a target from azimuth ``theta`` (the direction of the
laser, about the vertical, from the task's x axis) and elevation below the horizontal,
at distance ``standoff``; during a scan it moves parallel to the insertion direction
(the task's z), one laser line per scan position.

A depth camera looks at the target from the same view sphere (azimuth, elevation,
distance), its image's x axis horizontal (the laser's slit), the projector at its
baseline along that axis.  Each row of the image's region of interest is one line of
rays, all from the camera's centre; for the planner the rows' planes are taken as
parallel, ``view × slit`` their normal, spaced by the pixel's footprint at the standoff
(a row's true plane turns by its angle from the optical axis: at a feature ``Δ`` nearer
or farther than the standoff, a row ``y`` off the axis meets it ``y Δ / standoff`` away
from where the parallel plane does).  The simulated camera casts every pixel's own ray.
The planner (``planning/``) and the simulated sensors (``sensing/``) build on these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.vectors import cross
from apo_kb.models.sensor import DepthCamera, Sensor, SlitLaser
from apo_kb.sensor_geometry.features import VERTICAL
from apo_kb.tolerance import TOL

__all__ = [
    "RAYS_PER_LINE",
    "SCAN_POSITIONS",
    "Pose",
    "in_view",
    "max_incidence_deg",
    "pixel_rays",
    "pose",
    "ray_step",
    "scan_lines",
    "swept_size",
    "too_steep",
    "working_area",
]

FloatArray = NDArray[np.float64]

SCAN_POSITIONS = 11
"""Laser lines of a scan (positions along the insertion direction), at least; a sensor's
``scan_pitch_mm`` adds lines to a longer scan (:func:`scan_lines`)."""

RAYS_PER_LINE = 241
"""Rays (measured points) per laser line, spread over the slit's width at the standoff."""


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
    """Where the second line of sight starts: the laser's camera (at the baseline from the
    laser, off the laser plane), or a depth camera's projector."""

    scan: FloatArray
    """A point of each scan line's plane (rows; the planes are parallel, with the normal
    ``view × slit``): the laser's origins along the scan, parallel to the insertion
    direction."""

    ray_spacing_mm: float
    """Spacing of the laser's rays along the slit at the standoff."""

    rays_from: FloatArray
    """Where each scan line's rays start (rows, as :attr:`scan`)."""

    rays_per_line: int
    """Rays of one line, spread over :attr:`line_width_mm` at the standoff."""

    @property
    def line_width_mm(self) -> float:
        """Extent of a line's rays along the slit at the standoff."""
        return self.ray_spacing_mm * (self.rays_per_line - 1)

    def phased(self, phase: float) -> Pose:
        """The pose with its rays shifted along the slit by ``phase`` of their spacing
        (where the rays of one scan fall is random)."""
        shift = phase * self.ray_spacing_mm * self.slit
        return replace(
            self,
            origin=self.origin + shift,
            camera=self.camera + shift,
            scan=self.scan + shift,
            rays_from=self.rays_from + shift,
        )


def scan_lines(sensor: SlitLaser, scan_length: float, pitch: float | None = None) -> int:
    """How many laser lines a scan of ``scan_length`` takes: :data:`SCAN_POSITIONS`, or as
    many as keep them ``scan_pitch_mm`` apart when the sensor gives one, or ``pitch``
    apart (the template's step, for its features) where that is smaller.

    Example:
        >>> from types import SimpleNamespace as S
        >>> lrf = S(range=S(scan_pitch_mm=2.0))
        >>> scan_lines(lrf, 20.0), scan_lines(lrf, 20.2), scan_lines(lrf, 40.0)
        (11, 12, 21)
        >>> scan_lines(lrf, 20.0, pitch=0.5), scan_lines(lrf, 20.0, pitch=3.0)
        (41, 11)
    """
    given = [s for s in (sensor.range.scan_pitch_mm, pitch) if s is not None]
    if not given:
        return SCAN_POSITIONS
    steps = math.ceil(scan_length / min(given) - TOL.round_off)
    return max(SCAN_POSITIONS, steps + 1)


def pose(
    target: FloatArray,
    theta: float,
    elevation: float,
    standoff: float,
    sensor: Sensor,
    scan_length: float,
    scan_pitch: float | None = None,
) -> Pose:
    """The pose looking at ``target`` from ``theta``/``elevation`` at ``standoff``; a laser
    scans ``scan_length`` along the insertion direction, its lines at most ``scan_pitch``
    apart where given (:func:`scan_lines`), a camera reads a square region of interest of
    that side at the standoff."""
    t, e = np.radians(theta), np.radians(elevation)
    view = np.array([np.cos(e) * np.cos(t), np.cos(e) * np.sin(t), -np.sin(e)])
    slit = np.array([-np.sin(t), np.cos(t), 0.0])
    origin = target - standoff * view
    off_plane = cross(view, slit)
    if isinstance(sensor, DepthCamera):
        spacing = standoff * sensor.image.pixel_angle()
        count = math.floor(scan_length / spacing + TOL.round_off) + 1
        offsets = (np.arange(count) - 0.5 * (count - 1))[:, None] * spacing
        normal = off_plane / np.linalg.norm(off_plane)
        second = origin + sensor.baseline_mm * slit  # the projector
        scan, rays_from, per_line = origin + offsets * normal, np.tile(origin, (count, 1)), count
    else:
        # The camera sits off the laser plane, on its lower side: it looks at the features
        # at a shallower angle than the laser, under whatever holds the manipulated object.
        second = origin - (sensor.baseline_mm or 0.0) * off_plane / np.linalg.norm(off_plane)
        lines = scan_lines(sensor, scan_length, scan_pitch)
        scan = origin + np.linspace(-0.5, 0.5, lines)[:, None] * scan_length * VERTICAL
        width = sensor.range.slit_width_mm or 2 * standoff * math.tan(
            math.radians(sensor.range.fov_deg / 2)
        )
        spacing, rays_from, per_line = width / (RAYS_PER_LINE - 1), scan, RAYS_PER_LINE
    return Pose(
        theta, elevation, standoff, origin, view, slit, second, scan, spacing, rays_from, per_line
    )


def working_area(sensor: Sensor, pose: Pose) -> tuple[float, float]:
    """Where a line keeps its points: the extent along the slit (at the standoff) and the
    depth range about the standoff, along the view (a laser's ``working_area_mm``; without
    it, and for a camera's region of interest, the whole line and the sensor's whole
    range)."""
    if isinstance(sensor, SlitLaser) and sensor.range.working_area_mm is not None:
        along, across = sensor.range.working_area_mm
        return float(along), float(across)
    return pose.line_width_mm, 2 * float(sensor.range.max_distance_mm)


def in_view(sensor: Sensor, p: Pose, unit: FloatArray) -> NDArray[np.bool_]:
    """Which unit rays (rows, from the sensor) lie in its field of view: a laser's cone of
    ``fov_deg``; a camera's image, across and down it."""
    if isinstance(sensor, SlitLaser):
        angle = np.degrees(np.arccos(np.clip(unit @ p.view, -1, 1)))
        return np.asarray(angle <= sensor.range.fov_deg / 2 + TOL.angle_deg)
    depth = np.maximum(unit @ p.view, TOL.length)
    down = cross(p.view, p.slit)
    across = np.degrees(np.arctan(np.abs(unit @ p.slit) / depth))
    below = np.degrees(np.arctan(np.abs(unit @ down) / depth))
    width, height = sensor.image.fov_deg
    ok = (across <= width / 2 + TOL.angle_deg) & (below <= height / 2 + TOL.angle_deg)
    return np.asarray(ok & (unit @ p.view > 0))


def max_incidence_deg(sensor: Sensor) -> float:
    """The steepest angle between a ray and a surface's normal that still gives a point."""
    if isinstance(sensor, SlitLaser):
        return float(sensor.range.max_incidence_deg)
    return float(sensor.max_incidence_deg)


def too_steep(
    sensor: Sensor, unit: FloatArray, normals: FloatArray, lit: FloatArray | None = None
) -> NDArray[np.bool_]:
    """Which surface points (rows) the sensor gives none of, for meeting them more steeply
    than :func:`max_incidence_deg`: its rays (``unit``, from the sensor) against the
    surface's ``normals``, and a depth camera's projector's (``lit``, unit rays from it),
    which must also light the side the camera sees."""
    limit = max_incidence_deg(sensor) + TOL.angle_deg
    facing = np.einsum("ij,ij->i", unit, normals)
    steep = np.degrees(np.arccos(np.clip(np.abs(facing), 0, 1))) > limit
    if lit is not None:
        lit_facing = np.einsum("ij,ij->i", lit, normals)
        steep |= np.degrees(np.arccos(np.clip(np.abs(lit_facing), 0, 1))) > limit
        steep |= np.sign(lit_facing) != np.sign(facing)  # lit from the other side
    return np.asarray(steep)


def pixel_rays(p: Pose, along: FloatArray, rows: FloatArray) -> FloatArray:
    """Unit rays from a depth camera's centre through the pixels at ``along`` (mm along
    each row, at the standoff) of the rows ``rows`` (mm below the optical axis), row by
    row."""
    down = cross(p.view, p.slit)
    down = down / np.linalg.norm(down)
    plane = (
        p.standoff_mm * p.view[None, None, :]
        + along[None, :, None] * p.slit[None, None, :]
        + rows[:, None, None] * down[None, None, :]
    ).reshape(-1, 3)
    return np.asarray(plane / np.linalg.norm(plane, axis=1)[:, None])


def swept_size(sensor: Sensor, scan_length: float, p: Pose) -> list[float]:
    """The body box grown to hold the whole scan (the motion is vertical; in the body's frame
    it has components along its x and z axes); a camera does not move while it measures."""
    x, y, z = sensor.mount.body_size_mm
    if isinstance(sensor, DepthCamera):
        return [x, y, z]
    along_x = abs(float(cross(p.slit, p.view) @ VERTICAL)) * scan_length
    along_z = abs(float(p.view @ VERTICAL)) * scan_length
    return [x + along_x, y, z + along_z]


def ray_step(points: FloatArray, origins: FloatArray, normals: FloatArray, p: Pose) -> FloatArray:
    """Per point (rows): the step from one laser ray's end on a plane (through the point,
    with ``normals``) to the next ray's, along the slit: the rays' spacing where they meet
    it, carried along the plane.

    Example:
        >>> from types import SimpleNamespace as S
        >>> p = S(ray_spacing_mm=0.3, standoff_mm=100.0, view=np.array([0.0, 0, -1]),
        ...       slit=np.array([1.0, 0, 0]))
        >>> ray_step(np.array([[0.0, 0, 0]]), np.array([[0.0, 0, 100]]),
        ...          np.array([[0.0, 0, 1]]), p).round(6).tolist()
        [[0.3, 0.0, 0.0]]
    """
    rays = points - origins
    unit = rays / np.linalg.norm(rays, axis=1)[:, None]
    spacing = p.ray_spacing_mm * (rays @ p.view) / p.standoff_mm
    facing = np.einsum("ij,ij->i", unit, normals)
    slit_n = normals @ p.slit
    along = p.slit[None, :] - unit * (slit_n / np.where(np.abs(facing) > 0, facing, 1.0))[:, None]
    return np.asarray(spacing[:, None] * along, dtype=np.float64)
