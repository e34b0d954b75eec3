"""How many points a feature's laser lines give: the probability that several lines give
enough.

* **The ray phase.**  Where the rays fall along the slit is a uniformly distributed
  fraction of their spacing.  A laser line that crosses a face over ``e`` ray spacings
  gives ``⌊e⌋`` or ``⌈e⌉`` points, the latter with probability ``e − ⌊e⌋``.  The lines
  are taken as independent, and the total is their Poisson-binomial sum
  (:func:`at_least`).
* **The points' own error.**  A face's point counts when its *measured* position lies
  on the face's patch; a line's count is then the Poisson-binomial sum over its rays of
  the probability that each lands on the patch, averaged over the ray phase (a planar
  face's, :func:`~apo_kb.primitives.planar_face.patch_counts`).  Before 2026-12-16 this was left
  out: the bundled pin's face, crossed by one line of 3.1 rays for a fit that needs 3,
  was predicted never to fail, while 23 of 200 simulated scans gave it two points.
  Until 2026-12-18 only the error along the line was counted (``line_counts``).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["PHASES", "SURE_SIGMAS", "at_least", "normal_cdf"]

FloatArray = NDArray[np.float64]


def normal_cdf(x: float) -> float:
    """The standard normal distribution function, also at ±inf."""
    return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0))) if math.isfinite(x) else float(x > 0)


PHASES = 64
"""Ray phases a face's count is averaged over when its points' error is counted."""

SURE_SIGMAS = 7.0
"""A ray this many deviations of its point's error inside a patch is taken to land on
it, and one this many outside it not to (the chance otherwise is below 1e-11)."""


def at_least(expected: FloatArray, needed: int) -> float:
    """The probability that lines crossing a patch over ``expected`` ray spacings each
    (independently) give ``needed`` points or more: a line gives ``⌊e⌋`` or ``⌈e⌉``
    points, ``⌈e⌉`` with probability ``e − ⌊e⌋``.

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
