"""How many points a feature's laser lines give: the distribution of one line's count on a
patch, and the probability that several lines give enough.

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
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

__all__ = ["PHASES", "SURE_SIGMAS", "at_least", "line_counts", "normal_cdf"]

FloatArray = NDArray[np.float64]


def normal_cdf(x: float) -> float:
    """The standard normal distribution function, also at ±inf."""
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
