"""What a feature measures, through its sensing primitive (the paper's section 3).

A primitive names *how* its directions follow from the feature's geometry
(:data:`apo_kb.models.features.Measures`); this module computes them, and
decides whether a feature set measures a set of DOFs: the stacked measured
directions must span the translational DOFs to observe, and some feature must
fix the rotation when the rotation is observed.

Example:
    >>> import numpy as np
    >>> d, rotation = measured("perpendicular_in_plane", direction=[1, 0, 0],
    ...                        plane_normal=[0, 0, 1])
    >>> d.tolist(), rotation
    ([[0.0, 1.0, 0.0]], True)
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.subspace import complement_basis, float_rank, span_basis
from apo_kb.contact.vectors import DegenerateGeometryError, as_directions, cross, unit_rows
from apo_kb.exceptions import ApoKbError
from apo_kb.models.features import FeatureKind, Measures
from apo_kb.models.sensor import Noise
from apo_kb.models.task_instance import Uncertainty
from apo_kb.tolerance import TOL

__all__ = [
    "ON_FACE_SIGMAS",
    "TURN_SIGMAS",
    "VERTICAL",
    "Errors",
    "FeatureGeometryError",
    "PlannedFeature",
    "displacement_reach",
    "edge_span",
    "face_patch",
    "measured",
    "measures_all",
    "missing_directions",
    "object_errors",
    "on_face_tolerance",
    "own_reach",
    "patch_margin",
    "relative_shift",
    "relative_turn",
    "search_window",
    "smallest_spanning",
    "turn_limit",
]

FloatArray = NDArray[np.float64]

Errors = tuple[float, float, float]
"""An object's position errors: per horizontal axis, vertical (mm), about the vertical
(rad) (:func:`object_errors`)."""

VERTICAL = np.array([0.0, 0.0, 1.0])
"""The task frame's vertical: the insertion direction and the axis of the observed rotation."""


class FeatureGeometryError(ApoKbError, ValueError):
    """A feature lacks the geometry its primitive needs, or the geometry is degenerate."""


def _unit(vector: Sequence[float] | None, name: str, measures: str) -> FloatArray:
    if vector is None:
        raise FeatureGeometryError(f"a feature measured by '{measures}' needs '{name}'")
    try:
        unit: FloatArray = unit_rows(as_directions([list(vector)], name))[0]
    except DegenerateGeometryError as error:
        raise FeatureGeometryError(str(error)) from error
    return unit


def measured(
    measures: Measures,
    *,
    direction: Sequence[float] | None = None,
    plane_normal: Sequence[float] | None = None,
    axis: Sequence[float] | None = None,
    rotation_axis: Sequence[float] = (0.0, 0.0, 1.0),
) -> tuple[FloatArray, bool]:
    """Directions a feature measures (rows, orthonormal) and whether it fixes the rotation.

    Raises:
        FeatureGeometryError: when the geometry the primitive needs is missing,
            zero, or inconsistent (an edge direction not in its plane).
    """
    a = unit_rows(np.array([rotation_axis], dtype=np.float64))[0]
    if measures == "perpendicular_in_plane":
        e = _unit(direction, "direction", measures)
        n = _unit(plane_normal, "plane_normal", measures)
        if abs(float(e @ n)) > TOL.planarity:
            raise FeatureGeometryError("the edge direction does not lie in its plane")
        across = cross(n, e)
        rotation = float(np.linalg.norm(cross(e, a))) > TOL.planarity  # edge not along the axis
        return span_basis(across[None, :], 1), rotation
    if measures == "centre_in_plane":
        n = _unit(plane_normal, "plane_normal", measures)
        return complement_basis(2, n[None, :]), False
    if measures == "normal_offset":
        n = _unit(plane_normal, "plane_normal", measures)
        rotation = float(np.linalg.norm(cross(n, a))) > TOL.planarity
        return span_basis(n[None, :], 1), rotation
    c = _unit(axis, "axis", measures)
    rotation = float(np.linalg.norm(cross(c, a))) > TOL.planarity
    return complement_basis(2, c[None, :]), rotation


