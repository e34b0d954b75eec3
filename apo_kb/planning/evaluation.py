"""Evaluation of candidate poses: the predicted probability that the operation succeeds.

The model (docs/planning.md):

* A laser line gives, per feature, ``points_per_line`` measured points
  (1 for a straight edge, 2 for a circular edge, 20 on a face); a scan has
  ``SCAN_POSITIONS`` lines, of which the fraction of the feature's sample points
  that pass the checks count.  A point's error along a direction ``d`` is
  ``σ_d² = (σ_range (v·d) / cos i)² + (σ_lateral (s·d))²`` (``v`` the view,
  ``s`` the slit, ``i`` the incidence).
* The unknowns of each observed object are its displacement in the DOFs to
  observe and, when observed, its rotation ``θ`` about the vertical.  A feature
  at ``c`` measuring direction ``m`` from ``n`` points contributes the row
  ``[Q m, m · (z × c)]`` with weight ``n / σ_d²`` (a feature off the axis sees
  the rotation as a displacement); a straight edge of length ``ℓ`` also
  measures its direction, ``θ``, with variance ``12 σ_lateral² / (n ℓ²)``.  An
  object's covariance is the inverse of its information; an object whose
  features do not fix every unknown keeps its prior.  The manipulated object,
  when not observed, is where the robot thinks it is (the robot's error).
* The relative covariance adds both objects' and the robot's error for the
  correcting motion (``σ_robot`` per axis, ``σ_robot / lever`` in rotation).
  With clearance ``c`` per side, ``P = ∏_j erf(c / (√2 σ_j))`` over the observed
  directions, times ``erf((c / lever) / (√2 σ_θ))`` when the rotation is
  observed (the independent form; ``joint-probability`` integrates the
  correlated translational Gaussian by a seeded Monte Carlo).

Evaluators are pluggable (:data:`EVALUATORS`): ``success-probability``
(default), ``joint-probability``, and ``accuracy`` (the smallest predicted
error relative to the clearance, the simpler criterion of the paper's earlier
version).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.subspace import float_rank, span_basis
from apo_kb.contact.vectors import cross
from apo_kb.models.sensor import Sensor
from apo_kb.planning.candidates import SCAN_POSITIONS, Candidate
from apo_kb.planning.features import PlannedFeature
from apo_kb.tolerance import TOL

__all__ = ["EVALUATORS", "Context", "Prediction", "measurement_rows", "predict"]

FloatArray = NDArray[np.float64]

_UP = np.array([0.0, 0.0, 1.0])

POINTS_PER_LINE = {
    "straight_edge": 1,
    "circular_edge": 2,
    "planar_face": 20,
    "cylindrical_face": 20,
}
"""Measured points one laser line gives on a feature of each kind."""

MONTE_CARLO_SAMPLES = 20_000
"""Samples of the joint evaluator (seeded, so results repeat)."""


@dataclass(frozen=True)
class Context:
    """What the evaluation needs besides the candidate."""

    features: list[PlannedFeature]
    """The feature set."""

    sensor: Sensor
    """The sensor model."""

    observe: FloatArray
    """Orthonormal directions to observe (rows)."""

    rotation: bool
    """Whether the rotation is observed."""

    lever_mm: float | None
    """Lever of the rotation."""

    clearance_mm: float
    """Clearance per side."""

    robot_sigma_mm: float
    """Robot positioning error (per axis)."""

    object_sigma_mm: float
    """Environment object's localisation error before sensing (per axis)."""

    manipulated: str
    """The manipulated slot."""


@dataclass(frozen=True)
class Prediction:
    """The predicted errors after sensing and the success probability."""

    sigma_mm: list[float]
    """Standard deviation of the relative position along each observed direction."""

    sigma_rotation_deg: float | None
    """Standard deviation of the relative rotation, when observed."""

    covariance: FloatArray
    """Covariance of the relative position in the observed directions."""

    probability: float
    """Predicted success probability (independent form)."""


def measurement_rows(f: PlannedFeature, q: FloatArray, rotation: bool) -> list[FloatArray]:
    """How a feature's measurements depend on its object's displacement.

    Unknowns: the displacement in the observed directions ``q`` (rows) and, when
    ``rotation``, the rotation about the vertical (radians).  One row per direction the
    feature measures (the feature moves by ``t + θ z × c``), then, for a straight edge
    that fixes the rotation, a row for its direction's angle.  The simulated execution
    estimates displacements with the same rows.
    """
    lever = cross(_UP, f.centre)  # displacement of the feature per radian about the axis
    rows = [np.array(list(q @ m) + ([float(m @ lever)] if rotation else [])) for m in f.directions]
    if rotation and f.kind == "straight_edge" and f.fixes_rotation:
        rows.append(np.array([0.0] * len(q) + [1.0]))
    return rows


