"""What every kind of feature does, and what each kind may do differently.

A :class:`Primitive` is one kind of feature (the ``feature`` of a sensing primitive in
the catalogue: ``planar_face``, ``straight_edge``, ...).  The planner asks it where a
scan's laser planes cross the feature (:meth:`Primitive.samples`), how far its object's
errors move it (:meth:`Primitive.reach`) and how likely a scan gives its fit the points
it needs (:meth:`Primitive.enough`); the simulated execution asks it which edge points
are the feature's (:meth:`Primitive.edge_distance`) and for its fit as a measurement
(:meth:`Primitive.measure`).  Its fit's measurement rows
(:meth:`Primitive.rows`) are those the prediction's samples give
(:func:`~apo_kb.primitives.rows.direction_rows`).

A new kind is one module beside the others with a subclass, registered in
:data:`apo_kb.primitives.PRIMITIVES`, plus its catalogue entry (``catalog/primitives/``)
and its name in ``models/features.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

from apo_kb.contact.subspace import complement_basis
from apo_kb.contact.vectors import cross, unit_rows
from apo_kb.models.sensor import Noise, Sensor
from apo_kb.primitives.counts import at_least
from apo_kb.primitives.fits import CircleFit, FittingError, point_sigma
from apo_kb.primitives.level_rule import LevelRule
from apo_kb.primitives.rows import direction_rows
from apo_kb.sensor_geometry.features import VERTICAL, Errors, PlannedFeature, own_reach
from apo_kb.sensor_geometry.pose import Pose
from apo_kb.sensor_geometry.samples import Samples
from apo_kb.tolerance import TOL

__all__ = [
    "Edge",
    "Errors",
    "LineMargin",
    "Measured",
    "Primitive",
    "ScanFrame",
    "Seen",
    "Surface",
    "centre_measured",
    "inliers",
    "presence_of",
]

FloatArray = NDArray[np.float64]

Measured = tuple[FloatArray, FloatArray, FloatArray]
"""Rows, measured values and their noise covariance, of one feature."""


@dataclass
class ScanFrame:
    """A scan's laser planes seen from one feature: what every kind's samples start from."""

    feature: PlannedFeature
    """The feature."""

    plane: FloatArray
    """Unit normal of every laser plane of the scan."""

    offset: FloatArray
    """Each laser plane's signed distance from the feature's centre."""

    normal: FloatArray
    """The feature's normal or axis (vertical when it has none)."""

    @classmethod
    def of(cls, f: PlannedFeature, p: Pose) -> ScanFrame:
        """The frame of the scan at ``p`` for ``f``."""
        plane = cross(p.view, p.slit)
        plane = plane / np.linalg.norm(plane)
        normal = f.normal if f.normal is not None else VERTICAL
        return cls(f, plane, (p.scan - f.centre) @ plane, normal)

    @cached_property
    def across(self) -> FloatArray:
        """Two unit rows spanning the plane perpendicular to :attr:`normal`."""
        return complement_basis(2, unit_rows(self.normal[None, :]))


@dataclass(frozen=True)
class Seen:
    """What one simulated scan gives a feature's fit."""

    edges: FloatArray
    """The edge points matched to the feature (rows; none for a face)."""

    points: FloatArray
    """Every valid range point of the scan (rows)."""

    window: float
    """How far from where it is expected a point is looked for (the search window)."""

    margin: float
    """How far from a small face's boundary its points are taken
    (:func:`~apo_kb.sensor_geometry.features.patch_margin`)."""

    outlier_mm: float
    """A face's point farther than this from the points' median level is left out."""

    edge_outlier_mm: float
    """An edge point farther than this from a first fit is left out of a second one."""

    floor: float = 0.0
    """The least variance of a point's error the fit claims (:meth:`Primitive.floor`)."""

    origins: FloatArray | None = None
    """Where each point's ray starts (rows, one per point), with :attr:`directions`: a
    face's points are chosen by where their rays meet its expected plane, which their
    errors do not move.  None for points without rays: chosen where they lie."""

    directions: FloatArray | None = None
    """Each point's ray's unit direction (rows, one per point; see :attr:`origins`)."""

    turn: float = math.inf
    """How far the feature's object may have turned about the vertical from where it is
    expected (rad): an edge's first line turns no more than this from the edge's
    expected direction (:func:`~apo_kb.primitives.fits.line_residuals`)."""