def missing_directions(directions: FloatArray, observe: FloatArray) -> FloatArray:
    """Orthonormal basis of the part of ``span(observe)`` that ``directions`` do not measure."""
    if len(observe) == 0:
        return np.zeros((0, 3))
    obs = span_basis(np.asarray(observe, dtype=np.float64), float_rank(np.asarray(observe)))
    if len(directions) == 0:
        return obs
    meas = span_basis(directions, float_rank(directions))
    residual = obs - (obs @ meas.T) @ meas
    rank = float_rank(residual) if np.abs(residual).max() > TOL.planarity else 0
    return span_basis(residual, rank) if rank else np.zeros((0, 3))


def measures_all(
    parts: Sequence[tuple[FloatArray, bool]], observe: FloatArray, rotation: bool
) -> bool:
    """Whether the features' measured directions span ``observe`` (and fix the rotation)."""
    stacked = np.concatenate([d for d, _ in parts]) if parts else np.zeros((0, 3))
    if len(missing_directions(stacked, observe)):
        return False
    return not rotation or any(r for _, r in parts)


@dataclass(frozen=True, eq=False)
class PlannedFeature:
    """A feature with its place in the task frame, ready for candidate checks."""

    id: str
    """Feature name (the paper's ``e1``)."""

    slot: str
    """The task model slot it belongs to."""

    kind: FeatureKind
    """Feature kind."""

    primitive: str
    """Sensing primitive id."""

    directions: FloatArray
    """Orthonormal directions (rows) it measures."""

    fixes_rotation: bool
    """Whether it measures the rotation about the vertical."""

    centre: FloatArray
    """Its centre."""

    size: float
    """Edge length, radius, or patch side."""

    direction: FloatArray | None = None
    """Straight edge direction."""

    normal: FloatArray | None = None
    """Plane normal of an edge or face; axis of a cylinder."""

    min_points: int = 2
    """Fewest points the primitive needs."""

    def moved(self, transform: FloatArray) -> PlannedFeature:
        """The feature where its object is after the rigid ``transform`` (4x4, in the task
        frame; :func:`~apo_kb.sensor_geometry.scene.pose_matrix`).

        Example:
            >>> f = PlannedFeature("e1", "peg", "circular_edge", "p", np.eye(3)[:2], False,
            ...                    np.array([1.0, 0.0, 0.0]), 5.0)
            >>> turn = np.array([[0.0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 2], [0, 0, 0, 1]])
            >>> f.moved(turn).centre.tolist()
            [0.0, 1.0, 2.0]
        """
        r, t = transform[:3, :3], transform[:3, 3]
        return replace(
            self,
            directions=self.directions @ r.T,
            centre=r @ self.centre + t,
            direction=None if self.direction is None else r @ self.direction,
            normal=None if self.normal is None else r @ self.normal,
        )

    def signature(self, observe: FloatArray) -> tuple[str, str, tuple[float, ...], bool]:
        """What the feature contributes to measuring ``observe``: slot, kind, the measured
        part of the observed subspace (as a rounded projector), and the rotation flag."""
        if len(observe):
            q = span_basis(observe, float_rank(observe))
            m = (q @ self.directions.T) @ (self.directions @ q.T)
            proj = tuple(np.round(q.T @ m @ q, 6).ravel().tolist())
        else:
            proj = ()
        return (self.slot, self.kind, proj, self.fixes_rotation)


def smallest_spanning(
    features: Sequence[PlannedFeature], observe: FloatArray, rotation: bool
) -> list[PlannedFeature] | None:
    """The smallest subset (first in order among equals) that measures ``observe`` and, when
    asked, fixes the rotation; None when no subset does."""
    for size in range(1, len(features) + 1):
        for subset in itertools.combinations(features, size):
            parts = [(f.directions, f.fixes_rotation) for f in subset]
            if measures_all(parts, observe, rotation):
                return list(subset)
    return None


def displacement_reach(features: Sequence[PlannedFeature], u: Uncertainty, rotation: bool) -> float:
    """How far a feature may be from where it is expected: three deviations of the
    position errors (and of the rotation's, at the farthest feature, when the rotation is
    observed).  Two objects' surfaces, such as an edge and the boundary of another
    object's shadow beside it, may move this far relative to each other.

    Example:
        >>> from types import SimpleNamespace as S
        >>> u = S(object_position_sigma_mm=0.1, robot_position_sigma_mm=0.03,
        ...       object_rotation_sigma_deg=0.0)
        >>> round(displacement_reach([], u, False), 6)
        0.3
    """
    reach = max((float(np.hypot(*f.centre[:2])) + f.size / 2 for f in features), default=0.0)
    turn = math.radians(u.object_rotation_sigma_deg) * reach if rotation else 0.0
    return 3 * max(u.object_position_sigma_mm, u.robot_position_sigma_mm, turn)


