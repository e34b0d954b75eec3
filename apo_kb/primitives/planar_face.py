"""A planar face: a block's top, a wall.

Each laser plane crosses the face's patch in a segment; its fit is a plane through the
range points on the patch, whose offset gives the displacement along the face's normal.
The patch is a square inside the face
(:func:`~apo_kb.sensor_geometry.features.face_patch`), and the points are those whose rays
meet the face's expected plane on it (:func:`patch_points`), so the count of points
depends neither on the displacement nor on the points' own errors, only on where the rays
fall (:func:`patch_counts`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from apo_kb.contact.subspace import complement_basis
from apo_kb.contact.vectors import cross
from apo_kb.primitives.base import Measured, ScanFrame, Seen, Surface, enough_for
from apo_kb.primitives.counts import PHASES
from apo_kb.primitives.fits import fit_plane
from apo_kb.primitives.level_rule import LevelRule, kept_enough
from apo_kb.sensor_geometry.features import Errors, PlannedFeature, face_patch
from apo_kb.sensor_geometry.pose import Pose, pixel_rays, ray_step
from apo_kb.sensor_geometry.samples import Samples, no_samples, with_normal
from apo_kb.tolerance import TOL

__all__ = [
    "FACE_SAMPLES_PER_LINE",
    "PatchRays",
    "PlanarFace",
    "patch_counts",
    "patch_points",
    "patch_rays",
    "phase_cuts",
    "plane_hits",
    "sure_bound",
    "sure_enough",
]

FloatArray = NDArray[np.float64]

FACE_SAMPLES_PER_LINE = 5
"""Samples that stand for one laser line's crossing of a face."""


class PlanarFace(Surface):
    """A planar face (``planar_face``) of side ``size`` with its normal."""

    name = "planar_face"
    fit_parameters = 3

    def samples(
        self, frame: ScanFrame, p: Pose, window: float, trim: float, margin: float
    ) -> Samples:
        """A square patch of side :func:`~apo_kb.sensor_geometry.features.face_patch` about
        the face's centre: where each laser plane crosses it, a segment, sampled evenly,
        each sample standing for its share of the segment's rays."""
        return _patch_samples(frame, p, face_patch(frame.feature.size, window, margin))

    def unmeasurable(self, f: PlannedFeature, window: float, margin: float) -> str:
        """Why no scan, from any pose, can give the face a point that is surely its own
        (``window`` and ``margin`` as :meth:`samples` takes them; "": a scan can): it is
        no wider than twice its margin (:func:`face_patch`), so that none of its points
        can be told from a neighbouring surface's."""
        if face_patch(f.size, window, margin) > 0.0:
            return ""
        return (
            f"the face ({f.size:.3g} mm) is no wider than twice the margin its points keep "
            f"from its boundary ({margin:.3g} mm: its object's errors and the sensor's, "
            "three deviations each), so none can be told from a neighbouring surface's"
        )

    def uncrossed(self, f: PlannedFeature, p: Pose, window: float, margin: float) -> str:
        """Too narrow for its margin (:meth:`unmeasurable`), or no laser plane meets its
        patch: the patch lies between two of the scan's planes (narrower than their
        spacing) or beyond the last; the message gives the patch's side and by how much
        the planes miss it (along their normal)."""
        if why := self.unmeasurable(f, window, margin):
            return why
        frame = ScanFrame.of(f, p)
        side = face_patch(f.size, window, margin)
        if _segments(frame, side) is None:
            return "the scan's laser planes run along the face, not across it"
        slope = frame.across @ frame.plane  # the planes' normal, within the face
        reach = side / 2 * float(np.abs(slope).sum())  # the patch's half-extent along it
        patch = f"its patch (the {side:.3g} mm square about its centre that the fit takes)"
        if not len(frame.offset):
            return f"the scan has no line to cross {patch}"
        low, high = float(frame.offset.min()), float(frame.offset.max())
        if low > reach or high < -reach:
            miss = min(abs(low), abs(high)) - reach
            return f"{patch} lies beyond the scan's last line, {miss:.3g} mm from it"
        # the planes on either side of it (their spacing along their normal: the scan
        # steps along the insertion direction, which the normal need not be)
        above, below = frame.offset[frame.offset > reach], frame.offset[frame.offset < -reach]
        apart = float(above.min() - below.max())
        return f"{patch} lies between two of the scan's lines, {apart:.3g} mm apart"

    def enough(
        self,
        f: PlannedFeature,
        passing: Samples,
        p: Pose,
        errors: Errors,
        rule: LevelRule | None = None,
    ) -> float:
        """The rays of the scan that meet the face's patch, at a phase common to all its
        lines, through the median-level ``rule`` (:func:`patch_counts`); samples without a
        patch: :meth:`Surface.enough`."""
        if passing.patch_mm <= 0.0:
            return super().enough(f, passing, p, errors, rule)
        return patch_counts(f, passing, p, rule)

    def measure(self, f: PlannedFeature, seen: Seen, q: FloatArray, rotation: bool) -> Measured:
        """A plane through the points on the patch (:func:`patch_points`)."""
        chosen = patch_points(f, seen)
        plane = fit_plane(enough_for(f, chosen, "plane"), seen.floor)
        at = chosen.mean(axis=0)  # on the fitted plane: its displacement along the normal
        return (
            self.rows(f, q, rotation, at),
            # along the row's direction, not n's sign
            np.array([float(f.directions[0] @ (at - f.centre))]),
            np.array([[max(plane.sigma_offset**2, TOL.round_off)]]),
        )


