"""Candidate sensor poses, checked against the scene (the paper's section 5).

The laser range finder looks at the features from azimuth ``theta`` (the
direction of the laser, about the vertical, from the task's x axis) and
elevation ``elevation`` below the horizontal, at distance ``standoff`` from the
features' centre; during a scan it moves parallel to the insertion direction
(the task's z).  Candidates are ``theta`` every :data:`THETA_STEP_DEG` degrees
across the feasible range, at the lower end, middle and upper end of the
elevation range, at the middle of the standoff range.  Where the working area's depth
would leave out some of the features' points from that pose, the pose aims at a point
moved along its view instead, so that it keeps the most of them (:func:`_aim_shift`);
its laser planes are the same, and its distance from the features' centre stays in the
standoff range.

A candidate is rejected, with its reason, when the sensor body, grown to hold
its whole scan, collides with the scene (other robots included), or when a feature
has fewer than its primitive's ``min_points`` samples
(:func:`~apo_kb.primitives.samples`: where the scan's laser planes cross
it) that are within range, field of view and working area, reached by the laser, seen
by the camera, and not too steeply inclined to the laser.
"""

from __future__ import annotations

import itertools
import math
from collections import Counter
from collections.abc import Mapping, Set
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.vectors import cross
from apo_kb.models.sensor import DepthCamera, Sensor
from apo_kb.planning.instantiate import Feasible
from apo_kb.primitives import kind_of, samples
from apo_kb.primitives.planar_face import PlanarFace, patch_rays, plane_hits, sure_enough
from apo_kb.sensor_geometry.features import (
    Errors,
    PlannedFeature,
    patch_margin,
    relative_shift,
    relative_turn,
    search_window,
)
from apo_kb.sensor_geometry.pose import (
    Pose,
    max_incidence_deg,
    pose,
    ray_step,
    swept_size,
    too_steep,
    working_area,
)
from apo_kb.sensor_geometry.pose import in_view as in_view_of
from apo_kb.sensor_geometry.samples import Samples
from apo_kb.sensor_geometry.scene import SceneGeometry, sight_slack
from apo_kb.tolerance import TOL

__all__ = [
    "MISREAD_COLUMNS",
    "MISREAD_PROBES",
    "THETA_STEP_DEG",
    "Candidate",
    "azimuths",
    "candidates",
]

FloatArray = NDArray[np.float64]

MISREAD_PROBES = 8
"""Rays cast per edge sample across each ray step beyond it, for the chance that the
measurement takes the rays beyond the edge for the face's (:func:`_misreads`)."""

MISREAD_COLUMNS = 4 + MISREAD_PROBES + 1
"""Columns of :attr:`Candidate.misread`."""

ALONG_NODES = 5
"""Where a straight edge's probes (:func:`_step_probes`) start: at the nominal crossing
and at the crossings its object's displacement moves along the edge to, at the nodes of
a Gauss–Hermite rule of this many points in deviations of that move (``shift_sigma``),
whose weights average the probes' outcomes over the displacement."""

RELATIVE_NODES = 5
"""At how many relative displacements of the objects that do not move with an edge's
object its misread's probes are followed (:func:`_relative_levels`), at the nodes of a
Gauss–Hermite rule in deviations of that displacement along the sample's measured
direction."""

MISREAD_STEPS = 2
"""Ray steps beyond an edge sample over which its misread's run is followed: a depth
camera's mixed pixel needs its sub-ray beyond the first step, and a second ray may lie
within the face's tolerance too (:func:`_misreads`); a run still within it at the last
step loses the point.  On the bundled operations 2, 3 and
6 steps give the same predictions; 6 made a laser plan 1.16× as long as 2 (36.3 against
31.2 ms, medians of four alternating passes over the six, 2026-12-17)."""

THETA_STEP_DEG = 5.0
"""Spacing of the candidate azimuths."""

TURN_SIGMAS = 3.0
"""Deviations of its object's turn about the vertical through which a sample must stay
no steeper to the sensor than its limit (``max_incidence_deg``): a face within a turn of
the limit gives the scan no points in the trials where the object turns that way."""


@dataclass
class Candidate:
    """A candidate pose and what the checks found."""

    pose: Pose
    """The pose."""

    rejected: str = ""
    """Why it was rejected ("" when feasible)."""

    passing: dict[str, Samples] = field(default_factory=dict)
    """Feature id → its samples that pass every check (what the evaluation counts)."""

    covered: dict[str, FloatArray] = field(default_factory=dict)
    """Edge feature id → for each of its passing samples (rows, as in :attr:`passing`):
    how far the edge may move relative to the other objects, towards its face and towards
    the other side, before a displaced object's shadow covers the point (``inf``: not
    within three deviations; :func:`_shadows_beside`), and the deviation of that
    displacement.  Beyond it the scan shows the shadow's boundary for the edge, which
    stays where it was while the edge moves on."""

    misread: dict[str, FloatArray] = field(default_factory=dict)
    """Edge feature id → for each of its passing samples (rows, as in :attr:`passing`;
    :data:`MISREAD_COLUMNS` columns, :func:`_misreads`): how many ray steps the
    measurement moves the edge point on, on average (the first ray beyond the edge taken
    for the face's); the signed step beyond the edge along the measured direction; the
    mean move along it, in mm, of the edge point from the level off the face's plane of
    the ray taken as the face's last; then how much more the error scatters over where
    the object's displacement moves the crossing along the edge than at its mean place
    (mm²); then, at each of the :data:`MISREAD_PROBES` even fractions of a step at which
    the first ray beyond may fall past the edge, what the misread and that level add to
    the point's error along the measured direction (mm; its mean over the fractions is
    the first column times the second plus the third); last, how much the error moves per
    millimetre that the edge's object moves, along the measured direction, relative to
    the objects that do not move with it, where they decide what lies beyond the edge
    (:func:`_relative_levels`; the fourth column is what scatters beyond that)."""

    detected: dict[str, FloatArray] = field(default_factory=dict)
    """Edge feature id → for each of its passing samples (as in :attr:`passing`): how
    likely the scan has a point of the edge's face on the sample's laser line next to the
    edge, without which it shows no edge there (:func:`_face_runs`)."""

    phase_errors: dict[str, FloatArray] = field(default_factory=dict)
    """Feature id → for each of its passing samples (rows, as in :attr:`passing`), at even
    fractions of a ray step by which the rays may fall (columns): the error its points
    take from where they fall, beyond their noise (:meth:`~apo_kb.primitives.base.
    Primitive.phase_errors`; only the features that have some)."""

    probability: float | None = None
    """Predicted success probability (set by the evaluation)."""

    sigma: dict[str, float] = field(default_factory=dict)
    """Predicted standard deviation of each observed DOF after sensing (by name)."""

    @property
    def feasible(self) -> bool:
        """Whether no check rejected the candidate."""
        return not self.rejected


def _body_transform(p: Pose, origin: FloatArray, depth: float) -> FloatArray:
    """The sensor body box: local z along the view, y along the slit, behind the origin."""
    x = cross(p.slit, p.view)
    matrix = np.eye(4)
    matrix[:3, 0], matrix[:3, 1], matrix[:3, 2] = x, p.slit, p.view
    matrix[:3, 3] = origin - 0.5 * depth * p.view
    return matrix


@dataclass
class _Check:
    """The samples of one feature seen from one candidate, through the checks."""

    candidate: Candidate
    feature: PlannedFeature
    samples: Samples
    ok: NDArray[np.bool_]
    failures: list[str]
    shadow_mm: FloatArray = field(init=False)
    """Per sample (edges only): how far the edge may move towards its face and towards
    the other side before another object's shadow covers it (``inf``: not within three
    deviations of the displacement)."""
    shift_mm: FloatArray = field(init=False)
    """Per sample (edges only): the deviation of that displacement."""
    misread: FloatArray = field(init=False)
    """Per sample (edges only): :attr:`Candidate.misread`'s columns."""
    detected: FloatArray = field(init=False)
    """Per sample (edges only): how likely the nearest ray on the face's side lands on the
    face (:func:`_face_runs`)."""
    along_sigma: float = 0.0
    """The deviation of where the scan's planes cross the feature, along it, from its
    object's errors (a straight edge's ``shift_sigma``; 0 for the others)."""
    depth_mm: FloatArray = field(default_factory=lambda: np.zeros(0))
    """Per sample: its depth along the view from its line's origin, less the standoff
    (where it lies in the working area's depth, whose centre is 0)."""
    but_depth: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, dtype=bool))
    """Per sample: whether it passes every one of these checks but the working area's
    depth (which :func:`_aim_shift` may move)."""

    def __post_init__(self) -> None:
        n = len(self.ok)
        self.shadow_mm, self.shift_mm = np.full((n, 2), math.inf), np.zeros(n)
        self.misread = np.zeros((n, MISREAD_COLUMNS))
        self.detected = np.ones(n)