@dataclass(frozen=True)
class LineMargin:
    """How far an object's displacement may go before a laser line no longer meets one of
    its features: the line meets it while ``direction · (δ + r (z × centre))`` stays
    below :attr:`margin_mm`, for a displacement ``δ`` and a turn ``r`` about the vertical
    through the origin (:meth:`Primitive.line_margins`)."""

    direction: FloatArray
    """The displacement's direction that takes the line off the feature (per mm: the
    crossings' move towards the edge of the feature, in mm per mm)."""

    centre: FloatArray
    """Where the turn moves the feature from: its centre."""

    margin_mm: float
    """How far along :attr:`direction` the displacement may go."""


class Primitive:
    """One kind of feature: the defaults, which each kind overrides where it differs."""

    name: ClassVar[str]
    """The kind's name in the catalogue (``FeatureKind``)."""

    is_edge: ClassVar[bool] = False
    """Measured from the steps of the scan's lines (an edge), not from the points on a
    surface; an edge's points have the ray spacing's lateral error."""

    measures_angle: ClassVar[bool] = False
    """Its fit also gives its direction's angle about the vertical, which fixes the
    rotation when the template says so."""

    fit_parameters: ClassVar[int] = 2
    """Parameters its fit estimates from the points, reported or not (a line's offset and
    direction, a known circle's centre; a plane's offset and two tilts): its residuals'
    degrees of freedom are the points less these."""

    fit_at_centre: ClassVar[bool] = False
    """Its fit reports the feature's displacement at its nominal centre (a circle's
    centre), not at its points' centroid (a line's offset, a plane's)."""

    facing_side_only: ClassVar[bool] = False
    """Only the side that faces the laser gives points (a cylinder's far side does not)."""

    is_round: ClassVar[bool] = False
    """Round about its axis (a circle, a cylinder): turned about that axis it is the same
    surface, so its object's turn about an upright axis leaves its incidence as it was."""

    def samples(
        self, frame: ScanFrame, p: Pose, window: float, trim: float, margin: float
    ) -> Samples:
        """Where the scan at ``p`` crosses the feature (``window``, ``trim`` and ``margin``
        as :func:`apo_kb.primitives.samples` takes them)."""
        raise NotImplementedError

    def uncrossed(self, f: PlannedFeature, p: Pose, window: float, margin: float) -> str:
        """Why the scan at ``p`` gives ``f`` no sample at all (:meth:`samples` gave none;
        ``window`` and ``margin`` as it takes them)."""
        return "no laser line of the scan crosses it"

    def reach(self, f: PlannedFeature, errors: Errors) -> float:
        """How far its object's ``errors`` may move the feature where its points are taken:
        three deviations of its farthest point's displacement."""
        return own_reach(f, errors)

    def shift_sigma(self, f: PlannedFeature, p: Pose, errors: Errors) -> float:
        """Standard deviation of where the scan's planes cross the feature, along it, from
        its object's ``errors`` (0: the count of points does not depend on them)."""
        return 0.0

    def phase_errors(
        self, f: PlannedFeature, p: Pose, sensor: Sensor, passing: Samples
    ) -> FloatArray | None:
        """Per passing sample (rows), at each of several even fractions of a ray step by
        which the rays may fall (columns): the error its points take from where they fall,
        beyond their noise (None: none; a cylinder's side seen by a depth camera has some,
        :meth:`~apo_kb.primitives.cylindrical_face.CylindricalFace.phase_errors`)."""
        return None

    def turn_curvature(self, f: PlannedFeature, passing: Samples) -> FloatArray | None:
        """Per passing sample: how much farther along its measured direction ``m`` the fit
        finds the feature than its rows say, per squared radian of its object's turn about
        the vertical through the origin: the turn's second order, which the rows, linear
        in it, leave out.

        A fit that reads its offset along ``m`` at its points' centroid, and its rows
        there (a line, a plane), finds a point ``p`` of the feature turned by ``r`` at
        ``m · (R p − c)`` against the rows' ``r m · (z × R p)``: they differ by
        ``(r² / 2) m · p`` in the horizontal, so ``(m · p) / 2`` per squared radian,
        whichever way the scan's planes cross it.  (A fit read at the feature's nominal
        centre, a circle's, is not modelled: None.)

        Example (a rectangular hole's edge 10 mm from the axis, measured across it):
            >>> from apo_kb.sensor_geometry.samples import with_normal
            >>> s = with_normal(np.array([[3.0, -10.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]),
            ...                 np.array([0]), np.zeros((1, 3)), np.array([0.0, 0.0, 1.0]))
            >>> Primitive().turn_curvature(None, s).tolist()  # type: ignore[arg-type]
            [-5.0]
        """
        if self.fit_at_centre:
            return None
        m, p = passing.measures[:, :2], passing.points[:, :2]
        return np.asarray(0.5 * np.einsum("ij,ij->i", m, p), dtype=np.float64)

    def lag_residuals(
        self, f: PlannedFeature, points: FloatArray, max_turn: float
    ) -> FloatArray | None:
        """Per set of ``f``'s edge points (``points``: sets, points, coordinates; the
        points as a scan may give them, lagging behind a shadow): each point's distance
        from the line or curve by which :meth:`measure` leaves points out, where a point
        farther than ``edge_outlier_mm`` is left out and, with fewer than ``min_points``
        left, the feature is not found.  None: this kind leaves no lagging point out in a
        way that can fail its fit (a circle falls back on its first fit through them
        all)."""
        return None

    def presence(self, f: PlannedFeature, passing: Samples, errors: Errors) -> FloatArray:
        """Per passing sample: the probability that its laser line still meets the
        feature when its object is off by ``errors``, from :meth:`line_margins`
        (:func:`presence_of`; one where the displacement does not take the feature off a
        line that crosses it)."""
        return presence_of(self.line_margins(f, passing), passing, errors)

    def line_margins(self, f: PlannedFeature, passing: Samples) -> dict[int, LineMargin]:
        """Per laser line (by ``passing.line``) that its object's displacement may take
        off the feature: how far it may move first (:class:`LineMargin`).  None such
        here."""
        return {}

    def enough(
        self,
        f: PlannedFeature,
        passing: Samples,
        p: Pose,
        errors: Errors,
        rule: LevelRule | None = None,
    ) -> float:
        """The probability that the scan at ``p`` gives ``f`` at least its ``min_points``
        points, from its passing samples, when its object is off by ``errors``
        (:func:`~apo_kb.sensor_geometry.features.object_errors`), where they decide whether
        a point counts, and the median-level ``rule`` leaves them where the kind's fit
        applies it (a small planar face's; None: it leaves every point)."""
        return 1.0 if len(passing.points) >= f.min_points else 0.0

    def rows(
        self, f: PlannedFeature, q: FloatArray, rotation: bool, at: FloatArray | None = None
    ) -> FloatArray:
        """How the feature's fitted parameters depend on its object's displacement.

        Unknowns: the displacement in the observed directions ``q`` (rows) and, when
        ``rotation``, the rotation about the vertical (radians).  One row per direction
        the feature measures, at the point ``at`` (default its centre: the feature moves
        by ``t + θ z × at``), then, for a kind that :attr:`measures_angle` on a feature
        that fixes the rotation, a row for its direction's angle.
        """
        point = f.centre if at is None else at
        rows = direction_rows(f.directions, np.tile(point, (len(f.directions), 1)), q, rotation)
        if rotation and self.measures_angle and f.fixes_rotation:
            rows = np.vstack([rows, [0.0] * len(q) + [1.0]])
        return rows

    def floor(self, noise: Noise, spacing_mm: float) -> float:
        """The least variance of a point's error this kind's fit claims, from a pose
        whose rays are ``spacing_mm`` apart: the sensor's noise, and for an edge where it
        falls between two rays (:func:`~apo_kb.primitives.fits.point_sigma`, squared).
        The simulated fits and the prediction take the same."""
        return point_sigma(noise, spacing_mm if self.is_edge else 0.0) ** 2

    def edge_distance(self, f: PlannedFeature, points: FloatArray) -> FloatArray:
        """Distance of edge points from the feature's nominal edge (inf: not an edge)."""
        return np.full(len(points), np.inf)

    def measure(self, f: PlannedFeature, seen: Seen, q: FloatArray, rotation: bool) -> Measured:
        """Rows, measured values and noise of the feature, from its fit to what the scan
        gave (``q``: the observed directions, rows; ``rotation``: the rotation about the
        vertical is observed too).

        Raises:
            FittingError: too few points, or points that determine no such feature.
        """
        raise NotImplementedError


