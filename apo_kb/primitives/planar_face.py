"""A planar face: a block's top, a wall.

Each laser plane crosses the face's patch in a segment; its fit is a plane through the
range points on the patch, whose offset gives the displacement along the face's normal.
The patch is a square inside the face
(:func:`~apo_kb.sensor_geometry.features.face_patch`), so the count of points does not
depend on the displacement; it does depend on each point's own error, which moves it
within the face along its line and across it (:func:`patch_counts`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree
from scipy.special import ndtr

from apo_kb.contact.subspace import complement_basis
from apo_kb.contact.vectors import cross
from apo_kb.models.sensor import Noise
from apo_kb.primitives.base import Measured, ScanFrame, Seen, Surface, enough_for
from apo_kb.primitives.counts import PHASES, SURE_SIGMAS
from apo_kb.primitives.fits import fit_plane
from apo_kb.sensor_geometry.features import Errors, PlannedFeature, face_patch, relative_shift
from apo_kb.sensor_geometry.pose import Pose, pixel_rays, ray_step
from apo_kb.sensor_geometry.samples import Samples, no_samples, with_normal
from apo_kb.tolerance import TOL

__all__ = [
    "FACE_SAMPLES_PER_LINE",
    "LATERAL_NODES",
    "NORMAL_NODES",
    "PlanarFace",
    "normal_sigma",
    "patch_counts",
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

    def enough(
        self, f: PlannedFeature, passing: Samples, p: Pose, errors: Errors, noise: Noise
    ) -> float:
        """The rays of the scan near the face's patch at a phase common to all its lines,
        each counted with the chance that its measured point lands on the patch, which its
        error along the ray and along the slit moves within the face both along its line
        and across it (:func:`patch_counts`).  Before 2026-12-18 only the part along the
        line was counted, and each line at a phase of its own: a point's range error moves
        it across its line wherever the line runs along the slit, as on a level face, and
        a depth camera's pixels that way drop off a small patch or fall into it from the
        next row (samples without a patch: :meth:`Surface.enough`); and so does its
        object's displacement along its normal, which moves where every ray meets it."""
        if passing.patch_mm <= 0.0:
            return super().enough(f, passing, p, errors, noise)
        return patch_counts(f, passing, p, noise, normal_sigma(f, errors))

    def measure(self, f: PlannedFeature, seen: Seen, q: FloatArray, rotation: bool) -> Measured:
        """A plane through the points on the patch, shrunk by the window so that no
        neighbouring surface of a displaced object falls in it, without those off the
        points' median level (a neighbouring face's, as long as most are the face's)."""
        assert f.normal is not None
        n, c, points = f.normal, f.centre, seen.points
        rel = points - c
        half = face_patch(f.size, seen.window, seen.margin) / 2
        in_plane = np.abs(rel @ complement_basis(2, n[None, :]).T).max(axis=1)
        chosen = points[(np.abs(rel @ n) <= seen.window) & (in_plane <= half)]
        level = (chosen - c) @ n
        if len(level):
            chosen = chosen[np.abs(level - np.median(level)) <= seen.outlier_mm]
        plane = fit_plane(enough_for(f, chosen, "plane"), seen.floor)
        at = chosen.mean(axis=0)  # on the fitted plane: its displacement along the normal
        return (
            self.rows(f, q, rotation, at),
            np.array([float(f.directions[0] @ (at - c))]),  # the row's direction, not n's sign
            np.array([[max(plane.sigma_offset**2, TOL.round_off)]]),
        )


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


LATERAL_NODES = 9
"""Gauss-Hermite nodes over a point's lateral error, where :func:`patch_counts` counts
it (its range error is integrated exactly)."""

NORMAL_NODES = 7
"""Gauss-Hermite nodes over the face's displacement along its normal, where
:func:`patch_counts` counts it."""


def normal_sigma(f: PlannedFeature, errors: Errors) -> float:
    """The deviation of the face's displacement along its normal at its centre, when its
    object is off by ``errors`` (:func:`~apo_kb.sensor_geometry.features.object_errors`:
    per horizontal axis, vertical, and about the vertical)."""
    if f.normal is None:
        return 0.0
    still = (0.0, 0.0, 0.0)  # nothing to move it against
    return float(relative_shift(f.centre[None, :], f.normal[None, :], (errors, still))[0])