def _steep(
    sensor: Sensor, p: Pose, s: Samples, unit: FloatArray, normals: FloatArray
) -> NDArray[np.bool_]:
    """Which samples the sensor meets more steeply than it gives points at
    (:func:`~apo_kb.sensor_geometry.pose.too_steep`), with the surface's ``normals``: the
    laser's rays (``unit``), or a depth camera's pixel rays and its projector's."""
    lit = None
    if isinstance(sensor, DepthCamera):  # the projector must light it, not graze it
        lit = s.points - (s.origins + (p.camera - p.origin))
        lit /= np.maximum(np.linalg.norm(lit, axis=1), TOL.length)[:, None]
    return too_steep(sensor, unit, normals, lit)


def _turned(normals: FloatArray, angle: float) -> FloatArray:
    """``normals`` (rows) turned by ``angle`` (rad) about the vertical."""
    cos, sin = math.cos(angle), math.sin(angle)
    x, y = normals[:, 0], normals[:, 1]
    return np.column_stack([cos * x - sin * y, sin * x + cos * y, normals[:, 2]])


def _local_checks(
    feature: PlannedFeature,
    c: Candidate,
    sensor: Sensor,
    window: float,
    own: float,
    turn: float = 0.0,
) -> _Check:
    """Range, field of view and incidence (no ray casting); ``own``: how far the feature's
    object may move it (:func:`~apo_kb.sensor_geometry.features.feature_reaches`);
    ``turn``: the deviation of its object's turn about the vertical (rad), within
    :data:`TURN_SIGMAS` of which a sample must stay no steeper than the sensor's limit."""
    p, rng = c.pose, sensor.range
    margin = patch_margin(own, sensor.noise_at(p.standoff_mm))
    s = samples(feature, p, window, own, margin)
    rays = s.points - s.origins
    dist = np.linalg.norm(rays, axis=1)
    unit = rays / np.maximum(dist, TOL.length)[:, None]
    failures: list[str] = []
    # a laser's range is along its ray, a depth camera's along its optical axis
    reach = rays @ p.view if isinstance(sensor, DepthCamera) else dist
    in_range = (reach >= rng.min_distance_mm) & (reach <= rng.max_distance_mm)
    failures += ["out of range"] * int((~in_range).sum())
    ok = in_range
    in_view = in_view_of(sensor, p, unit)
    failures += ["outside the field of view"] * int((ok & ~in_view).sum())
    ok = ok & in_view
    along_area, depth_area = working_area(sensor, p)
    depth = rays @ p.view
    along = (rays @ p.slit) * p.standoff_mm / np.maximum(depth, TOL.length)
    in_along = np.abs(along) <= along_area / 2
    in_area = in_along & (np.abs(depth - p.standoff_mm) <= depth_area / 2)
    failures += ["outside the working area"] * int((ok & ~in_area).sum())
    before_area, ok = ok & in_along, ok & in_area
    kind = kind_of(feature)
    steep = _steep(sensor, p, s, unit, s.normals)
    if kind.facing_side_only:  # a cylinder's far side gives no points
        steep |= np.einsum("ij,ij->i", unit, s.normals) > 0
    failures += ["incidence too steep"] * int((ok & steep).sum())
    axis = feature.normal
    upright = axis is not None and abs(float(axis[2])) >= 1 - TOL.planarity
    if turn > 0 and len(s.points) and not (kind.is_round and upright):
        # a turned object meets the sensor at other angles (a round feature about an
        # upright axis is the same surface turned)
        tilted = np.zeros(len(s.points), dtype=bool)
        for sign in (1.0, -1.0):
            tilted |= _steep(sensor, p, s, unit, _turned(s.normals, sign * TURN_SIGMAS * turn))
        tilted &= ~steep
        failures += ["incidence too steep once its object turns"] * int((ok & tilted).sum())
        steep |= tilted
    if not len(s.points):
        failures.append(kind.uncrossed(feature, p, window, margin))
    check = _Check(c, feature, s, ok & ~steep, failures)
    check.depth_mm, check.but_depth = depth - p.standoff_mm, before_area & ~steep
    return check


def _aim_shift(
    checks: list[_Check], depth_area: float, limits: tuple[float, float], own: Mapping[str, float]
) -> float:
    """How far along the view to move the point a pose aims at (its laser planes stay
    the same) so that the working area's depth keeps the most of every feature's samples
    that pass the other local checks, each at least as far inside as its object's errors
    may move it (``own``: feature id → that distance): the move within ``limits`` that
    keeps the largest least share of a feature's passing weight, the smallest such move,
    0 when no move keeps more than the pose itself.

    A part larger than the working area is deep loses points at one end when the pose
    aims at the features' centre: a peg of 10 mm radius seen from 45° above has the side
    that faces the laser 14 mm nearer than its axis, beyond the bundled sensor's ±10 mm.

    Example:
        >>> import numpy as np
        >>> from types import SimpleNamespace as S
        >>> def check(name, *depth):
        ...     return S(depth_mm=np.array(depth), but_depth=np.ones(len(depth), bool),
        ...              samples=S(weight=np.ones(len(depth))), feature=S(id=name))
        >>> near, far = check("near", -14.0, -12.0, -9.0), check("far", -2.0, 0.0, 3.0)
        >>> _aim_shift([near, far], 20.0, (-50.0, 50.0), {})
        -4.0
        >>> _aim_shift([near, far], 20.0, (-50.0, 50.0), {"near": 0.5, "far": 0.5})
        -4.5
        >>> _aim_shift([far], 20.0, (-50.0, 50.0), {})
        0.0
    """
    parts = [
        (c.depth_mm[c.but_depth], c.samples.weight[c.but_depth], own.get(c.feature.id, 0.0))
        for c in checks
    ]
    if not parts or any(not len(d) for d, _, _ in parts):
        return 0.0
    half = [max(0.5 * depth_area - reach, 0.0) for _, _, reach in parts]
    slack = TOL.length * depth_area  # a sample on the window's edge, as the moves put it
    moves = np.concatenate(
        [[0.0], *(np.concatenate([d - h, d + h]) for (d, _, _), h in zip(parts, half, strict=True))]
    )
    moves = moves[(moves >= limits[0]) & (moves <= limits[1])]
    share = np.min(
        [
            ((np.abs(d[None, :] - moves[:, None]) <= h + slack) * w).sum(axis=1) / w.sum()
            for (d, w, _), h in zip(parts, half, strict=True)
        ],
        axis=0,
    )
    best = share >= share.max() - TOL.round_off
    if best[0]:
        return 0.0
    return float(moves[best][np.argmin(np.abs(moves[best]))])


def _edges_on_surfaces(
    checks: list[_Check],
    geometry: SceneGeometry,
    errors: tuple[Errors, Errors],
    bodies: Mapping[str, Set[str]],
    tolerances: Mapping[str, float],
    subrays: tuple[float, ...] = (0.0,),
    max_incidence: float | None = None,
    second_line: bool = True,
) -> None:
    """An edge's sample counts only where its face is: of two laser rays aimed a small step
    to either side across the edge (``TOL.edge_probe``), one must end on a surface there.
    A ray to the edge itself may graze past its boundary, so it cannot tell.

    And how far it may move before another object's shadow covers it
    (:func:`_shadows_beside`, with ``errors``: the environment object's and the
    manipulated object's, and ``bodies``: slot → the objects that move with it): a
    displaced object's shadow can cover the edge, and the step the scan shows there is the
    shadow's boundary, which the measurement takes for the edge (on a peg over its hole,
    such points lay 0.25 mm off the rim on average).  And how likely the measurement
    takes the first ray beyond the edge for the face's (:func:`_misreads`, with
    ``tolerances``: edge feature id → how far from its face a point counts as the
    face's)."""
    parts = [
        (check, np.flatnonzero(check.ok))
        for check in checks
        if kind_of(check.feature).is_edge and check.ok.any()
    ]
    if not parts:
        return
    origins, targets, reach = [], [], []
    for check, idx in parts:
        step = min(TOL.edge_probe * check.feature.size, TOL.edge_probe_mm)
        across = check.samples.measures[idx] * step
        for sign in (1.0, -1.0):
            origins.append(check.samples.origins[idx])
            targets.append(check.samples.points[idx] + sign * across)
            reach.append(np.full(len(idx), 0.5 * step))
    o, t = np.concatenate(origins), np.concatenate(targets)
    length = np.linalg.norm(t - o, axis=1)
    hits, _ = geometry.first_hits(o, (t - o) / length[:, None])
    # a surface there: within the sight's slack, and nearer than half the probe's step (a
    # surface farther on is the one beyond the edge, a flank below a gear's tooth top)
    landed = np.abs(hits - length) <= np.minimum(sight_slack(length), np.concatenate(reach))
    start, faces = 0, []
    for check, idx in parts:
        n = len(idx)
        sides = np.column_stack([landed[start : start + n], landed[start + n : start + 2 * n]])
        for j in np.flatnonzero(~sides.any(axis=1)):
            check.ok[idx[j]] = False
            check.failures.append("no surface beside the edge's point: the part is not there")
        faces.append(sides)
        start += 2 * n
    _shadows_beside(parts, faces, geometry, errors, bodies)
    _misreads(parts, faces, geometry, tolerances, bodies, subrays, max_incidence, second_line)
    _face_runs(parts, faces, geometry, tolerances, bodies)


