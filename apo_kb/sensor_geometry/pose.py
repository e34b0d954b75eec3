"""A sensor pose and its scan: where the laser range finder is, where it looks, and
where its laser lines lie (the paper's section 5).

The laser range finder looks at a target from azimuth ``theta`` (the direction of the
laser, about the vertical, from the task's x axis) and elevation below the horizontal,
at distance ``standoff``; during a scan it moves parallel to the insertion direction
(the task's z), one laser line per scan position.  The planner (``planning/``) and the
simulated sensor (``sensing/lrf.py``) both build on these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.vectors import cross
from apo_kb.models.sensor import Sensor
from apo_kb.sensor_geometry.features import VERTICAL
from apo_kb.tolerance import TOL

__all__ = [
    "RAYS_PER_LINE",
    "SCAN_POSITIONS",
    "Pose",
    "pose",
    "ray_step",
    "scan_lines",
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
    """Camera position (at the baseline from the laser, off the laser plane)."""

    scan: FloatArray
    """Laser origins of the scan (rows), parallel to the insertion direction."""

    ray_spacing_mm: float
    """Spacing of the laser's rays along the slit at the standoff."""


def scan_lines(sensor: Sensor, scan_length: float) -> int:
    """How many laser lines a scan of ``scan_length`` takes: :data:`SCAN_POSITIONS`, or as
    many as keep them ``scan_pitch_mm`` apart when the sensor gives one.

    Example:
        >>> from types import SimpleNamespace as S
        >>> lrf = S(range=S(scan_pitch_mm=2.0))
        >>> scan_lines(lrf, 20.0), scan_lines(lrf, 20.2), scan_lines(lrf, 40.0)
        (11, 12, 21)
    """
    pitch = sensor.range.scan_pitch_mm
    if pitch is None:
        return SCAN_POSITIONS
    steps = math.ceil(scan_length / pitch - TOL.round_off)
    return max(SCAN_POSITIONS, steps + 1)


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
    lines = scan_lines(sensor, scan_length)
    offsets = np.linspace(-0.5, 0.5, lines)[:, None] * scan_length * VERTICAL
    width = sensor.range.slit_width_mm or 2 * standoff * math.tan(
        math.radians(sensor.range.fov_deg / 2)
    )
    return Pose(
        theta,
        elevation,
        standoff,
        origin,
        view,
        slit,
        camera,
        origin + offsets,
        width / (RAYS_PER_LINE - 1),
    )


def working_area(sensor: Sensor, pose: Pose) -> tuple[float, float]:
    """Where a laser line keeps its points: the extent along the slit (at the standoff) and
    the depth range about the standoff, along the view (``working_area_mm``; without it, the
    whole slit and the sensor's whole range)."""
    if sensor.range.working_area_mm is not None:
        along, across = sensor.range.working_area_mm
        return float(along), float(across)
    width = pose.ray_spacing_mm * (RAYS_PER_LINE - 1)
    return width, 2 * float(sensor.range.max_distance_mm)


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