def patch_counts(
    f: PlannedFeature, passing: Samples, p: Pose, noise: Noise, sigma_normal: float = 0.0
) -> float:
    """The probability that the scan at ``p`` gives the face ``f`` at least its
    ``min_points`` points on its patch, from every ray of the scan that comes within
    :data:`~apo_kb.primitives.counts.SURE_SIGMAS` deviations of it, when its object moves
    it along its normal by a Gaussian of ``sigma_normal`` (:func:`normal_sigma`).

    The scan's rays fall along the slit at a phase of their spacing that is the same for
    all its lines and uniform (the simulated scan shifts the sensor by it,
    :meth:`~apo_kb.sensor_geometry.pose.Pose.phased`).  A ray hits the face at ``x``,
    which the face's displacement along its normal moves along the ray (the patch stays
    where the face is expected); its measured point is ``x + e d + l s`` in the face's
    plane, ``e`` and ``l`` the range and lateral errors, ``d`` the ray's direction and
    ``s`` the slit, both projected on the face (a depth camera's depth error is along its
    optical axis, taken along the pixel's ray: within the cosine of its angle from the
    axis).  It counts when that lies on the square patch: for each lateral node, an
    interval of ``e``, whose normal mass is exact.  A ray counts only where the planner's
    checks passed the sample nearest it (on a line beyond the patch, the nearest one on
    it).  At each phase and displacement the rays are independent; the probability is
    averaged over the phases and over Gauss-Hermite nodes of the displacement.
    """
    assert f.normal is not None
    frame = ScanFrame.of(f, p)
    side, needed = passing.patch_mm, f.min_points
    u, half = frame.across, side / 2
    sigma_r, sigma_l = noise.sigma_range_mm, noise.sigma_lateral_mm
    reach = SURE_SIGMAS * (sigma_r + sigma_l) + TOL.length
    central = float(np.linalg.norm(_lift(p.view[None, :], u, f.normal)[0]))
    if _sure_rays(frame, passing, p, side, reach + SURE_SIGMAS * sigma_normal * central) >= needed:
        return 1.0
    every = _patch_samples(frame, p, side)
    if not len(every.points):
        return 0.0
    # which of every sample passed the checks (the passing ones are some of them)
    rel_every = (every.points - f.centre) @ u.T
    tree = cKDTree(rel_every)
    passed = np.zeros(len(rel_every), dtype=bool)
    passed[tree.query((passing.points - f.centre) @ u.T)[1]] = True
    # every ray of the scan, where it meets the face's plane at the middle phase, and how
    # far it moves there over one spacing of phase (the sensor's shift along the slit)
    origins, directions = _scan_rays(p)
    middle, sweep = _hits(f, origins, directions, p.ray_spacing_mm * p.slit)
    moves = _lift(directions, u, f.normal)
    near = np.abs((middle - f.centre) @ u.T).max(axis=1) <= (
        half
        + reach
        + np.linalg.norm(sweep, axis=1) / 2
        + SURE_SIGMAS * sigma_normal * np.linalg.norm(moves, axis=1)
    )
    near &= np.isfinite(middle[:, 0])
    if not near.any():
        return 0.0
    checked = passed[tree.query((middle[near] - f.centre) @ u.T)[1]]
    phases = (np.arange(PHASES) + 0.5) / PHASES - 0.5
    lifts, lift_weights = _nodes(NORMAL_NODES if sigma_normal > TOL.length else 1)
    x = (
        ((middle[near] - f.centre) @ u.T)[None, None]
        + phases[None, :, None, None] * (sweep[near] @ u.T)[None, None]
        + (sigma_normal * lifts)[:, None, None, None] * moves[near][None, None]
    )  # (displacements, phases, rays, 2)
    v = sigma_r * (directions[near] @ u.T)  # a unit range error's move in the face's axes
    nodes, weights = _nodes(LATERAL_NODES if sigma_l > 0 else 1)
    lateral = sigma_l * nodes[:, None, None, None, None] * (u @ p.slit)
    on = _on_square(x[None] + lateral, v[None, None, None], half)
    inside = np.einsum("n,ndpr->dpr", weights, on) * checked  # (displacements, phases, rays)
    inside = inside.reshape(-1, inside.shape[-1])
    certain = (inside >= 1.0 - 1e-12).all(axis=0)
    if int(certain.sum()) >= needed:
        return 1.0
    # the count in each case, capped at what the fit needs, one uncertain ray at a time
    counts = np.zeros((len(inside), needed + 1))
    counts[:, int(certain.sum())] = 1.0
    for k in np.flatnonzero(~certain & (inside > 1e-12).any(axis=0)):
        q = inside[:, k : k + 1]
        moved = counts * q
        counts *= 1 - q
        counts[:, 1:] += moved[:, :-1]
        counts[:, needed] += moved[:, needed]
    enough = counts[:, needed].reshape(len(lifts), len(phases)).mean(axis=1)
    return float(lift_weights @ enough)