COVER_STEPS = tuple(0.25 * k for k in range(1, 13))
"""How far to either side of an edge's point its face is checked for another object's
shadow, in deviations of the objects' relative displacement there
(:func:`~apo_kb.sensor_geometry.features.relative_shift`): every quarter deviation out
to three."""

COVER_PARTS = 16
"""Into how many parts :func:`_shadows_beside` cuts the step of :data:`COVER_STEPS` in
which a shadow first covers an edge's point, to place where it does within a
sixty-fourth of a deviation."""


class _Reach(NamedTuple):
    """The edge samples of one check whose face lies on one side, as
    :func:`_shadows_beside` moves them towards other objects' shadows."""

    check: _Check
    keep: NDArray[np.intp]
    """The samples."""
    sigma: FloatArray
    """The deviation of each one's relative displacement."""
    crossing: FloatArray
    """Per sample: where its line's crossing goes per unit of that displacement
    (:func:`_crossing_shift`)."""
    bend: FloatArray
    """Per sample: how the edge's turn with that displacement stretches the crossing's
    move, per unit (:func:`_crossing_shift`)."""
    towards: FloatArray
    """The signs of the two ways moved: towards the face, then the other way."""


def _covered_at(
    reaches: list[_Reach],
    moves: list[tuple[NDArray[np.intp], NDArray[np.intp], FloatArray]],
    geometry: SceneGeometry,
    bodies: Mapping[str, Set[str]],
) -> list[NDArray[np.bool_]]:
    """Per reach, per move (flat arrays: the way, 0 towards the face and 1 the other; the
    sample, an index into ``keep``; how many deviations): whether the laser's ray or the
    camera's sight to where the line then crosses the edge meets an object that does
    not move with the edge's (``bodies``: slot → the objects that move with it) short of
    it."""
    origins, targets = [], []
    for r, (way, sample, deviations) in zip(reaches, moves, strict=True):
        s, p, keep = r.check.samples, r.check.candidate.pose, r.keep[sample]
        across = r.towards[way] * deviations * r.sigma[sample]
        stretch = 1.0 + r.bend[sample] * across
        # (where the turned edge runs along the line or past it, the move is taken as
        # the unturned edge's)
        stretch = np.where(stretch > TOL.planarity, stretch, 1.0)
        point = s.points[keep] + (across / stretch)[:, None] * r.crossing[sample]
        origins += [s.origins[keep], s.origins[keep] + (p.camera - p.origin)]
        targets += [point, point]
    if not sum(len(way) for way, _, _ in moves):
        return [np.zeros(len(way), dtype=bool) for way, _, _ in moves]
    o, t = np.concatenate(origins), np.concatenate(targets)
    length = np.linalg.norm(t - o, axis=1)
    hits, objects = geometry.first_hits(o, (t - o) / length[:, None])
    blocked = hits < length - sight_slack(length)
    out, first = [], 0
    for r, (way, _, _) in zip(reaches, moves, strict=True):
        n = len(way)
        own = bodies.get(r.check.feature.slot, frozenset())
        names = objects[first : first + 2 * n]
        other = np.array([name is not None and name not in own for name in names], dtype=bool)
        out.append((blocked[first : first + 2 * n] & other).reshape(2, n).any(axis=0))
        first += 2 * n
    return out


def _shadows_beside(
    parts: list[tuple[_Check, NDArray[np.intp]]],
    faces: list[NDArray[np.bool_]],
    geometry: SceneGeometry,
    errors: tuple[Errors, Errors],
    bodies: Mapping[str, Set[str]],
) -> None:
    """How far each counted edge sample may move before the shadow of an object that does
    not move with the edge covers it (``check.shadow_mm``, one column per side).

    The edge's face is the side of the edge where the probe landed (``faces``).  At each
    of :data:`COVER_STEPS` deviations of the relative displacement along the sample's
    measured direction (``errors``: the environment object's and the manipulated
    object's, :func:`~apo_kb.sensor_geometry.features.relative_shift`) to either side of
    the edge, a ray from the laser and one from the camera are cast to where the laser
    line then crosses the edge (:func:`_crossing_shift`): on the face (where a displaced
    object's shadow on the face beside the edge reaches the edge) and off it (where the
    edge itself is when its object has moved that far the other way: under a block beside
    a hole's edge, say).  The step in which a side is first blocked is cut into
    :data:`COVER_PARTS` parts, cast again, and the side's distance is taken midway
    between the last part clear and the first blocked.  Shadows of the edge's own object
    (``bodies``) move with it and do not count.  (Until 2026-12-18 the point was moved
    straight across the edge, which is where the line crosses it only when the line runs
    across it: on a gear's flank that its line meets at 60°, the point checked lay beside
    the line, and a sample taken as covered at 0.25 mm of the gears' displacement is
    clear within three deviations along the line.  Until 2026-12-25 the distance was
    taken midway in the first blocked step itself, an eighth of a deviation from either
    end: on a gear's flank beside the other gear's tooth, whose relative displacement
    has a deviation of 0.87 mm, that placed the shadow 0.109 mm from the edge, where the
    scans find it at 0.065 and the clearance is 0.05 mm (cause 47 in
    docs/calibration.md).)"""
    steps = np.array(COVER_STEPS)
    reaches: list[_Reach] = []
    for (check, idx), sides in zip(parts, faces, strict=True):
        for column, sign in enumerate((1.0, -1.0)):
            keep = idx[np.flatnonzero(sides[:, column] & check.ok[idx])]
            moving = relative_shift(
                check.samples.points[keep], check.samples.measures[keep], errors
            )
            keep, sigma = keep[moving > 0], moving[moving > 0]
            if not len(keep):
                continue
            check.shift_mm[keep] = sigma
            turn = relative_turn(check.samples.points[keep], check.samples.measures[keep], errors)
            crossing, bend = _crossing_shift(check.samples, keep, check.candidate.pose, turn)
            reaches.append(_Reach(check, keep, sigma, crossing, bend, np.array([sign, -sign])))
    # every step, both ways (way, step, sample)
    coarse = []
    for r in reaches:
        n = len(r.keep)
        ways = np.repeat(np.arange(2), len(steps) * n)
        index = np.tile(np.arange(n), 2 * len(steps))
        coarse.append((ways, index, np.tile(np.repeat(steps, n), 2)))
    blocked = _covered_at(reaches, coarse, geometry, bodies)
    # the first blocked step of each way and sample, cut into parts
    fine, firsts = [], []
    parts_of = np.arange(1, COVER_PARTS) / COVER_PARTS
    for r, hit in zip(reaches, blocked, strict=True):
        hit = hit.reshape(2, len(steps), len(r.keep))
        first = np.where(hit.any(axis=1), hit.argmax(axis=1), -1).astype(np.intp)  # way, sample
        way, sample = np.nonzero(first >= 0)
        step = first[way, sample]
        high = steps[step]
        low = np.where(step > 0, steps[np.maximum(step - 1, 0)], 0.0)
        at = low[:, None] + (high - low)[:, None] * parts_of[None, :]  # found, parts
        fine.append(
            (
                np.repeat(way, len(parts_of)),
                np.repeat(sample, len(parts_of)),
                at.ravel(),
            )
        )
        firsts.append((way, sample, low, high))
    refined = _covered_at(reaches, fine, geometry, bodies)
    for r, hit, (way, sample, low, high) in zip(reaches, refined, firsts, strict=True):
        # the parts blocked, the step's end (blocked) last: the first one, midway back
        hit = np.column_stack([hit.reshape(len(way), len(parts_of)), np.ones(len(way), bool)])
        part = (hit.argmax(axis=1) + 0.5) / COVER_PARTS
        reach = np.full((len(r.keep), 2), math.inf)
        reach[sample, way] = (low + (high - low) * part) * r.sigma[sample]
        r.check.shadow_mm[r.keep] = np.minimum(r.check.shadow_mm[r.keep], reach)


