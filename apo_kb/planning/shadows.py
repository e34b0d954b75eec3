"""Other objects' shadows over edge points: what they take from the insertion's probability.

An edge point that a displaced object's shadow may cover
(:attr:`~apo_kb.planning.candidates.Candidate.covered`) lags the edge once the shadow
covers it: the scan shows the shadow's boundary, which stays while the edge moves on.
:func:`shadowed` integrates that over the objects' relative displacement, with the lagging
points that an edge's fit leaves out (:mod:`~apo_kb.planning.lagging`), for
:func:`~apo_kb.planning.evaluation.predict` (docs/planning.md, "∏ P_f(uncovered)").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr

from apo_kb.planning.insertion import inside_probabilities
from apo_kb.planning.lagging import LaggingFit
from apo_kb.tolerance import TOL

__all__ = ["SHADOW_REACH", "SHADOW_STEP", "Exposed", "Relative", "left_out", "shadowed", "tails"]

FloatArray = NDArray[np.float64]


SHADOW_STEP = 0.125
"""The step, in deviations of the relative displacement, of the grid over which
:func:`shadowed` integrates a shadow's lag (out to :data:`SHADOW_REACH`)."""

SHADOW_REACH = 5.0
"""How many deviations of the relative displacement :func:`shadowed` integrates over."""


@dataclass(frozen=True)
class Relative:
    """The relative estimate's error before shadows, per draw of the claims' scales."""

    covariance: FloatArray
    """Its covariance in the observed DOFs (draws, DOFs, DOFs)."""

    mean: FloatArray
    """Its mean (draws, DOFs)."""

    follows: FloatArray
    """Minus its covariance with the objects' relative displacement: observed DOFs by the
    estimate's unknowns (draws, DOFs, unknowns)."""

    displaced: FloatArray
    """The covariance of the relative displacement in the estimate's unknowns."""


@dataclass(frozen=True)
class Exposed:
    """One edge feature's points that other objects' shadows may cover."""

    covered: FloatArray
    """Per point, :attr:`~apo_kb.planning.candidates.Candidate.covered`."""

    moves: FloatArray
    """How its points move the relative estimate (draws, DOFs, points:
    :func:`~apo_kb.planning.evaluation.estimate_errors`, negated for the manipulated
    object's features)."""

    rows: FloatArray
    """How its points follow the relative displacement, the environment object's less
    the manipulated one's (how each sample's point moves with its object's displacement,
    negated likewise)."""

    lagging: LaggingFit | None
    """How its fit leaves out points that lag (:class:`~apo_kb.planning.lagging.LaggingFit`)."""