def patch_points(f: PlannedFeature, seen: Seen) -> FloatArray:
    """The points of a scan that face ``f``'s fit takes: those whose rays meet its
    expected plane on its patch, shrunk by the window so that no neighbouring surface of a
    displaced object falls in it, within the window of the plane, and without those off
    the points' median level (a neighbouring face's, as long as most are the face's).

    A point's own error moves it along its ray (and a laser's along the slit), which has a
    part within the face: chosen where it lies, a point near the patch's boundary counts
    or not by its error, and where only one side of the patch is seen (a block's face
    whose top the gripper hides) the points that come in err towards the sensor and those
    that go out away from it, so the plane came out in front of the face (cause 37 in
    docs/calibration.md: 0.012 mm on a 15 mm block's face, a depth camera's noise x2.9).
    Chosen by their rays, as a camera's pixels in the image, they are not; a point must
    still lie within the window of the patch (a pixel whose ray crosses the patch but whose
    depth is another surface's, as a flying pixel beside a face the camera cannot see, lies
    beyond it).  Points without rays (``seen.origins`` None) are chosen where they lie."""
    assert f.normal is not None
    n, c, points = f.normal, f.centre, seen.points
    axes = complement_basis(2, n[None, :])
    rel = points - c
    half = face_patch(f.size, seen.window, seen.margin) / 2
    lies = np.abs(rel @ axes.T).max(axis=1)
    on = lies <= half
    if seen.origins is not None and seen.directions is not None:
        crossing = plane_hits(f, seen.origins, seen.directions) - c
        with np.errstate(invalid="ignore"):  # a ray along the plane meets it nowhere (NaN)
            on = np.abs(crossing @ axes.T).max(axis=1) <= half
        on &= lies <= half + seen.window  # not a point beyond the face (a flying pixel's)
    chosen = points[(np.abs(rel @ n) <= seen.window) & on]
    level = (chosen - c) @ n
    if len(level):
        chosen = chosen[np.abs(level - np.median(level)) <= seen.outlier_mm]
    return np.asarray(chosen)


