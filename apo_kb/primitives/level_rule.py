"""The median-level rule of a face's fit, and the chance that it leaves the fit its points.

A planar face's fit leaves out a point farther than a limit from its points' median level
(:func:`~apo_kb.primitives.planar_face.patch_points`): a neighbouring surface's points,
as long as most are the face's.  The face's own points err along its normal too, so the
rule also leaves out some of them, and where the face has just the points its fit needs
the fit then fails (cause 38 in docs/calibration.md: a 3.07 mm pin's face with 4 points
failed in 2 of 198 simulated scans, the noise alone putting one beyond the limit).

The rule's limit is :data:`OUTLIER_SIGMAS` deviations of the
sensor's noise where the trial takes it (:func:`face_outlier_mm`).  Each point's level
errs by its own noise projected on the face's normal, a normal deviate; with ``ratio``
the limit over that deviation, :func:`kept_enough` gives the chance that at least
``needed`` of ``count`` points stay, from the order statistics of ``count`` independent
standard normal deviates:

* **odd** ``count = 2m + 1``: the median is the middle deviate ``x``; given it, the
  ``m`` below are independent, drawn from the normal law cut at ``x``, and each lies
  beyond the limit with probability ``Φ(x − t) / Φ(x)``; those above, likewise, with
  ``Φ(−x − t) / Φ(−x)``.  The points left out are the sum of two binomial counts, and
  the chance is their law at ``count − needed``, integrated over the median's density
  ``count! / m!² φ(x) Φ(x)^m Φ(−x)^m``;
* **even** ``count = 2m``: the median is the middle of the two middle deviates
  ``u ∓ g``; they stay while ``g ≤ t`` (else every point is out), and the ``m − 1``
  below and above are cut at them as before (beyond ``u − t`` and ``u + t``), over the
  two's joint density ``count! / (m − 1)!² φ(u − g) φ(u + g) Φ(u − g)^(m−1)
  Φ(−u − g)^(m−1)``, ``2 du dg``.

The integrals are taken by Gauss–Legendre quadrature (:data:`NODES` nodes over the
median's range, as many over the half-gap).  The points are taken as equally noisy: the
deviation is that at the face's samples, on average.  The face's tilt by its object's
rotation, which moves its points' levels apart by the patch's width times the angle, is
not modelled (0.003 mm over a 3 mm patch at 0.06 degrees; the limit is some 0.1 to 0.3 mm).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial.legendre import leggauss
from numpy.typing import NDArray
from scipy.special import bdtrc, binom, gammaln, log_ndtr

from apo_kb.models.sensor import Noise
from apo_kb.primitives.fits import point_sigma

__all__ = [
    "NODES",
    "OUTLIER_SIGMAS",
    "LevelRule",
    "edge_outlier_mm",
    "face_outlier_mm",
    "kept_enough",
]

FloatArray = NDArray[np.float64]

OUTLIER_SIGMAS = 3.0
"""A face's point this many noise deviations off its points' median level is not the
face's (:attr:`~apo_kb.primitives.base.Seen.outlier_mm`), nor an edge point this many off
a first fit the edge's (:attr:`~apo_kb.primitives.base.Seen.edge_outlier_mm`)."""

NODES = 96
"""Gauss–Legendre nodes of :func:`kept_enough`'s integrals, per variable (the median's
range, at most ±:data:`_REACH` deviations, and the two middle deviates' half-gap)."""

_REACH = 9.0
"""How many deviations either side of 0 the median's density is integrated over at most
(beyond, it is below 1e-17 of its peak for every count); for many points, ten of the
median's own deviations, about ``sqrt(pi / 2 count)``, where fewer reach."""

_RATIO_DIGITS = 3
"""The ratio is rounded to this many decimals before the (cached) integral."""


@dataclass(frozen=True)
class LevelRule:
    """The median-level rule as one face's points at one pose meet it."""

    limit_mm: float
    """The rule's limit (:func:`face_outlier_mm`)."""

    sigma_mm: float
    """The deviation of a point's level, its error along the face's normal."""

    @property
    def ratio(self) -> float:
        """The limit over the deviation (inf: the points do not err along the normal)."""
        return self.limit_mm / self.sigma_mm if self.sigma_mm > 0.0 else math.inf


def face_outlier_mm(noise: Noise) -> float:
    """The median-level rule's limit for a face's points measured with ``noise`` (the
    trial takes the noise at the middle of the template's standoff range).

    Example:
        >>> round(face_outlier_mm(Noise(sigma_range_mm=0.03, sigma_lateral_mm=0.04)), 6)
        0.15
    """
    return OUTLIER_SIGMAS * point_sigma(noise, 0.0)