def search_window(reach: float) -> float:
    """How far from where it is expected a feature's points are looked for in a scan: the
    :func:`displacement_reach`, plus ``TOL.search_margin_mm``.  The measurement procedure
    uses it (``sensing/trial.py``), so the prediction does too.

    Example:
        >>> round(search_window(0.3), 6)
        1.3
    """
    return reach + TOL.search_margin_mm


def edge_span(size: float, trim: float) -> float:
    """The length of a straight edge whose points a scan's line fit uses: the edge less
    ``trim`` (:func:`apo_kb.primitives.straight_edge.edge_trim`) at each end, where its
    corner may have moved and the edge that meets it there gives points too (on a
    generated square hole, such points lay 0.3-0.4 mm off the edge, against 0.08 mm
    elsewhere).

    Example:
        >>> edge_span(10.0, 0.3), edge_span(0.5, 0.3)
        (9.4, 0.0)
    """
    return max(size - 2 * trim, 0.0)


def object_errors(
    manipulated: bool, u: Uncertainty, rotation: bool, lever_mm: float | None
) -> Errors:
    """The position errors of an object before sensing: per horizontal axis, vertical (mm),
    and about the vertical (rad, 0 when the rotation is not observed).  The manipulated
    object has the robot's (which is also the error of each correcting motion), the
    others the localisation's (horizontal only)."""
    if manipulated:
        turn = u.robot_position_sigma_mm / (lever_mm or 1.0) if rotation else 0.0
        return u.robot_position_sigma_mm, u.robot_position_sigma_mm, turn
    turn = math.radians(u.object_rotation_sigma_deg) if rotation else 0.0
    return u.object_position_sigma_mm, 0.0, turn


TURN_SIGMAS = 3.0
"""How many deviations of its object's rotation error a fitted line may turn from its
edge's direction (:func:`turn_limit`)."""


def turn_limit(manipulated: bool, u: Uncertainty, rotation: bool, lever_mm: float | None) -> float:
    """How far an object may have turned (rad): ``TURN_SIGMAS`` deviations of its
    rotation's error before sensing (:func:`object_errors`), the most that an edge's fitted
    line turns from the edge's direction
    (:func:`~apo_kb.primitives.fits.line_residuals`)."""
    return TURN_SIGMAS * object_errors(manipulated, u, rotation, lever_mm)[2]


def _turning(points: FloatArray, measures: FloatArray) -> FloatArray:
    """Per point: ``m · (z × p)``, how far the point moves along its measured direction
    per radian of its object's turn about the vertical through the origin."""
    return np.asarray(measures[:, 1] * points[:, 0] - measures[:, 0] * points[:, 1])


def relative_shift(
    points: FloatArray, measures: FloatArray, errors: tuple[Errors, Errors]
) -> FloatArray:
    """Per point (rows): the deviation of the two objects' relative displacement along the
    point's measured direction, from each object's ``errors`` (:func:`object_errors`:
    per horizontal axis, vertical, and about the vertical at the point's distance from
    the axis).  This is how far an edge of one object moves relative to the other's
    shadow.

    Example:
        >>> p, m = np.array([[10.0, 0, 0]]), np.array([[0.0, 1, 0]])
        >>> relative_shift(p, m, ((0.03, 0.0, 0.004), (0.0, 0.0, 0.0))).round(6).tolist()
        [0.05]
    """
    turning = _turning(points, measures)
    variance = np.zeros(len(points))
    for xy, z, turn in errors:
        variance = variance + (
            xy**2 * (measures[:, 0] ** 2 + measures[:, 1] ** 2)
            + (z * measures[:, 2]) ** 2
            + (turn * turning) ** 2
        )
    return np.asarray(np.sqrt(variance), dtype=np.float64)


