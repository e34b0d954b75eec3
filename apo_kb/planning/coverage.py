"""Enough points: the probability that a scan gives each feature's fit the points it needs.

A candidate's checks say where the scan's laser planes cross a feature
(:func:`apo_kb.planning.candidates.samples`), at the feature's expected place and for the
planned ray positions.  Two things the robot does not control move them in each scan, as
the simulated execution draws them (``sensing/simulate.py``):

* **The ray phase.**  Where the rays fall along the slit is a uniformly distributed
  fraction of their spacing.  A laser line that crosses a face over ``e`` ray spacings
  gives ``⌊e⌋`` or ``⌈e⌉`` points, the latter with probability ``e − ⌊e⌋``.  The lines
  are taken as independent, and the total is their Poisson-binomial sum.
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

from apo_kb.sensor_geometry.features import PlannedFeature
from apo_kb.sensor_geometry.pose import Pose
from apo_kb.sensor_geometry.samples import Samples

__all__ = ["at_least", "edge_shift_sigma", "enough_points"]

FloatArray = NDArray[np.float64]


def _normal_cdf(x: float) -> float:
    return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0))) if math.isfinite(x) else float(x > 0)


def at_least(expected: FloatArray, needed: int) -> float:
    """The probability that lines giving ``⌊e⌋`` or ``⌈e⌉`` points each (``⌈e⌉`` with
    probability ``e − ⌊e⌋``, independently) give ``needed`` points or more.

    Example:
        >>> at_least(np.array([2.5]), 3), at_least(np.array([1.5, 1.5]), 3)
        (0.5, 0.75)
    """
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


def enough_points(f: PlannedFeature, passing: Samples, shift_sigma: float) -> float:
    """The probability that one scan gives ``f`` at least its ``min_points`` points, from
    its passing samples; ``shift_sigma`` is the edge's :func:`edge_shift_sigma`."""
    needed = f.min_points
    if f.kind in ("planar_face", "cylindrical_face"):
        if not len(passing.points):
            return 0.0
        lines, index = np.unique(passing.origins, axis=0, return_inverse=True)
        rays: FloatArray = np.zeros(len(lines))
        np.add.at(rays, index.ravel(), passing.weight)
        return at_least(rays, needed)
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