class Surface(Primitive):
    """A kind measured from the range points on a surface (a face)."""

    def enough(
        self,
        f: PlannedFeature,
        passing: Samples,
        p: Pose,
        errors: Errors,
        rule: LevelRule | None = None,
    ) -> float:
        """The rays of each laser line on the surface, counted with their phase
        (:func:`~apo_kb.primitives.counts.at_least`); a surface's points are many, and the
        median-level rule is not followed here."""
        if not len(passing.points):
            return 0.0
        lines, index = np.unique(passing.line, return_inverse=True)
        rays: FloatArray = np.zeros(len(lines))
        np.add.at(rays, index.ravel(), passing.weight)
        return at_least(rays, f.min_points)


class Edge(Primitive):
    """A kind measured from the steps of the scan's lines (an edge)."""

    is_edge = True


def presence_of(margins: dict[int, LineMargin], passing: Samples, errors: Errors) -> FloatArray:
    """Per passing sample: the probability that its laser line still meets the feature,
    ``Φ(margin / s)`` for a line of ``margins`` (``s`` the deviation of the displacement
    along the margin's direction under the object's ``errors``: per horizontal axis,
    vertical, and the turn about the vertical at the feature's centre), one for the
    others."""
    out = np.ones(len(passing.points))
    xy, z, turn = errors
    for k, m in margins.items():
        at = np.cross(VERTICAL, m.centre)  # where the rotation moves the centre
        spread = np.diag([xy**2, xy**2, z**2]) + turn**2 * np.outer(at, at)
        deviation = math.sqrt(max(float(m.direction @ spread @ m.direction), 0.0))
        out[passing.line == k] = float(ndtr(m.margin_mm / deviation)) if deviation > 0 else 1.0
    return out