def relative_turn(
    points: FloatArray, measures: FloatArray, errors: tuple[Errors, Errors]
) -> FloatArray:
    """Per point (rows): how far the two objects have turned relative to each other, on
    average, per millimetre of their relative displacement along the point's measured
    direction (rad/mm): ``σ_r² (m · (z × p)) / σ²``, with ``σ_r²`` the relative turn's
    variance and ``σ`` the displacement's deviation (:func:`relative_shift`); the
    Gaussian's conditional mean.  Where the displacement at a point far from the axis is
    mostly the turn, that is about one over the point's distance from the axis.

    Example (a point 10 mm out moved only by the turn):
        >>> p, m = np.array([[10.0, 0, 0]]), np.array([[0.0, 1, 0]])
        >>> relative_turn(p, m, ((0.0, 0.0, 0.004), (0.0, 0.0, 0.0))).round(6).tolist()
        [0.1]
    """
    turning = _turning(points, measures)
    spin = sum(turn**2 for _, _, turn in errors)
    variance = relative_shift(points, measures, errors) ** 2
    safe = np.where(variance > 0.0, variance, 1.0)
    return np.asarray(np.where(variance > 0.0, spin * turning / safe, 0.0), dtype=np.float64)


ON_FACE_SIGMAS = 3.0
"""A point lies on an edge's face when it is within this many deviations of the plane:
of the sensor's range error and of the face's object's vertical error combined."""


def on_face_tolerance(noise: Noise, vertical_sigma_mm: float) -> float:
    """How far from an edge's face's plane a point may lie and still be the face's
    (``ON_FACE_SIGMAS`` deviations of the range error and of the face's object's vertical
    error): what the measurement's edge events use (``sensing/events.face_events``), and
    so what the prediction of their misreads does.

    Example:
        >>> from apo_kb.models.sensor import Noise
        >>> round(on_face_tolerance(Noise(sigma_range_mm=0.03, sigma_lateral_mm=0.1), 0.04), 6)
        0.15
    """
    return ON_FACE_SIGMAS * math.hypot(noise.sigma_range_mm, vertical_sigma_mm)


def own_reach(f: PlannedFeature, errors: tuple[float, float, float]) -> float:
    """Three deviations of how far a feature's object's ``errors`` may move its farthest
    point, in any direction.

    Example:
        >>> f = PlannedFeature("f", "peg", "planar_face", "planar_face",
        ...     np.array([[0.0, 0, 1]]), False, np.array([3.0, 4, 0]), 2.0)
        >>> round(own_reach(f, (0.1, 0.0, 0.01)), 6)
        0.349857
    """
    xy, z, turn = errors
    lever = float(np.hypot(*f.centre[:2])) + f.size / 2
    return 3 * math.sqrt(xy**2 + z**2 + (turn * lever) ** 2)


def face_patch(size: float, window: float, margin: float = 0.0) -> float:
    """The side of the square of a planar face whose points a scan's plane fit uses: the
    face shrunk by the search window on every side, so that no neighbouring surface of a
    displaced object falls in it, but never less than twice the window; a face no wider
    than that is used whole less ``margin`` (:func:`patch_margin`) on every side (the
    fit's level filter then drops a neighbour's points, where there are enough of the
    face's); 0 or less: the face cannot be measured apart from its neighbours.
    Before 2026-12-16 the patch did not grow with the face: with a window of 1.3 mm, a
    2.6 mm face kept all of it and a 4 mm face only 1.4 mm.

    Example:
        >>> round(face_patch(6.0, 1.3), 6), face_patch(4.0, 1.3), face_patch(2.0, 1.3)
        (3.4, 2.6, 2.0)
        >>> round(face_patch(2.0, 1.3, 0.4), 6), round(face_patch(0.7, 1.3, 0.4), 6)
        (1.2, -0.1)
    """
    return max(size - 2 * window, min(size - 2 * margin, 2 * window))


PATCH_SIGMAS = 3.0
"""Deviations of a point's error that a face's patch keeps from the face's boundary."""


def patch_margin(reach: float, noise: Noise) -> float:
    """How far from a small face's boundary its points are taken: how far its object may
    move it (``reach``, :func:`own_reach`) and ``PATCH_SIGMAS`` deviations of a point's
    error in any direction, combined.  A point near the boundary may be a neighbouring surface's,
    moved into the face by the displacement or by the sensor's error (its lateral error
    along the slit, above all): on a generated pin of width 0.77 mm seen with a lateral
    error of 0.2 mm, the face's plane fit came out 0.15 mm low on average.

    Example:
        >>> from types import SimpleNamespace as S
        >>> round(patch_margin(0.3, S(sigma_range_mm=0.05, sigma_lateral_mm=0.1)), 3)
        0.45
    """
    point = math.hypot(noise.sigma_range_mm, noise.sigma_lateral_mm)
    return math.hypot(reach, PATCH_SIGMAS * point)