def _segments(
    frame: ScanFrame, side: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None:
    """Where each laser plane's line runs in the face, and where it crosses the square of
    ``side`` about the face's centre: the lines' direction (3-D), each line's foot (the
    point nearest the centre, from it, 3-D), and the distances along the line from the
    foot at which it enters and leaves the square (``low > high``: it misses it).  None:
    the planes run along the face."""
    normal, u = frame.normal, frame.across
    along = cross(frame.plane, normal)
    if float(np.linalg.norm(along)) <= TOL.planarity:
        return None
    along = along / np.linalg.norm(along)
    slope = u @ frame.plane  # the laser planes' normal, within the face
    # each plane's foot in the face (from its centre), then the part of its line in the
    # square
    foot = (frame.offset / float(slope @ slope))[:, None] * (slope @ u)[None, :]
    start, direction = foot @ u.T, u @ along  # in the face's axes
    half = side / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - start) / direction
        t2 = (half - start) / direction
    inside = np.abs(start) <= half  # lines parallel to an axis: inside its band, or not
    low = np.where(
        np.isnan(t1) | np.isinf(t1), np.where(inside, -np.inf, np.inf), np.minimum(t1, t2)
    )
    high = np.where(
        np.isnan(t2) | np.isinf(t2), np.where(inside, np.inf, -np.inf), np.maximum(t1, t2)
    )
    return along, foot, low.max(axis=1), high.min(axis=1)


def _patch_samples(frame: ScanFrame, p: Pose, side: float) -> Samples:
    """:meth:`PlanarFace.samples` on the square of ``side``."""
    f, normal = frame.feature, frame.normal
    lines_in = _segments(frame, side) if side > 0 else None
    if lines_in is None:
        return no_samples()
    along, foot, low, high = lines_in
    crossed = high - low > TOL.length
    share = (high - low)[crossed] / FACE_SAMPLES_PER_LINE
    steps = (np.arange(FACE_SAMPLES_PER_LINE) + 0.5)[None, :]
    t = low[crossed, None] + steps * share[:, None]
    points = (f.centre + foot[crossed])[:, None, :] + t[..., None] * along
    count = FACE_SAMPLES_PER_LINE
    lines = np.repeat(np.flatnonzero(crossed), count)
    flat = points.reshape(-1, 3)
    # the rays a sample's share of the segment holds: its length over the rays' step
    # where they meet the face (longer than their spacing at the standoff where the
    # face is farther or slants along the line)
    step = np.linalg.norm(
        ray_step(flat, p.rays_from[lines], np.tile(normal, (len(flat), 1)), p), axis=1
    )
    return replace(
        with_normal(
            flat,
            np.tile(f.directions[0], (len(share) * count, 1)),
            lines,
            p.rays_from,
            normal,
            np.repeat(share, count) / np.maximum(step, TOL.length),
        ),
        patch_mm=side,
    )


def patch_counts(
    f: PlannedFeature, passing: Samples, p: Pose, rule: LevelRule | None = None
) -> float:
    """The probability that the scan at ``p`` gives the face ``f`` at least its
    ``min_points`` points on its patch, and that the median-level ``rule`` leaves them
    (None: it leaves every point).

    The fit takes the points whose rays meet the face's expected plane on the patch
    (:func:`patch_points`), so neither the points' errors nor the face's displacement
    (within the margins that keep the patch on the face) moves the count; what does is
    where the rays fall along the slit, at a phase of their spacing that is the same for
    all the scan's lines and uniform (the simulated scan shifts the sensor by it,
    :meth:`~apo_kb.sensor_geometry.pose.Pose.phased`).  The probability is the share of
    the phases of :func:`patch_rays`, by the part of the spacing each stands for, whose
    rays give enough: ``passing.ray_counts`` where the planner has cast them against the
    scene, else the rays that :func:`patch_rays` counts.  Each phase's count gives
    enough with the chance that the rule leaves ``min_points`` of them
    (:func:`~apo_kb.primitives.level_rule.kept_enough`).  Where the passing samples bound
    enough rays at every phase (:func:`sure_enough`) and the rule leaves enough of the
    bound within :attr:`~apo_kb.tolerance.Tolerance.sure_count` of certainty, that chance
    is the answer.  (Before 2026-12-18, late, the points were chosen where they lay, and
    the count followed each point's error and the face's move along its normal: causes
    36 and 37; until 2026-12-24 the phases were 64 even ones, which missed narrow runs of
    too few rays: cause 39; and the rule was taken to leave every point: cause 38.)"""
    ratio = math.inf if rule is None else rule.ratio
    if passing.ray_counts is not None and passing.ray_phases is not None:
        return float(passing.ray_phases @ _kept_each(passing.ray_counts, f.min_points, ratio))
    bound = sure_bound(f, passing, p)
    if bound >= f.min_points:
        least = kept_enough(bound, f.min_points, ratio)
        if least >= 1.0 - TOL.sure_count:
            return least
    rays = patch_rays(f, passing, p)
    return float(rays.weights @ _kept_each(rays.counted.sum(axis=1), f.min_points, ratio))