def _crossing_shift(
    s: Samples, keep: NDArray[np.intp], p: Pose, turn: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Per sample ``keep`` of ``s``: where its laser line crosses the edge when the edge
    moves one unit along the sample's measured direction ``m``, relative to the sample's
    point, and how the edge's turn with that move stretches it (``turn``: rad per unit,
    :func:`~apo_kb.sensor_geometry.features.relative_turn`).

    The crossing moves along the line on the face's plane (step ``w``,
    :func:`~apo_kb.sensor_geometry.pose.ray_step`) by the unit over the line's share
    across the edge, ``m · w``.  An edge turned by ``r`` is crossed where its turned
    normal ``m + r (z × m)`` has moved by the unit: at ``u / (m · w + r (z × m) · w)``
    steps for a move ``u``, so ``u w / (m · w)`` over ``1 + b u`` with the bend
    ``b = turn (z × m) · w / (m · w)``.  Where the line runs along the edge (it then has
    no crossing to follow) the point moves straight across, unbent.  Until 2026-12-25
    the edge was taken as moved without turning: a screwdriver slot's crossing 7.9 mm
    from the bolt's axis, moved by the bolt's 5° deviation, was found covered by the
    blade's shadow from 0.64 mm; the turned wall's crossing is covered from 0.67 mm, as
    the scene's geometry has it (the scans' points seem to lag later still, from about
    0.85 mm, because the fit's line leans towards them: cause 50 in
    docs/calibration.md)."""
    step = ray_step(s.points[keep], s.origins[keep], s.normals[keep], p)
    measures = s.measures[keep]
    share = np.einsum("ij,ij->i", step, measures)
    length = np.linalg.norm(step, axis=1)
    across = np.abs(share) > TOL.planarity * np.maximum(length, TOL.length)
    safe = np.where(across, share, 1.0)
    way = step / safe[:, None]
    tangent = np.column_stack([-measures[:, 1], measures[:, 0], np.zeros(len(keep))])  # z × m
    bend = np.where(across, turn * np.einsum("ij,ij->i", tangent, step) / safe, 0.0)
    crossing = np.where(across[:, None], way, measures)
    return np.asarray(crossing, dtype=np.float64), np.asarray(bend, dtype=np.float64)


_Probed = tuple[_Check, NDArray[np.intp], FloatArray, FloatArray, float, FloatArray, FloatArray]
"""One feature's probes (:func:`_step_probes`): the check, the samples probed, each one's
ray step (pointing the way probed), the signed distance from the face's plane at which
each probe (starts, steps, fractions, samples) ended (NaN: no surface there, or not
seen), the feature's tolerance, the weights of the starts (:func:`_along_starts`), and
per start the other objects' relative displacement it was probed at, in deviations (0:
where they lie)."""


def _along_starts(check: _Check, keep: NDArray[np.intp]) -> tuple[FloatArray, FloatArray]:
    """Where the probes of samples ``keep`` start, and the weight of each start per sample
    (starts, samples): the nominal crossing only, or, for a straight edge whose crossings
    its object's displacement moves along it, the crossings at the :data:`ALONG_NODES`
    nodes of that move that stay on the edge, their weights renormalised: a crossing
    beyond the edge's ends is off it, which
    :meth:`~apo_kb.primitives.straight_edge.StraightEdge.enough` counts, so the probes
    say what happens where it is on it."""
    f, points = check.feature, check.samples.points[keep]
    if check.along_sigma <= 0.0 or f.direction is None:
        return points[None], np.ones((1, len(keep)))
    nodes, weights = np.polynomial.hermite_e.hermegauss(ALONG_NODES)
    d = f.direction / np.linalg.norm(f.direction)
    t = (points - f.centre) @ d
    moved = t[None, :] + nodes[:, None] * check.along_sigma
    on = np.abs(moved) <= f.size / 2
    on[ALONG_NODES // 2] = True  # the nominal crossing (node 0) is a passing sample's
    share = np.where(on, weights[:, None], 0.0)
    starts = points[None] + (np.clip(moved, -f.size / 2, f.size / 2) - t[None, :])[..., None] * d
    return np.asarray(starts, dtype=np.float64), share / share.sum(axis=0)


def _step_probes(
    parts: list[tuple[_Check, NDArray[np.intp]]],
    faces: list[NDArray[np.bool_]],
    geometry: SceneGeometry,
    tolerances: Mapping[str, float],
    bodies: Mapping[str, Set[str]],
    into_face: bool,
    steps: int = 1,
    max_incidence_deg: float | None = None,
    second_line: bool = True,
    relative: bool = False,
) -> list[_Probed]:
    """Rays cast at :data:`MISREAD_PROBES` even fractions of each of ``steps`` ray steps
    from each edge sample whose face lies on one side only (from each of its starts,
    :func:`_along_starts`), beyond the edge or (``into_face``) into its face, each with
    the second line of sight (the laser's camera, a depth camera's projector) to where it
    ends: how far from the face's plane each ends (NaN where it meets nothing or is not
    seen, or, given ``max_incidence_deg``, where the ray meets the surface more steeply,
    or, with ``second_line``, the second line does: a depth camera's dropout; a laser's
    limit is on its ray only).

    A start off the nominal crossing is where the laser line crosses the edge once the
    edge's object has moved along the edge: the line stays where it is, and so do the
    objects that do not move with the edge's (``bodies``: slot → the objects that move
    with it).  So the probes from such a start go through those other objects and meet
    only the edge's own; where a probe from the nominal crossing, at the same place on the
    line, ends on another object or is hidden by one, the probes from every start end as
    it does.  (Until 2026-12-25 the probes from the moved starts met every object where
    it lies, as if the others had moved with the edge's: on a screwdriver's slot wall at
    −5°, the probes of the line 2.9 mm from the slot's centre then ran into the
    screwdriver above it, whose side is 3 mm from its axis, and the plan lost that line's
    point in 0.23 of scans, where 400 scans lost it in none (cause 46 in
    docs/calibration.md).)

    With ``relative``, a sample some of whose probes from the nominal crossing end on
    another object or are hidden by one is followed at :data:`RELATIVE_NODES` relative
    displacements of those objects too (:func:`_relative_levels`): the feature's starts
    then run over both, relative displacements outermost, and their weights are the
    products (a feature without such a sample keeps its starts)."""
    origins, targets, cameras, owners, others = [], [], [], [], []
    fractions = (np.arange(MISREAD_PROBES) + 0.5) / MISREAD_PROBES
    ids = geometry.object_ids
    for (check, idx), sides in zip(parts, faces, strict=True):
        tolerance = tolerances.get(check.feature.id)
        chosen = (sides[:, 0] != sides[:, 1]) & check.ok[idx]  # the face on one side only
        keep = idx[chosen]
        if tolerance is None or not len(keep):
            continue
        face_sign = np.where(sides[chosen, 0], 1.0, -1.0)
        s, p = check.samples, check.candidate.pose
        step = ray_step(s.points[keep], s.origins[keep], s.normals[keep], p)
        towards = np.einsum("ij,ij->i", step, s.measures[keep])
        into = np.where(towards * face_sign > 0, 1.0, -1.0)
        step = step * (into if into_face else -into)[:, None]
        starts, weights = _along_starts(check, keep)
        # probes (starts, steps and fractions, samples): whole steps first, then fractions
        offsets = (np.arange(steps)[:, None] + fractions[None, :]).ravel()
        probes = starts[:, None] + offsets[None, :, None, None] * step[None, None]
        shape = probes.shape
        origins.append(np.broadcast_to(s.origins[keep], shape).reshape(-1, 3))
        targets.append(probes.reshape(-1, 3))
        cameras.append(
            np.broadcast_to(s.origins[keep] + (p.camera - p.origin), shape).reshape(-1, 3)
        )
        own = bodies.get(check.feature.slot)  # (not known: every object taken as its own)
        other = np.array([own is not None and name not in own for name in ids], dtype=bool)
        moved = np.arange(len(starts)) != len(starts) // 2  # the nominal crossing: middle
        through = moved[:, None, None] & other[None, None, :]
        others.append(np.broadcast_to(through, (len(starts), shape[1] * shape[2], len(ids))))
        owners.append((check, keep, step, tolerance, weights, other, probes))
    if not origins:
        return []
    o, t = np.concatenate(origins), np.concatenate(targets)
    passed = np.concatenate([a.reshape(-1, len(ids)) for a in others])
    direction = (t - o) / np.linalg.norm(t - o, axis=1)[:, None]
    hits, ended_on, surface = geometry.first_hits_past(o, direction, passed)
    found = np.isfinite(hits)
    ends = o + direction * np.where(found, hits, 0.0)[:, None]
    camera = np.concatenate(cameras)
    sight = ends - camera
    length = np.maximum(np.linalg.norm(sight, axis=1), TOL.length)
    seen, hidden_by, _ = geometry.first_hits_past(camera, sight / length[:, None], passed)
    visible = seen >= length - sight_slack(length)
    found &= visible
    found &= ~_steep_at(
        geometry, surface, direction, sight / length[:, None], max_incidence_deg, second_line
    )
    out, start = [], 0
    for check, keep, step, tolerance, weights, other, probes in owners:
        n, per = len(keep), MISREAD_PROBES * steps * len(weights)  # weights: starts, samples
        count = n * per
        normal = np.tile(check.samples.normals[keep], (per, 1))
        span = slice(start, start + count)
        level = np.einsum("ij,ij->i", ends[span] - check.feature.centre, normal)
        level = np.where(found[span], level, np.nan)
        shape = (len(weights), steps, MISREAD_PROBES, n)
        # another object that ends or hides a probe from the nominal crossing does so
        # from every start: it stays where it is on the line
        # (whether the probe then counts or not: one that meets another object too
        # steeply from the nominal crossing meets it so from every start)
        foreign = (np.isfinite(hits[span]) & _among(ended_on[span], other)) | (
            ~visible[span] & _among(hidden_by[span], other)
        )
        level, foreign = level.reshape(shape), foreign.reshape(shape)
        nominal = len(weights) // 2
        flagged = foreign[nominal].any(axis=(0, 1)) & (check.shift_mm[keep] > 0.0)
        level = np.where(foreign[nominal][None], level[nominal][None], level)
        displaced = np.zeros(len(weights))
        if relative and flagged.any():
            nodes, share = _relative_nodes()
            moved = _relative_levels(
                check,
                keep[flagged],
                probes[:, :, flagged],
                nodes,
                geometry,
                other,
                max_incidence_deg,
                second_line,
            )
            level = np.tile(level, (RELATIVE_NODES, 1, 1, 1))
            level[:, :, :, flagged] = moved.reshape(-1, steps, MISREAD_PROBES, int(flagged.sum()))
            weights = (share[:, None, None] * weights[None]).reshape(-1, len(keep))
            displaced = np.repeat(nodes, len(weights) // RELATIVE_NODES)
        out.append((check, keep, step, level, tolerance, weights, displaced))
        start += count
    return out


def _steep_at(
    geometry: SceneGeometry,
    last: FloatArray,
    directions: FloatArray,
    sight: FloatArray,
    max_incidence_deg: float | None,
    second_line: bool,
) -> NDArray[np.bool_]:
    """Which probes (rows: the unit ``directions`` they went along, from ``last``, where
    each last started, :meth:`~apo_kb.sensor_geometry.scene.SceneGeometry.first_hits_past`)
    meet the surface they end on more steeply than ``max_incidence_deg`` (none: no limit),
    or, with ``second_line``, are seen along the unit ``sight`` (from the second
    viewpoint) more steeply or from the surface's other side: a depth camera's dropout."""
    if max_incidence_deg is None:
        return np.zeros(len(directions), dtype=bool)
    normals = geometry.hit_normals(last, directions)
    facing = np.einsum("ij,ij->i", directions, normals)
    limit = math.cos(math.radians(max_incidence_deg))
    steep = np.abs(facing) < limit
    if second_line:
        lit = np.einsum("ij,ij->i", sight, normals)
        steep |= (np.abs(lit) < limit) | (np.sign(facing) != np.sign(lit))
    return np.asarray(steep)


def _relative_nodes() -> tuple[FloatArray, FloatArray]:
    """The :data:`RELATIVE_NODES` relative displacements, in deviations, and their weights
    (summing to one)."""
    nodes, weights = np.polynomial.hermite_e.hermegauss(RELATIVE_NODES)
    return nodes, weights / weights.sum()


def _relative_levels(
    check: _Check,
    keep: NDArray[np.intp],
    probes: FloatArray,
    nodes: FloatArray,
    geometry: SceneGeometry,
    other: NDArray[np.bool_],
    max_incidence_deg: float | None,
    second_line: bool,
) -> FloatArray:
    """How far from the face's plane each probe of samples ``keep`` ends (``probes``:
    starts, steps and fractions, samples, 3), where the objects that do not move with the
    edge's (``other``: a mask of the scene's objects) lie moved relative to it by each of
    ``nodes`` deviations of the samples' relative displacement along their measured
    directions (``check.shift_mm``): nodes, starts, steps and fractions, samples (NaN as
    in :func:`_step_probes`).

    In the edge's frame, the probes stay where they are and the other objects move: a
    probe ends on the edge's own objects as from its start, or on another object first,
    met by the probe from the nominal crossing (the place on the line, cause 46) moved
    the other way; and its end must be seen along the second line of sight past both.
    Where another object lights or hides what lies beyond an edge (a block above a hole
    whose shadow falls on the hole's side wall below the rim, and a depth camera's pixel
    across the rim that mixes the rim's depth with the wall's), how often the rays beyond
    count as the face's changes with where that object is (cause 52 in
    docs/calibration.md)."""
    s, p = check.samples, check.candidate.pose
    starts, m, k = probes.shape[:3]
    camera = p.camera - p.origin
    ids = len(other)

    def cast(
        origins: FloatArray, directions: FloatArray, through: NDArray[np.bool_]
    ) -> tuple[FloatArray, FloatArray]:
        """The first hits past the objects ``through`` (a mask), and where each ray last
        started."""
        hits, _, last = geometry.first_hits_past(
            origins, directions, np.broadcast_to(through, (len(origins), ids))
        )
        return hits, last

    def seen(eye: FloatArray, ends: FloatArray, through: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """Whether ``eye`` sees each of ``ends`` past the objects ``through``."""
        sight = ends - eye
        length = np.maximum(np.linalg.norm(sight, axis=1), TOL.length)
        hits, _ = cast(eye, sight / length[:, None], through)
        return np.asarray(hits >= length - sight_slack(length))

    def steep(
        directions: FloatArray, eye: FloatArray, ends: FloatArray, last: FloatArray
    ) -> NDArray[np.bool_]:
        """:func:`_steep_at` for rays ending at ``ends``, seen from ``eye``."""
        sight = ends - eye
        sight /= np.maximum(np.linalg.norm(sight, axis=1), TOL.length)[:, None]
        return _steep_at(geometry, last, directions, sight, max_incidence_deg, second_line)

    # the edge's own objects, from every start, as :func:`_step_probes` meets them
    origin = np.broadcast_to(s.origins[keep], probes.shape).reshape(-1, 3)
    direction = probes.reshape(-1, 3) - origin
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    own, own_from = cast(origin, direction, other)
    own_ends = origin + direction * np.where(np.isfinite(own), own, 0.0)[:, None]
    own_ok = np.isfinite(own) & seen(origin + camera, own_ends, other)
    own_ok &= ~steep(direction, origin + camera, own_ends, own_from)
    # the other objects, from the nominal crossing's place on the line, the same for
    # every start
    near = s.origins[keep]
    nominal = np.broadcast_to(near, probes.shape[1:]).reshape(-1, 3)
    along = probes[starts // 2].reshape(-1, 3) - nominal
    along /= np.linalg.norm(along, axis=1)[:, None]
    measures = np.broadcast_to(s.measures[keep], probes.shape[1:]).reshape(-1, 3)
    sigma = np.broadcast_to(check.shift_mm[keep], probes.shape[1:3]).ravel()
    face = s.normals[keep]
    own_level = np.einsum(
        "smkj,kj->smk", own_ends.reshape(probes.shape) - check.feature.centre, face
    )
    # every node at once: the rays moved against the objects' move (nodes, m k, 3)
    back = -(nodes[:, None, None] * sigma[None, :, None]) * measures[None]
    moved = (nominal[None] + back).reshape(-1, 3)
    rays = np.broadcast_to(along, back.shape).reshape(-1, 3)
    theirs, their_from = cast(moved, rays, ~other)
    ends = nominal[None] + along[None] * np.where(np.isfinite(theirs), theirs, 0.0).reshape(
        len(nodes), -1, 1
    )
    eye = nominal + camera
    their_ok = np.isfinite(theirs) & seen(
        np.broadcast_to(eye, back.shape).reshape(-1, 3), ends.reshape(-1, 3), other
    )
    their_ok &= seen((eye[None] + back).reshape(-1, 3), (ends + back).reshape(-1, 3), ~other)
    their_ok &= ~steep(
        rays, (eye[None] + back).reshape(-1, 3), (ends + back).reshape(-1, 3), their_from
    )
    their_level = np.einsum(
        "nmkj,kj->nmk", ends.reshape(len(nodes), m, k, 3) - check.feature.centre, face
    )
    # the edge's own end, seen past the moved objects too, unless they end it first
    mine = own.reshape(1, starts, m * k) <= theirs.reshape(len(nodes), 1, m * k)
    lit = own_ok.reshape(1, starts, m * k) & mine
    node, start, ray = np.nonzero(lit)
    flat = start * m * k + ray
    lit[node, start, ray] = seen(
        origin[flat] + camera + back[node, ray], own_ends[flat] + back[node, ray], ~other
    )
    shape = (len(nodes), starts, m, k)
    return np.where(
        mine.reshape(shape),
        np.where(lit.reshape(shape), own_level[None], np.nan),
        np.where(their_ok.reshape(len(nodes), 1, m, k), their_level[:, None], np.nan),
    )


def _among(objects: NDArray[np.intp], chosen: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """Whether each object index (−1: none) is one of ``chosen`` (a mask of the scene's
    objects)."""
    return np.asarray((objects >= 0) & chosen[np.maximum(objects, 0)])


class PixelMoves(NamedTuple):
    """Where the measured edge falls, per probe fraction and sample (:func:`pixel_moves`)."""

    moves: FloatArray
    """How many ray steps the measured edge moves beyond the edge (NaN: the point is lost)."""

    sunk: FloatArray
    """The level (signed distance from the face's plane) of the ray the measurement takes
    as the face's last: a point within the tolerance but off the plane, such as a mixed
    pixel's between the face and a near wall, lies along its ray off where the ray crosses
    the plane, and the edge point, half-way to the next ray, moves with it (NaN: lost)."""


def pixel_moves(level: FloatArray, tolerance: float, subrays: tuple[float, ...]) -> PixelMoves:
    """For each fraction of a step at which the first ray beyond an edge may fall
    (:data:`MISREAD_PROBES` of them, rows) and each sample (columns): how many ray steps the
    measured edge moves beyond the edge, from the signed distances ``level`` (steps,
    fractions, samples; NaN: no point) of the probes from the face's plane, and the level
    of the ray it then ends at.

    A ray (a pixel) gives the mean of its sub-rays' levels (``subrays``: their offsets in
    steps, ``(0.0,)`` for one ray; a depth camera's mixed pixels, two a quarter step to
    either side), of those that give a point.  It counts as the face's within
    ``tolerance``.  The measurement takes the face's last ray before the first that does
    not: the edge moves on by each ray beyond it that counts (a misread, several where a
    line runs along a rim within the tolerance), or one step back when the face's last
    ray, across the edge, does not (a mixed pixel between the face and a far surface).
    Where the rays still count as the face's at the last step probed, the line shows no
    edge near the sample, and the point is lost (NaN): a gear's tooth space shallower than
    the tolerance, the next tooth's top at the face's level (until 2026-12-18 such a run
    was taken as a move of the steps probed, and the point as found).

    Example:
        >>> near = np.full((3, 8, 1), -1.0)  # a far surface beyond the edge, but within
        >>> near.reshape(24)[:12] = -0.01  # the tolerance for a step and a half
        >>> pixel_moves(near, 0.1, (0.0,)).moves.ravel().tolist()
        [2.0, 2.0, 2.0, 2.0, 1.0, 1.0, 1.0, 1.0]
        >>> pixel_moves(near, 0.1, (0.0,)).sunk.ravel().tolist()  # the far surface's points
        [-0.01, -0.01, -0.01, -0.01, -0.01, -0.01, -0.01, -0.01]
        >>> far = np.full((3, 8, 1), -1.0)
        >>> pixel_moves(far, 0.1, (0.0,)).moves.ravel().tolist()
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        >>> mixed = pixel_moves(far, 0.1, (-0.25, 0.25))
        >>> mixed.moves.ravel().tolist()  # mixed pixels
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, -1.0]
        >>> wall = pixel_moves(np.full((3, 8, 1), -0.15), 0.1, (-0.25, 0.25))  # a near wall
        >>> wall.moves.ravel().tolist()
        [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        >>> wall.sunk.ravel().tolist()  # the mixed pixel's level, with the wall's partner
        [-0.075, -0.075, 0.0, 0.0, 0.0, 0.0, -0.075, -0.075]
        >>> nothing = np.full((3, 8, 1), np.nan)  # no point beyond: a mixed pixel is the face's
        >>> pixel_moves(nothing, 0.1, (-0.25, 0.25)).moves.ravel().tolist()
        [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        >>> along = np.full((3, 8, 1), -0.05)  # the face's level over every step probed
        >>> bool(np.isnan(pixel_moves(along, 0.1, (0.0,)).moves).all())  # no edge near: lost
        True
    """
    steps, probes, n = level.shape
    flat = level.reshape(steps * probes, n)

    def at(position: NDArray[np.intp]) -> FloatArray:
        """Levels at positions in probe intervals beyond the edge (face side: 0)."""
        inside = (position >= 0) & (position < steps * probes)
        picked = flat[np.clip(position, 0, steps * probes - 1)]
        return np.where((position < 0)[:, None], 0.0, np.where(inside[:, None], picked, np.nan))

    def ray(centre: NDArray[np.intp]) -> tuple[NDArray[np.bool_], FloatArray]:
        """Whether the ray counts as the face's, and its level."""
        parts = [at(centre + round(offset * probes)) for offset in subrays]
        stacked = np.stack(parts)
        valid = ~np.isnan(stacked)
        mean = np.where(valid, stacked, 0.0).sum(axis=0) / np.maximum(valid.sum(axis=0), 1)
        return np.asarray(valid.any(axis=0) & (np.abs(mean) <= tolerance)), mean

    first = np.arange(probes)
    moves = np.zeros((probes, n))
    going = np.ones((probes, n), dtype=bool)
    counted, last = ray(first - probes)  # the face's last ray before the edge
    for whole in range(steps):
        on, mean = ray(first + whole * probes)
        going &= on
        moves += going
        last = np.where(going, mean, last)
    back = ~counted  # the ray before it, on the face: its level is the face's
    # still the face's after the last step: the line shows no edge near the sample
    lost = np.where(going, np.nan, 0.0)
    return PixelMoves(
        lost + np.where(back, -1.0, moves),
        lost + np.where(back, 0.0, last),
    )


def _misreads(
    parts: list[tuple[_Check, NDArray[np.intp]]],
    faces: list[NDArray[np.bool_]],
    geometry: SceneGeometry,
    tolerances: Mapping[str, float],
    bodies: Mapping[str, Set[str]],
    subrays: tuple[float, ...],
    max_incidence_deg: float | None,
    second_line: bool = True,
) -> None:
    """How far, on average, the measured edge of each edge sample moves beyond the edge, in
    ray steps, and the step along the measured direction, with what the move adds to the
    point's error at each fraction of a step the first ray beyond may fall at (the
    profile the grid covariance takes, :func:`~apo_kb.planning.evaluation.ray_grid_covariance`)
    (``check.misread``, :attr:`Candidate.misread`'s columns).

    The measurement finds an edge where a laser line leaves its face: a point counts as the
    face's within a tolerance of its plane (``tolerances``).  Beyond a hole's rim the next
    ray meets the hole's far wall a little below the rim, and where that is within the
    tolerance, the wall's point is taken for the face's: the edge point moves one ray step
    on, into the hole (on a peg's hole, its far side's points lay 0.03 mm inside the rim
    on average).  Where a line runs along the rim, the rays stay within the tolerance for
    several steps.  The first ray beyond the edge falls a uniform fraction of a step past
    it (where the rays fall along the slit is random), so the mean move is the mean over
    those fractions of :func:`pixel_moves`, from rays cast across :data:`MISREAD_STEPS`
    steps beyond the edge (:func:`_step_probes`); the fractions at which the rays never
    leave the tolerance lose the point, and the sample's ``check.detected`` is multiplied
    by the share of the others (the mean move is theirs).  That share and
    :func:`_face_runs`' are taken as independent, though both depend on where the rays
    fall.  (Until 2026-12-17 one ray was cast a
    whole step beyond and the chance taken as ``t / d`` for its depth ``d``: where that
    ray met another object, such as a peg above its hole whose silhouette grazes the far
    rim, ``d`` was the peg's height above the rim and the chance 0.03 where the rays short
    of it met the wall within the tolerance.  Until 2026-12-17, late, only the first ray
    beyond was followed, as one ray: a depth camera's mixed pixel needs the sub-ray a
    quarter step past it, and a run can be longer than a step.  On the bundled operations
    the predictions are the same with 2, 3 and 6 steps; with 1, the camera's peg changes
    from 0.6816 to 0.6735.)

    Where another object decides what the probes beyond a sample meet, they are followed
    over the objects' relative displacement too (:func:`_step_probes` with ``relative``),
    and the misread's regression on it is the last column: how the point's error follows
    that displacement, per mm of the edge's object's relative to the others', along the
    measured direction; the spread is what scatters beyond it (cause 52 in
    docs/calibration.md)."""
    probed = _step_probes(
        parts,
        faces,
        geometry,
        tolerances,
        bodies,
        False,
        MISREAD_STEPS,
        max_incidence_deg,
        second_line,
        relative=True,
    )
    for check, keep, step, level, tolerance, weights, displaced in probed:
        s = check.samples
        shift = np.einsum("ij,ij->i", step, s.measures[keep])
        rays = s.points[keep] - s.origins[keep]
        # a point at level h on its ray lies h (d · m) / (d · n) along the measured direction
        # from where the ray crosses the face's plane; the edge point, half-way to the next
        # ray's crossing, half that
        facing = np.einsum("ij,ij->i", rays, s.normals[keep])
        slope = np.einsum("ij,ij->i", rays, s.measures[keep]) / np.where(
            np.abs(facing) > TOL.planarity, facing, TOL.planarity
        )
        k, steps, probes, n = level.shape  # each start's probes as samples of their own
        flat = level.transpose(1, 2, 0, 3).reshape(steps, probes, k * n)
        read = pixel_moves(flat, tolerance, subrays)
        moves, sunk = (v.reshape(probes, k, n).transpose(1, 0, 2) for v in read)
        lost = np.isnan(moves)  # (starts, fractions, samples)
        kept = np.einsum("ki,ki->i", weights, (~lost).mean(axis=1))
        total = np.einsum("ki,ki->i", weights, np.where(lost, 0.0, moves).mean(axis=1))
        depth = np.einsum("ki,ki->i", weights, np.where(lost, 0.0, sunk).mean(axis=1))
        share = np.maximum(kept, TOL.round_off)
        mean = np.column_stack([total / share, shift, 0.5 * slope * depth / share])
        # what the point's error gains at each fraction, over the starts where it is found
        # (a fraction where it is lost everywhere takes the mean), and how much more the
        # starts scatter it
        gained = shift * np.where(lost, 0.0, moves) + 0.5 * slope * np.where(lost, 0.0, sunk)
        found = weights[:, None, :] * ~lost  # (starts, fractions, samples)
        at = found.sum(axis=0)
        average = mean[:, 0] * shift + mean[:, 2]
        profile = np.where(
            at > TOL.round_off,
            (found * gained).sum(axis=0) / np.maximum(at, TOL.round_off),
            average,
        )
        # how the error follows the other objects' relative displacement (the starts'
        # outermost axis, :func:`_step_probes`), and what scatters beyond that
        u = displaced[:, None, None]
        beyond = gained - profile
        slope = (found * u * beyond).sum(axis=(0, 1)) / np.maximum(
            (found * u**2).sum(axis=(0, 1)), TOL.round_off
        )
        spread = (found * (beyond - slope * u) ** 2).sum(axis=(0, 1)) / np.maximum(
            at.sum(axis=0), TOL.round_off
        )
        sigma = check.shift_mm[keep]
        follows = np.where(sigma > 0.0, -slope / np.maximum(sigma, TOL.length), 0.0)
        check.misread[keep] = np.column_stack([mean, spread, profile.T, follows])
        check.detected[keep] *= kept


def _face_runs(
    parts: list[tuple[_Check, NDArray[np.intp]]],
    faces: list[NDArray[np.bool_]],
    geometry: SceneGeometry,
    tolerances: Mapping[str, float],
    bodies: Mapping[str, Set[str]],
) -> None:
    """How likely the scan has a point of each edge sample's face on its laser line next
    to the edge (``check.detected``).

    The measurement finds an edge where a laser line leaves its face, after a point of
    the face.  Where the face runs along the line for less than a ray step from the edge
    (the top of a gear's tooth near its tip, seen across its flank), the nearest ray on
    the face's side may fall beyond the face: then the line shows no edge there, and the
    point is lost.  The rays fall a uniform fraction of a step from the edge, so the
    chance is the share of the step, from the edge, over which a ray ends on the face
    (:func:`_step_probes` into the face), the run ending at the first probe off it,
    averaged over where the object's displacement moves the crossing along the edge
    (:func:`_along_starts`).  (Until 2026-12-18 the run was probed at the nominal
    crossing only: on seed 1's operation 118 of the study, a fixed gear's flank next to
    its root at 160°, whose run to the root shortens as the gear turns towards it, the
    sample was taken as always found, where 1,500 scans found it in 85.3 % of trials;
    0.832 now.)"""
    probed = _step_probes(parts, faces, geometry, tolerances, bodies, True)
    for check, keep, _, level, tolerance, weights, _ in probed:
        on = np.abs(np.nan_to_num(level[:, 0], nan=np.inf)) <= tolerance
        first_off = np.arange(MISREAD_PROBES)[None, :, None]
        run = np.where(~on, first_off, MISREAD_PROBES).min(axis=1)  # (starts, samples)
        check.detected[keep] *= np.einsum("ki,ki->i", weights, run) / MISREAD_PROBES


def _covered(check: _Check) -> FloatArray:
    """For each passing sample (rows): how far it may move towards its face and towards the
    other side before a shadow covers it (``inf``: not within three deviations), and the
    deviation of that displacement."""
    return np.column_stack([check.shadow_mm[check.ok], check.shift_mm[check.ok]])


def _lines_of_sight(checks: list[_Check], geometry: SceneGeometry, who: str) -> None:
    """Cast every remaining ray from the laser (or the camera) in one batch; mark blocked."""
    parts = [(check, np.flatnonzero(check.ok)) for check in checks]
    parts = [(check, idx) for check, idx in parts if len(idx)]
    if not parts:
        return
    o = np.concatenate(
        [
            check.samples.origins[idx]
            + (0.0 if who == "laser" else check.candidate.pose.camera - check.candidate.pose.origin)
            for check, idx in parts
        ]
    )
    t = np.concatenate([check.samples.points[idx] for check, idx in parts])
    # a face's sample must lie on a surface: the laser ray must end there, not pass through
    # (a feature placed where its object is not, e.g. a template's fixed coordinate on a
    # larger part); an edge's sample lies on a boundary that a ray may graze past
    blocked, missing, objects = _sight(geometry, o, t)
    start = 0
    for check, idx in parts:
        mine = blocked[start : start + len(idx)]
        for j in np.flatnonzero(mine):
            check.ok[idx[j]] = False
            check.failures.append(f"{who} line of sight blocked by {objects[start + j]}")
        if who == "laser" and not kind_of(check.feature).is_edge:
            for j in np.flatnonzero(missing[start : start + len(idx)]):
                check.ok[idx[j]] = False
                check.failures.append(
                    "no surface at the feature's point: the laser passes through it"
                )
        start += len(idx)


def _sight(
    geometry: SceneGeometry, origins: FloatArray, targets: FloatArray
) -> tuple[NDArray[np.bool_], NDArray[np.bool_], list[str | None]]:
    """Rays from ``origins`` to ``targets`` (rows) against the scene: whether something
    blocks each before its target, whether nothing is there (it passes through), and what
    each meets first."""
    length = np.linalg.norm(targets - origins, axis=1)
    hits, objects = geometry.first_hits(origins, (targets - origins) / length[:, None])
    slack = sight_slack(length)
    return hits < length - slack, hits > length + slack, list(objects)


def _patch_sight(checks: list[_Check], geometry: SceneGeometry, subrays: tuple[float, ...]) -> None:
    """A small planar face's count, ray by ray against the scene (``Samples.ray_counts``,
    :func:`~apo_kb.primitives.planar_face.patch_rays`): at each phase, the rays that meet
    its patch where its nearest sample passed, and that the scene lets give the face's
    point.  A point is the face's where each of its rays (``subrays``: a depth camera's
    pixel's, each a fraction of a step along the slit) that meets something meets the face
    first, from the sensor, and at least one of them is seen from the sensor's second
    viewpoint (the laser's camera, the depth camera's projector); a pixel one of whose
    rays meets another object first mixes the two depths, and its point lies off the face.

    The samples' checks decide at the samples' spacing (five a line): where another
    object hides part of the patch, as a gripper hides a block's face under it, a ray
    between a passing sample and a hidden one was counted by the nearest sample (cause 37
    in docs/calibration.md: a 7.7 mm block's face at 45 degrees, planned 4 or 5 pixels at
    every phase, and 0.34 of the scans gave it 3).  Where the passing samples bound enough
    rays at every phase, nothing is cast."""
    for check in checks:
        c, f = check.candidate, check.feature
        passing = c.passing[f.id]
        if c.rejected or not isinstance(kind_of(f), PlanarFace) or passing.patch_mm <= 0.0:
            continue
        if sure_enough(f, passing, c.pose):
            continue
        rays = patch_rays(f, passing, c.pose)
        phase, ray = np.nonzero(rays.counted)
        seen = np.zeros(rays.counted.shape, dtype=bool)
        if len(ray):
            mixed = np.zeros(len(ray), dtype=bool)
            lit = np.zeros(len(ray), dtype=bool)
            for sub in subrays:
                start = (
                    rays.origins[ray]
                    + rays.shifts[phase]
                    + sub * c.pose.ray_spacing_mm * c.pose.slit
                )
                target = plane_hits(f, start, rays.directions[ray])
                blocked, missing, _ = _sight(geometry, start, target)
                hidden, _, _ = _sight(geometry, start + (c.pose.camera - c.pose.origin), target)
                mixed |= blocked | missing
                lit |= ~hidden
            ok = ~mixed & lit
            seen[phase[ok], ray[ok]] = True
        c.passing[f.id] = replace(passing, ray_counts=seen.sum(axis=1), ray_phases=rays.weights)


def azimuths(low: float, high: float, step: float) -> FloatArray:
    """Candidate azimuths of ``[low, high]``: every multiple of ``step`` inside, and both ends.

    Anchored at 0 rather than at ``low``, so that a range symmetric about an axis gives a
    symmetric set, and a mirrored scene is offered the mirrored poses.

    Example:
        >>> azimuths(-12.5, 12.5, 5.0).tolist()
        [-12.5, -10.0, -5.0, 0.0, 5.0, 10.0, 12.5]
    """
    if high <= low:
        return np.array([low])
    first = math.ceil(low / step - TOL.round_off) * step
    grid = np.arange(first, high + TOL.round_off * step, step)
    values = np.concatenate([[low], grid, [high]])
    keep = np.concatenate([[True], np.diff(values) > TOL.round_off * step])
    values = values[keep]
    if values[-1] - values[-2] <= TOL.round_off * step:  # high on the grid: once
        values = values[:-1]
    unsigned: FloatArray = np.asarray(values, dtype=np.float64) + 0.0  # no -0.0
    return unsigned


def candidates(
    features: list[PlannedFeature],
    feasible: Feasible,
    sensor: Sensor,
    geometry: SceneGeometry,
    reach: float = 0.0,
    bodies: Mapping[str, Set[str]] | None = None,
    own: Mapping[str, float] | None = None,
    errors: tuple[Errors, Errors] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
    tolerances: Mapping[str, float] | None = None,
    *,
    manipulated: str,
) -> list[Candidate]:
    """Every candidate pose of the feasible set, checked (the functions named are in
    :mod:`apo_kb.sensor_geometry.features`).  ``reach`` is how far the objects may move
    relative to each other (``displacement_reach``): with the search margin, the
    measurement's search window (``search_window``), which shrinks the part of a planar
    face whose points count (``face_patch``).  ``own``: feature id → how far its object's
    errors may move it (``feature_reaches``), which trims a straight edge's ends and a
    small face's boundary.  ``errors``: the environment object's and the manipulated
    object's (``object_errors``), by which an edge moves relative to the shadows of the
    objects that do not move with it (``bodies``: slot → the objects bound to it and those
    they carry).  ``tolerances``: edge feature id → how far from its face a point counts
    as the face's (``primitives.face_tolerances``), for the edge's misreads.
    ``manipulated``: the manipulated object's slot, whose features move by its errors
    (the others by the environment object's), for where a straight edge's misreads are
    probed (:func:`_along_starts`)."""
    window = search_window(reach)
    target = np.mean([f.centre for f in features], axis=0)
    thetas = azimuths(*feasible.theta_deg, THETA_STEP_DEG)
    e_low, e_high = feasible.elevation_deg
    elevations = sorted({e_low, 0.5 * (e_low + e_high), e_high})
    standoff = 0.5 * sum(feasible.standoff_mm)
    depth = sensor.mount.body_size_mm[2]
    found, checks = [], []
    # how far the aim may move along the view: the distance to the features' centre stays
    # in the standoff range
    limits = (standoff - feasible.standoff_mm[1], standoff - feasible.standoff_mm[0])

    def collides(p: Pose) -> str:
        size = swept_size(sensor, feasible.scan_length_mm, p)
        hit = geometry.collides(size, _body_transform(p, p.origin, depth))
        return f"sensor body collides with {', '.join(hit)}" if hit else ""

    mine_of = {f.id: errors[1] if f.slot == manipulated else errors[0] for f in features}

    def checked(c: Candidate) -> list[_Check]:
        return [
            _local_checks(f, c, sensor, window, (own or {}).get(f.id, 0.0), mine_of[f.id][2])
            for f in features
        ]

    for theta, elevation in itertools.product(thetas, elevations):
        p = pose(
            target,
            float(theta),
            elevation,
            standoff,
            sensor,
            feasible.scan_length_mm,
            feasible.scan_pitch_mm,
        )
        c = Candidate(p)
        c.rejected = collides(p)
        if not c.rejected:
            mine = checked(c)
            shift = _aim_shift(mine, working_area(sensor, p)[1], limits, own or {})
            if shift:
                aimed = pose(
                    target + shift * p.view,
                    p.theta_deg,
                    elevation,
                    standoff,
                    sensor,
                    feasible.scan_length_mm,
                    feasible.scan_pitch_mm,
                )
                if not collides(aimed):
                    c = Candidate(aimed)
                    mine = checked(c)
            for check in mine:
                f = check.feature
                check.along_sigma = kind_of(f).shift_sigma(f, c.pose, mine_of[f.id])
                checks.append(check)
        found.append(c)
    _lines_of_sight(checks, geometry, "laser")
    # the simulated sensors drop a point seen too steeply: a laser's ray, a depth camera's
    # pixel ray or projector line
    _edges_on_surfaces(
        checks,
        geometry,
        errors,
        bodies or {},
        tolerances or {},
        sensor.subrays(),
        max_incidence_deg(sensor),
        isinstance(sensor, DepthCamera),
    )
    _lines_of_sight(checks, geometry, "camera")
    for check in checks:
        c, f = check.candidate, check.feature
        if kind_of(f).is_edge:
            c.covered[f.id] = _covered(check)
            c.misread[f.id] = check.misread[check.ok]
            c.detected[f.id] = check.detected[check.ok]
        count = int(check.ok.sum())
        c.passing[f.id] = check.samples.subset(check.ok)
        if count < f.min_points and not c.rejected:
            failure = Counter(check.failures).most_common(1)[0][0] if check.failures else ""
            c.rejected = f"feature {f.id}: {count} of its points pass (needs {f.min_points})" + (
                f"; {failure}" if failure else ""
            )
    _patch_sight(checks, geometry, sensor.subrays())
    for check in checks:
        c, f = check.candidate, check.feature
        if not c.rejected:
            extra = kind_of(f).phase_errors(f, c.pose, sensor, c.passing[f.id])
            if extra is not None:
                c.phase_errors[f.id] = extra
    return found
