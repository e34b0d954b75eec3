"""Enough points: the probability that a scan gives each feature's fit the points it needs.

A candidate's checks say where the scan's laser planes cross a feature
(:func:`apo_kb.planning.candidates.samples`), at the feature's expected place and for the
planned ray positions.  Two things the robot does not control move them in each scan, as
the simulated execution draws them (``sensing/simulate.py``):

* **The ray phase.**  Where the rays fall along the slit is a uniformly distributed
  fraction of their spacing.  A laser line that crosses a face over ``e`` ray spacings
  gives ``⌊e⌋`` or ``⌈e⌉`` points, the latter with probability ``e − ⌊e⌋``.  The lines
  are taken as independent, and the total is their Poisson-binomial sum.
* **The points' own error.**  A face's point counts when its *measured* position lies
  on the face's patch, and the sensor's range and lateral errors move it along its laser
  line; near the patch's ends a point may fall out, or one beyond them in.  With that
  error (in ray spacings, ``noise``) a line's count is the Poisson-binomial sum over its
  rays of the probability that each lands on the patch, averaged over the ray phase
  (:func:`line_counts`).  Before 2026-12-16 this was left out: the bundled pin's face,
  crossed by one line of 3.1 rays for a fit that needs 3, was predicted never to fail,
  while 23 of 200 simulated scans gave it two points.
* **The object's displacement.**  A straight edge is where its object is, which is off by
  its position error (and rotation error, at the edge's distance from the axis).  A laser
  plane with normal ``n`` crosses an edge of direction ``d`` displaced by ``δ`` at
  ``t − (δ · n) / (d · n)`` along it.  A crossing near an end of a short edge falls off
  it when the edge moves, so the count of points is integrated, exactly, over that
  Gaussian shift.
  A circle's crossings stay on it, and a face's points are taken from a patch inside the
  face whatever its displacement (:func:`~apo_kb.sensor_geometry.features.face_patch`), so
  neither depends on the displacement.

The prediction multiplies the insertion's probability by these probabilities
(:func:`apo_kb.planning.evaluation.predict`).  Without them, a pose whose feature had
exactly its ``min_points`` was predicted as if the fit could not fail.  On a generated
gear's flanks (three crossings of a 0.76 mm edge), predicted 0.934, every one of 20
simulated trials failed its fit (19 with two points, one with one).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

from apo_kb.sensor_geometry.features import PlannedFeature
from apo_kb.sensor_geometry.pose import Pose
from apo_kb.sensor_geometry.samples import Samples

__all__ = [
    "PHASES",
    "at_least",
    "edge_shift_sigma",
    "enough_points",
    "face_noise",
    "line_counts",
]

FloatArray = NDArray[np.float64]


def _normal_cdf(x: float) -> float:
    return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0))) if math.isfinite(x) else float(x > 0)


PHASES = 64
"""Ray phases a line's count is averaged over when its points' error is counted."""

SURE_SIGMAS = 7.0
"""A ray this many deviations of its point's error inside both ends of a patch is taken
to land on it (the chance it does not is below 1e-11)."""


def line_counts(expected: float, noise: float) -> FloatArray:
    """The distribution of one laser line's points on a patch ``expected`` ray spacings
    long (entry ``k``: the probability of ``k`` points), when each point's measured
    position along the line is off by a Gaussian error of ``noise`` ray spacings and the
    ray phase is uniform.

    Example:
        >>> [round(float(v), 3) for v in line_counts(2.5, 0.0)]
        [0.0, 0.0, 0.5, 0.5]
        >>> counts = line_counts(3.1, 0.25)
        >>> round(float(counts[:3].sum()), 3), round(float(counts @ np.arange(len(counts))), 3)
        (0.096, 3.1)
    """
    if noise <= 0.0:
        whole = math.floor(expected)
        out = np.zeros(whole + 2)
        out[whole], out[whole + 1] = 1.0 - (expected - whole), expected - whole
        return out
    phases = (np.arange(PHASES) + 0.5) / PHASES
    rays = np.arange(math.floor(-4 * noise) - 1, math.ceil(expected + 4 * noise) + 2)
    at = rays[None, :] + phases[:, None]  # each ray's true place along the line
    inside = ndtr((expected - at) / noise) - ndtr(-at / noise)  # (phases, rays)
    # rays this far inside both ends land on the patch at every phase (to within
    # Φ(−SURE_SIGMAS)): counted as sure, so that only the rays near the ends are summed
    sure = (at.min(axis=0) >= SURE_SIGMAS * noise) & (
        at.max(axis=0) <= expected - SURE_SIGMAS * noise
    )
    uncertain = inside[:, ~sure]
    # the Poisson-binomial count of every phase at once, one ray at a time
    counts = np.zeros((PHASES, uncertain.shape[1] + 1))
    counts[:, 0] = 1.0
    for k in range(uncertain.shape[1]):
        p = uncertain[:, k : k + 1]
        counts[:, 1:] = counts[:, 1:] * (1 - p) + counts[:, :-1] * p
        counts[:, 0] *= 1 - p[:, 0]
    out = np.zeros(len(rays) + 1)
    out[int(sure.sum()) : int(sure.sum()) + counts.shape[1]] = counts.mean(axis=0)
    return out


def at_least(expected: FloatArray, needed: int, noise: float = 0.0) -> float:
    """The probability that lines crossing a patch over ``expected`` ray spacings each
    (independently; :func:`line_counts`, with their points' error of ``noise`` ray
    spacings) give ``needed`` points or more.  Without the error a line gives ``⌊e⌋`` or
    ``⌈e⌉`` points, ``⌈e⌉`` with probability ``e − ⌊e⌋``.

    Example:
        >>> at_least(np.array([2.5]), 3), at_least(np.array([1.5, 1.5]), 3)
        (0.5, 0.75)
        >>> round(at_least(np.array([3.1]), 3, 0.25), 3)
        0.904
    """
    if noise > 0.0:
        # the rays that land at every phase (line_counts' sure ones) already suffice
        sure = np.floor(expected - 2 * SURE_SIGMAS * noise) - 1
        if float(np.maximum(sure, 0.0).sum()) >= needed:
            return 1.0
        total = np.array([1.0])
        for e in expected:
            total = np.convolve(total, line_counts(float(e), noise))
        return float(total[needed:].sum())
    whole = np.floor(expected)
    base = int(whole.sum())
    if base >= needed:
        return 1.0
    # the distribution of the extra points, one line at a time
    extra = np.array([1.0])
    for p in expected - whole:
        if p <= 0.0:
            continue
        extra = np.concatenate([extra * (1 - p), [0.0]]) + np.concatenate([[0.0], extra * p])
    missing = needed - base
    return float(extra[missing:].sum()) if missing < len(extra) else 0.0


def edge_shift_sigma(
    f: PlannedFeature, pose: Pose, sigma_xy: float, sigma_z: float, sigma_turn_rad: float
) -> float:
    """Standard deviation of where the scan's planes cross a straight edge, along the edge,
    when its object is off by ``sigma_xy`` per horizontal axis, ``sigma_z`` vertically and
    ``sigma_turn_rad`` about the vertical axis."""
    assert f.direction is not None
    plane = np.cross(pose.view, pose.slit)
    plane = plane / np.linalg.norm(plane)
    along = float(f.direction @ plane)
    if abs(along) <= 0.0:
        return 0.0
    turn = -f.centre[1] * plane[0] + f.centre[0] * plane[1]  # n · (z × c)
    variance = (
        sigma_xy**2 * (plane[0] ** 2 + plane[1] ** 2)
        + sigma_z**2 * plane[2] ** 2
        + sigma_turn_rad**2 * turn**2
    )
    return math.sqrt(variance) / abs(along)


def enough_points(
    f: PlannedFeature, passing: Samples, shift_sigma: float, noise: float = 0.0
) -> float:
    """The probability that one scan gives ``f`` at least its ``min_points`` points, from
    its passing samples; ``shift_sigma`` is the edge's :func:`edge_shift_sigma`,
    ``noise`` a planar face's points' error along their lines, in ray spacings
    (:func:`face_noise`)."""
    needed = f.min_points
    if f.kind in ("planar_face", "cylindrical_face"):
        if not len(passing.points):
            return 0.0
        lines, index = np.unique(passing.origins, axis=0, return_inverse=True)
        rays: FloatArray = np.zeros(len(lines))
        np.add.at(rays, index.ravel(), passing.weight)
        return at_least(rays, needed, noise if f.kind == "planar_face" else 0.0)
    if f.kind == "straight_edge" and f.direction is not None:
        t = (passing.points - f.centre) @ f.direction
        if shift_sigma <= 0.0 or len(t) < needed:
            return 1.0 if len(t) >= needed else 0.0
        # the count is constant between the shifts at which a crossing enters or leaves
        # the edge: add up the Gaussian's mass over the stretches where it is enough
        cuts = np.sort(np.concatenate([t - f.size / 2, t + f.size / 2]))
        bounds = [-math.inf, *cuts.tolist(), math.inf]
        total = 0.0
        for low, high in itertools.pairwise(bounds):
            if high <= low:
                continue
            middle = (
                (low + high) / 2
                if math.isfinite(low + high)
                else (high - 1.0 if math.isinf(low) else low + 1.0)
            )
            if int((np.abs(t - middle) <= f.size / 2).sum()) >= needed:
                total += _normal_cdf(high / shift_sigma) - _normal_cdf(low / shift_sigma)
        return total
    return 1.0 if len(passing.points) >= needed else 0.0


def face_noise(
    f: PlannedFeature, pose: Pose, sigma_range_mm: float, sigma_lateral_mm: float
) -> float:
    """The deviation of a planar face's measured point along its laser line, in ray
    spacings: the range error along the view and the lateral error along the slit, each
    projected on the line's direction in the face (0 for other kinds)."""
    if f.kind != "planar_face" or f.normal is None:
        return 0.0
    plane = np.cross(pose.view, pose.slit)
    along = np.cross(plane, f.normal)
    length = float(np.linalg.norm(along))
    if length <= 0.0:
        return 0.0
    along = along / length
    sigma = math.hypot(
        sigma_range_mm * float(pose.view @ along), sigma_lateral_mm * float(pose.slit @ along)
    )
    return sigma / pose.ray_spacing_mm