def _kept_each(counts: NDArray[np.intp], needed: int, ratio: float) -> FloatArray:
    """:func:`~apo_kb.primitives.level_rule.kept_enough` of each count."""
    values, index = np.unique(counts, return_inverse=True)
    kept = np.array([kept_enough(int(k), needed, ratio) for k in values])
    return np.asarray(kept[index.ravel()])


def sure_enough(f: PlannedFeature, passing: Samples, p: Pose) -> bool:
    """Whether the passing samples of the face ``f``'s patch bound at least its
    ``min_points`` rays at every phase (:func:`sure_bound`)."""
    return sure_bound(f, passing, p) >= f.min_points


def sure_bound(f: PlannedFeature, passing: Samples, p: Pose) -> int:
    """The fewest rays the passing samples of the face ``f``'s patch bound at any phase:
    per line, its passing rays less one for the phase (0: no bound)."""
    frame = ScanFrame.of(f, p)
    if passing.patch_mm <= 0.0 or _segments(frame, passing.patch_mm) is None:
        return 0
    lines, index = np.unique(passing.line, return_inverse=True)
    rays = np.zeros(len(lines))
    np.add.at(rays, index.ravel(), passing.weight)
    return int(np.maximum(np.floor(rays) - 1, 0.0).sum())


@dataclass(frozen=True)
class PatchRays:
    """The rays of a scan near a face's patch, at phases of the rays along the slit (the
    whole sensor shifted by the phase times the ray spacing): the middles of the
    :data:`~apo_kb.primitives.counts.PHASES` even parts of the spacing, each cut where a
    ray meets the patch's boundary (:func:`phase_cuts`)."""

    shifts: FloatArray
    """How far the sensor is shifted at each phase (rows, 3-D)."""

    weights: FloatArray
    """The share of all phases that each phase stands for (the length of its part; they
    sum to 1)."""

    origins: FloatArray
    """Where each ray starts unshifted (rows)."""

    directions: FloatArray
    """Each ray's unit direction (rows)."""

    counted: NDArray[np.bool_]
    """Whether the ray meets the patch at each phase and the planner's checks passed the
    sample nearest that point (phases, rays)."""