def edge_outlier_mm(noise: Noise, spacing_mm: float) -> float:
    """How far from its first line an edge point measured with ``noise`` by rays
    ``spacing_mm`` apart may lie and be the edge's
    (:attr:`~apo_kb.primitives.base.Seen.edge_outlier_mm`).

    Example:
        >>> round(edge_outlier_mm(Noise(sigma_range_mm=0.03, sigma_lateral_mm=0.04), 0.0), 6)
        0.15
    """
    return OUTLIER_SIGMAS * point_sigma(noise, spacing_mm)


def kept_enough(count: int, needed: int, ratio: float) -> float:
    """The chance that the median-level rule leaves at least ``needed`` of a face's
    ``count`` points, whose levels err by independent normal deviates, when its limit is
    ``ratio`` of their deviation (the module's text says how).

    Examples:
        >>> kept_enough(4, 5, 3.0), kept_enough(1, 1, 0.5), kept_enough(4, 4, math.inf)
        (0.0, 1.0, 1.0)
        >>> round(1 - kept_enough(2, 2, 3.0), 6)  # |x1 - x2| / 2 > 3: erfc(3)
        2.2e-05
        >>> round(1 - kept_enough(4, 4, 3.0), 4)  # one of four left out in 1.4 % of scans
        0.0144
    """
    if count < needed:
        return 0.0
    if count <= 1 or needed <= 0 or not math.isfinite(ratio):
        return 1.0
    return _kept(count, count - needed, round(max(ratio, 0.0), _RATIO_DIGITS))


@functools.lru_cache(maxsize=4096)
def _kept(count: int, spare: int, t: float) -> float:
    """:func:`kept_enough` with at most ``spare`` of ``count`` points left out."""
    nodes, weights = leggauss(NODES)
    # the median's deviation is about sqrt(pi / 2 count); the two middle deviates' gap is
    # about exponential, at the rate count phi(0), and beyond 80 / count in 1e-13 of cases
    reach = min(_REACH, 10 * math.sqrt(math.pi / (2 * count)))
    u, wu = reach * nodes, reach * weights
    half = count // 2
    if count % 2:
        log_density = (
            gammaln(count + 1)
            - 2 * gammaln(half + 1)
            + _log_phi(u)
            + half * (log_ndtr(u) + log_ndtr(-u))
        )
        below = np.exp(log_ndtr(u - t) - log_ndtr(u))
        above = np.exp(log_ndtr(-u - t) - log_ndtr(-u))
        law = _at_most(spare, half, below, half, above)
        return float(np.clip(wu @ (np.exp(log_density) * law), 0.0, 1.0))
    if t <= 0.0:
        return 0.0
    # the two middle deviates u - g and u + g, g in [0, t]
    gap = min(t, _REACH, 40.0 / count)
    g, wg = gap * (nodes + 1) / 2, gap * weights / 2
    low, high = u[:, None] - g[None, :], u[:, None] + g[None, :]
    rest = half - 1
    log_density = (
        gammaln(count + 1)
        - 2 * gammaln(rest + 1)
        + _log_phi(low)
        + _log_phi(high)
        + rest * (log_ndtr(low) + log_ndtr(-high))
        + math.log(2.0)
    )
    below = np.exp(log_ndtr(u[:, None] - t) - log_ndtr(low))
    above = np.exp(log_ndtr(-u[:, None] - t) - log_ndtr(-high))
    law = _at_most(spare, rest, below, rest, above)
    return float(np.clip(wu @ (np.exp(log_density) * law) @ wg, 0.0, 1.0))


def _log_phi(x: FloatArray) -> FloatArray:
    """The log of the standard normal density."""
    return np.asarray(-0.5 * x**2 - 0.5 * math.log(2 * math.pi))


def _at_most(spare: int, n1: int, p1: FloatArray, n2: int, p2: FloatArray) -> FloatArray:
    """The chance that a ``(n1, p1)`` binomial count and an independent ``(n2, p2)`` one
    sum to at most ``spare`` (elementwise in the probabilities): one less the chance that
    they pass it, whose terms are the few counts of the first that leave the second short
    of the rest (as many as the fit's points, less one or two, however many the face has)."""
    beyond = np.zeros(np.shape(p1))
    for i in range(max(0, spare - n2 + 1), n1 + 1):
        exactly = binom(n1, i) * p1**i * (1.0 - p1) ** (n1 - i)
        beyond = beyond + exactly * (bdtrc(spare - i, n2, p2) if spare - i >= 0 else 1.0)
    return np.asarray(1.0 - beyond)