def enough_for(f: PlannedFeature, points: FloatArray, fit: str) -> FloatArray:
    """``points``, when there are at least the ``min_points`` that ``f``'s sensing
    primitive asks of its fit (a catalogue may ask more than the fit's own least, as a
    depth camera's plane does: 3 parameters and one for the residual).  Before
    2026-12-18 the simulated fits took their own least: a camera's plane was fitted
    through 3 points where the plan counted 4.

    Raises:
        FittingError: fewer.
    """
    if len(points) < f.min_points:
        raise FittingError(f"a {fit} fit needs at least {f.min_points} points, got {len(points)}")
    return points


def inliers(points: FloatArray, residual: FloatArray, limit: float) -> FloatArray | None:
    """The edge points within ``limit`` of a first fit, for a second one (the others are
    another edge's); None when there is nothing to leave out or too little would stay."""
    keep = residual <= limit
    return points[keep] if 3 <= int(keep.sum()) < len(points) else None


def centre_measured(
    kind: Primitive, circle: CircleFit, f: PlannedFeature, q: FloatArray, rotation: bool
) -> Measured:
    """A fitted circle's centre displacement along the feature's measured directions."""
    d = f.directions[:, :2]
    cov = d @ circle.covariance[:2, :2] @ d.T
    values = d @ (circle.centre - f.centre[:2])
    return kind.rows(f, q, rotation, f.centre), values, cov + np.eye(len(d)) * TOL.round_off