def _lift(directions: FloatArray, u: FloatArray, normal: FloatArray) -> FloatArray:
    """Per ray (unit ``directions``, rows): how far its hit moves in the face's axes ``u``
    when the face moves by one along its ``normal`` (along the ray, ``1 / (d · n)``)."""
    facing = directions @ normal
    safe = np.where(np.abs(facing) > TOL.zero, facing, np.inf)
    return np.asarray((directions @ u.T) / safe[:, None])


def _nodes(count: int) -> tuple[FloatArray, FloatArray]:
    """Gauss-Hermite nodes of a standard normal and their weights (summing to one)."""
    nodes, weights = np.polynomial.hermite_e.hermegauss(count)
    return nodes, weights / weights.sum()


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


def _hits(
    f: PlannedFeature, origins: FloatArray, directions: FloatArray, shift: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Where rays meet the face's plane (rows; NaN for a ray that runs along it or away),
    and how far each hit moves when its ray's origin moves by ``shift`` (a translation: the
    hit moves by ``shift`` less its part along the ray that keeps it on the plane)."""
    assert f.normal is not None
    facing = directions @ f.normal
    ok = np.abs(facing) > TOL.zero
    safe = np.where(ok, facing, 1.0)
    s = ((f.centre - origins) @ f.normal) / safe
    s = np.where(ok & (s > 0), s, np.nan)
    moved = shift[None, :] - directions * (float(shift @ f.normal) / safe)[:, None]
    return np.asarray(origins + s[:, None] * directions), np.asarray(moved)


def _sure_rays(frame: ScanFrame, passing: Samples, p: Pose, side: float, reach: float) -> int:
    """A lower bound of the passing rays that land on the patch whatever their error: per
    line, its passing rays less those of its segment beyond the patch shrunk by ``reach``
    (the most a point's error moves it, :data:`~apo_kb.primitives.counts.SURE_SIGMAS`
    deviations), less one for the phase."""
    if side - 2 * reach <= 0.0:
        return 0
    full, shrunk = _segments(frame, side), _segments(frame, side - 2 * reach)
    if full is None or shrunk is None:
        return 0
    lines, index = np.unique(passing.line, return_inverse=True)
    rays, most = np.zeros(len(lines)), np.zeros(len(lines))
    np.add.at(rays, index.ravel(), passing.weight)
    np.maximum.at(most, index.ravel(), passing.weight)
    length = np.maximum(full[3] - full[2], 0.0)[lines]
    kept = np.maximum(shrunk[3] - shrunk[2], 0.0)[lines]
    # the most rays per length on a line: a sample stands for a fifth of its segment
    density = most * FACE_SAMPLES_PER_LINE / np.maximum(length, TOL.length)
    sure = np.floor(rays - (length - kept) * density) - 1
    return int(np.maximum(sure, 0.0).sum())


def _on_square(x: FloatArray, v: FloatArray, half: float) -> FloatArray:
    """The probability that ``x + e v`` lies in the square ``|·| <= half`` (the face's
    axes; last axis), ``e`` a standard normal error."""
    low = np.full(x.shape[:-1], -np.inf)
    high = np.full(x.shape[:-1], np.inf)
    for axis in range(2):
        xa, va = x[..., axis], v[..., axis]
        moving = np.abs(va) > TOL.length
        with np.errstate(divide="ignore", invalid="ignore"):
            e1 = (-half - xa) / va
            e2 = (half - xa) / va
        low = np.where(moving, np.maximum(low, np.minimum(e1, e2)), low)
        high = np.where(moving, np.minimum(high, np.maximum(e1, e2)), high)
        low = np.where(~moving & (np.abs(xa) > half), np.inf, low)
    return np.asarray(np.maximum(ndtr(high) - ndtr(low), 0.0))
