"""How many points a feature's laser lines give: the probability that several lines give
enough.

* **The ray phase.**  Where the rays fall along the slit is a uniformly distributed
  fraction of their spacing.  A laser line that crosses a face over ``e`` ray spacings
  gives ``⌊e⌋`` or ``⌈e⌉`` points, the latter with probability ``e − ⌊e⌋``.  The lines
  are taken as independent, and the total is their Poisson-binomial sum
  (:func:`at_least`).
* **Where a small face's rays fall.**  A planar face's points are those whose rays meet
  its patch (:func:`~apo_kb.primitives.planar_face.patch_points`), so its count is that of
  the scan's rays that meet the patch at a phase common to all its lines, followed over
  :data:`PHASES` even parts of the spacing, cut wherever a ray crosses the patch's sides
  (:func:`~apo_kb.primitives.planar_face.patch_counts`,
  :func:`~apo_kb.primitives.planar_face.phase_cuts`).  Before
  2026-12-16 the count was the lines' as above: the bundled pin's face, crossed by one
  line of 3.1 rays for a fit that needs 3, was predicted never to fail, while 23 of 200
  simulated scans gave it two points.  From then until late on 2026-12-18 a point counted
  where its *measured* position lay on the patch, so its own error entered the count
  (causes 36 and 37 in docs/calibration.md).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["PHASES", "at_least", "normal_cdf"]

FloatArray = NDArray[np.float64]


def normal_cdf(x: float) -> float:
    """The standard normal distribution function, also at ±inf."""
    return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0))) if math.isfinite(x) else float(x > 0)


PHASES = 64
"""Even parts of the rays' spacing a small planar face's count is followed over (each
cut further where a ray crosses the face's patch's sides)."""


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