def patch_rays(f: PlannedFeature, passing: Samples, p: Pose) -> PatchRays:
    """Every ray of the scan at ``p`` that comes near the face ``f``'s patch, and whether
    it counts at each phase (a ray's hit on the face's plane moves linearly with the
    phase)."""
    assert f.normal is not None
    frame = ScanFrame.of(f, p)
    u, half = frame.across, passing.patch_mm / 2
    every = _patch_samples(frame, p, passing.patch_mm)
    origins, directions = _scan_rays(p)
    middle, sweep = _hits(f, origins, directions, p.ray_spacing_mm * p.slit)
    at, moves = (middle - f.centre) @ u.T, sweep @ u.T
    with np.errstate(invalid="ignore"):  # NaN: a ray that does not meet the plane
        near = np.abs(at).max(axis=1) <= half + np.linalg.norm(moves, axis=1) / 2
    cuts = phase_cuts(at[near], moves[near], half)
    phases, weights = (cuts[:-1] + cuts[1:]) / 2, np.diff(cuts)
    shifts = phases[:, None] * (p.ray_spacing_mm * p.slit)[None, :]
    if not len(every.points) or not near.any():
        none = np.zeros((0, 3))
        return PatchRays(shifts, weights, none, none, np.zeros((len(phases), 0), dtype=bool))
    # which of every sample passed the checks (the passing ones are some of them)
    tree = cKDTree((every.points - f.centre) @ u.T)
    passed = np.zeros(len(every.points), dtype=bool)
    passed[tree.query((passing.points - f.centre) @ u.T)[1]] = True
    x = at[near][None] + phases[:, None, None] * moves[near][None]  # (phases, rays, 2)
    checked = passed[tree.query(x.reshape(-1, 2))[1]].reshape(x.shape[:2])
    counted = (np.abs(x).max(axis=2) <= half) & checked
    return PatchRays(shifts, weights, origins[near], directions[near], counted)


def phase_cuts(at: FloatArray, moves: FloatArray, half: float) -> FloatArray:
    """Where the phase's range ``[-1/2, 1/2]`` is cut: at every
    :data:`~apo_kb.primitives.counts.PHASES`-th of it, and wherever a ray's hit on the
    plane (``at + phase * moves``, in the face's axes; rows) crosses a side of the square
    of ``half``-side about the centre.  Between two cuts the rays that meet the square are
    the same ones, so a count followed at the parts' middles misses no phase at which it
    drops, however narrow (cause 39 in docs/calibration.md: a 3.1 mm pin's face, 4 rays at
    all of 64 even phases, 3 at 5 of 512, and 3 of 200 simulated scans gave it 3)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ends = np.concatenate([(half - at) / moves, (-half - at) / moves]).ravel()
    ends = ends[np.isfinite(ends) & (np.abs(ends) < 0.5)]
    return np.unique(np.concatenate([np.linspace(-0.5, 0.5, PHASES + 1), ends]))


def _scan_rays(p: Pose) -> tuple[FloatArray, FloatArray]:
    """Every ray of the scan at ``p``: where it starts and its unit direction (rows; line by
    line).  A depth camera's row's rays run from its centre through the row's pixels
    (:func:`~apo_kb.sensor_geometry.pose.pixel_rays`); a laser line's fan the same way
    from its own origin, in its own plane (a row of offset 0)."""
    n = p.rays_per_line
    along = np.asarray((np.arange(n) - 0.5 * (n - 1)) * p.ray_spacing_mm, dtype=np.float64)
    down = cross(p.view, p.slit)
    rows = (p.scan - p.rays_from) @ (down / np.linalg.norm(down))  # 0 for a laser
    return np.repeat(p.rays_from, n, axis=0), pixel_rays(p, along, rows)


def plane_hits(f: PlannedFeature, origins: FloatArray, directions: FloatArray) -> FloatArray:
    """Where rays (``origins``, unit ``directions``, rows) meet the face's expected plane
    (rows; NaN for a ray that runs along it or away from it)."""
    assert f.normal is not None
    facing = directions @ f.normal
    ok = np.abs(facing) > TOL.zero
    s = ((f.centre - origins) @ f.normal) / np.where(ok, facing, 1.0)
    s = np.where(ok & (s > 0), s, np.nan)
    return np.asarray(origins + s[:, None] * directions)


def _hits(
    f: PlannedFeature, origins: FloatArray, directions: FloatArray, shift: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """:func:`plane_hits`, and how far each hit moves when its ray's origin moves by
    ``shift`` (a translation: the hit moves by ``shift`` less its part along the ray that
    keeps it on the plane)."""
    assert f.normal is not None
    facing = directions @ f.normal
    safe = np.where(np.abs(facing) > TOL.zero, facing, 1.0)
    moved = shift[None, :] - directions * (float(shift @ f.normal) / safe)[:, None]
    return plane_hits(f, origins, directions), np.asarray(moved)