def _rows(
    f: PlannedFeature, c: Candidate, ctx: Context, q: FloatArray
) -> tuple[list[FloatArray], list[float]]:
    """Jacobian rows (observed translations, then the rotation) and weights of one feature."""
    count = len(f.sampled[0])
    n = SCAN_POSITIONS * POINTS_PER_LINE[f.kind] * c.seen.get(f.id, 0) / count
    if n <= 0:
        return [], []
    cos_i = max(math.cos(math.radians(c.incidence_deg.get(f.id, 0.0))), 0.05)
    noise = ctx.sensor.noise
    weights = []
    for m in f.directions:
        var = (noise.sigma_range_mm * float(c.pose.view @ m) / cos_i) ** 2
        var += (noise.sigma_lateral_mm * float(c.pose.slit @ m)) ** 2
        weights.append(n / max(var, TOL.round_off))
    rows = measurement_rows(f, q, ctx.rotation)
    if len(rows) > len(weights):
        # the edge's direction: a line fit over length l from n points
        var = 12.0 * noise.sigma_lateral_mm**2 / (n * max(f.size, TOL.length) ** 2)
        weights.append(1.0 / max(var, TOL.round_off))
    return rows, weights


def _inside(half_width: float, sigma: float) -> float:
    """Probability that a zero-mean Gaussian error of ``sigma`` is within ``±half_width``."""
    return math.erf(half_width / (math.sqrt(2) * sigma)) if sigma > 0 else 1.0


def _rotation_inside(ctx: Context, sigma_rad: float) -> float:
    """Probability that the rotation error is within the clearance over the lever."""
    return _inside(ctx.clearance_mm / (ctx.lever_mm or 1.0), sigma_rad)


def predict(c: Candidate, ctx: Context) -> Prediction:
    """Predicted errors and success probability of one feasible candidate."""
    q = ctx.observe
    k = len(q)
    dim = k + (1 if ctx.rotation else 0)
    lever = ctx.lever_mm or 1.0
    motion = np.diag(
        [ctx.robot_sigma_mm**2] * k + ([(ctx.robot_sigma_mm / lever) ** 2] if ctx.rotation else [])
    )
    prior_env = np.diag(
        [ctx.object_sigma_mm**2] * k
        + ([(ctx.object_sigma_mm / lever) ** 2] if ctx.rotation else [])
    )
    total = motion.copy()
    slots = {f.slot for f in ctx.features}
    for slot in sorted(slots):
        info = np.zeros((dim, dim))
        for f in ctx.features:
            if f.slot == slot:
                for row, weight in zip(*_rows(f, c, ctx, q), strict=True):
                    info += weight * np.outer(row, row)
        total += np.linalg.inv(info) if dim and float_rank(info) == dim else prior_env
    if ctx.manipulated not in slots:
        total += motion  # the manipulated object is where the robot thinks it is
    sigma = [math.sqrt(max(float(total[j, j]), 0.0)) for j in range(k)]
    probability = math.prod(_inside(ctx.clearance_mm, s) for s in sigma)
    sigma_rot = None
    if ctx.rotation:
        sigma_rot = math.sqrt(max(float(total[k, k]), 0.0))
        probability *= _rotation_inside(ctx, sigma_rot)
    return Prediction(
        sigma, None if sigma_rot is None else math.degrees(sigma_rot), total[:k, :k], probability
    )


def _success(c: Candidate, ctx: Context, p: Prediction) -> float:
    return p.probability


def _joint(c: Candidate, ctx: Context, p: Prediction) -> float:
    if not p.sigma_mm:
        return p.probability
    rotation = (
        1.0
        if p.sigma_rotation_deg is None
        else _rotation_inside(ctx, math.radians(p.sigma_rotation_deg))
    )
    samples = np.random.default_rng(0).multivariate_normal(
        np.zeros(len(p.sigma_mm)), p.covariance, MONTE_CARLO_SAMPLES
    )
    inside = float((np.abs(samples) <= ctx.clearance_mm).all(axis=1).mean())
    return inside * rotation


def _accuracy(c: Candidate, ctx: Context, p: Prediction) -> float:
    ratios = [s / ctx.clearance_mm for s in p.sigma_mm]
    if p.sigma_rotation_deg is not None and ctx.lever_mm:
        ratios.append(math.radians(p.sigma_rotation_deg) * ctx.lever_mm / ctx.clearance_mm)
    return -max(ratios, default=0.0)


EVALUATORS: dict[str, Callable[[Candidate, Context, Prediction], float]] = {
    "success-probability": _success,
    "joint-probability": _joint,
    "accuracy": _accuracy,
}
"""Evaluation functions by name: higher is better."""


def observe_basis(observe: FloatArray) -> FloatArray:
    """Orthonormal basis of the directions to observe."""
    return span_basis(observe, float_rank(observe)) if len(observe) else np.zeros((0, 3))