def shadowed(
    relative: Relative,
    exposed: list[Exposed],
    translations: int,
    clearance_mm: float,
    lever_mm: float | None,
    inside: float,
) -> float:
    """The insertion's probability (``inside`` without shadows) when other objects'
    shadows may cover edge points: the mean over the objects' relative displacement.

    ``exposed`` holds per edge feature its points' :attr:`~apo_kb.planning.candidates.
    Candidate.covered` (how far each may move towards its face, ``d₁``, or the other
    way, ``d₂``, before a shadow covers it, and the deviation ``σ`` of that
    displacement), how its samples move the relative estimate and how they follow the
    relative displacement (:class:`Exposed`).  Beyond ``d``, the scan shows the shadow's
    boundary, which stays where it was while the edge moves on, so the point lags the
    edge by what the displacement ``zσ`` goes beyond it, and the estimate by that lag
    times the point's share in it, unless the fit leaves the point out: a lag beyond its
    outlier limit leaves the point (or the others) out of a straight edge's fit, and the
    observation fails where too few points stay (:mod:`~apo_kb.planning.lagging`; until
    2026-12-25 every lagging point stayed in the fit, cause 49 in
    docs/calibration.md).  The displacement is common to the exposed points (one ``z``, that of
    the point most exposed on each side in turn), and the estimate's own error is
    conditioned on it: a prior that the measurement does not wholly override leaves
    part of a large displacement in the estimate, on the side where the lag adds to it
    (on a gear's flank seen past the other gear, the trials' estimate erred by 0.08 mm
    at the lever for displacements of 0.35 to 0.6 mm where no shadow covered it, and by
    0.15 where one did).  The face's side is not tracked: the estimate is taken as moved
    either way, half the time each.  (Until 2026-12-18 the estimate was taken to lag by
    the most exposed point's whole lag, apart from its own error, which is right only
    where that point is all the estimate has.)"""
    exposed = [e for e in exposed if len(e.covered) and np.isfinite(e.covered[:, :2]).any()]
    if not exposed:
        return inside
    covered = np.concatenate([e.covered for e in exposed])
    moves = np.concatenate([e.moves for e in exposed], axis=2)
    rows = np.concatenate([e.rows for e in exposed])
    sigma = np.maximum(covered[:, 2], TOL.length)
    z = np.arange(SHADOW_STEP / 2, SHADOW_REACH, SHADOW_STEP)
    weight = ndtr(z + SHADOW_STEP / 2) - ndtr(z - SHADOW_STEP / 2)
    variances = np.diagonal(relative.covariance, axis1=1, axis2=2)
    out = inside
    for side in (0, 1):
        ref = int(np.argmin(covered[:, side] / sigma))
        if not math.isfinite(covered[ref, side]):
            continue
        g = rows[ref]
        deviation = math.sqrt(max(float(g @ relative.displaced @ g), TOL.round_off))
        with_u = -(relative.follows @ g) / deviation  # the error per deviation of it
        spread = np.maximum(variances - with_u**2, 0.0)
        toward = 1.0 if side == 0 else -1.0  # the edge moves towards its face, or away
        lag = np.maximum(z[:, None] * sigma[None, :] - covered[None, :, side], 0.0)
        nodes = np.flatnonzero(lag.any(axis=1))
        if not len(nodes):
            continue
        found, stays = left_out(exposed, lag[nodes])
        lagged = np.einsum("gi,dji->gdj", lag[nodes] * stays, moves)  # grid, draws, DOFs
        own = toward * z[nodes, None, None] * with_u[None]
        gain = np.zeros(len(nodes))
        args = (translations, clearance_mm, lever_mm)
        for face in (1.0, -1.0):  # the face's side of the edge, either way
            mean = relative.mean[None] + face * own
            moved = mean - face * toward * lagged
            with_lag = found[:, None] * inside_probabilities(spread[None], *args, moved)
            gain += 0.5 * (with_lag - inside_probabilities(spread[None], *args, mean)).mean(axis=1)
        out += float(weight[nodes] @ gain)
    return out


def left_out(exposed: list[Exposed], lags: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Per row of ``lags`` (nodes × the exposed features' points, in order): the chance
    that every exposed fit still finds its edge, and each point's chance to stay in its
    fit (:meth:`~apo_kb.planning.lagging.LaggingFit.outcomes`)."""
    found = np.ones(len(lags))
    stays = np.ones_like(lags)
    start = 0
    for e in exposed:
        end = start + len(e.covered)
        mine = lags[:, start:end]
        outcome = None if e.lagging is None or not mine.any() else e.lagging.outcomes(mine)
        if outcome is not None:
            found = found * outcome[0]
            stays[:, start:end] = outcome[1]
        start = end
    return found, stays


def tails(covered: FloatArray, clearance_mm: float) -> FloatArray:
    """Per point of :attr:`~apo_kb.planning.candidates.Candidate.covered`: the chance that
    a shadow covers it and its lag passes the clearance (by which
    :func:`~apo_kb.planning.evaluation.predict` orders the points it tries leaving out, the
    most exposed first)."""
    sigma = np.maximum(covered[:, 2:3], TOL.length)
    return np.asarray(ndtr(-(covered[:, :2] + clearance_mm) / sigma).sum(axis=1))
