"""Evaluation of candidate poses: the predicted probability that the operation succeeds.

The model (docs/planning.md):

* **What a scan measures.**  An edge gives one edge point where each laser plane of the
  scan crosses it; a face, the rays of each plane's crossing with it
  (:func:`apo_kb.planning.candidates.samples`).  Only samples that pass the candidate's
  checks count.  A sample measures one direction ``m`` (across a
  straight edge, radial on a circle or cylinder, the normal of a plane) with variance
  ``σ² = (σ_range (v·m))² + (s·m)² (σ_lateral² + h² / 12)`` — ``v`` the laser
  ray, ``s`` the slit, and, for edge points only, ``h`` the spacing of
  the laser's rays where it meets the surface (an edge lies somewhere between two rays:
  a uniform error over ``h``).
* **The unknowns** of each observed object are its displacement in the DOFs to observe
  and, when observed, its rotation ``θ`` about the vertical.  A sample at ``p`` measuring
  ``m`` gives the row ``[Q m, m · (z × p)]`` (a point off the axis sees the rotation as a
  displacement, so a straight edge's direction and a circle's centre come out of the same
  rows).
* **Priors.**  Before sensing, the environment object is where the task says within its
  localisation error (``object_position_sigma_mm`` per horizontal axis,
  ``object_rotation_sigma_deg``), the manipulated object within the robot's error
  (``robot_position_sigma_mm`` per axis, ``σ_robot / lever`` in rotation).  Each object's
  measurements update its prior (:func:`fuse`, the linear-Gaussian update), so what the
  features do not fix keeps its prior.  The simulated execution estimates with the same
  priors and the same update.
* The relative covariance adds both objects' posteriors and the robot's error for the
  correcting motion.  With clearance ``c`` per side, ``P = ∏_j erf(c / (√2 σ_j))`` over
  the observed directions, times ``erf((c / lever) / (√2 σ_θ))`` when the rotation is
  observed (the independent form; ``joint-probability`` integrates the correlated
  translational Gaussian by a seeded Monte Carlo).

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
from apo_kb.models.sensor import Sensor
from apo_kb.models.task_instance import Uncertainty
from apo_kb.planning.candidates import Candidate
from apo_kb.planning.coverage import enough_points
from apo_kb.primitives import kind_of
from apo_kb.primitives.rows import direction_rows
from apo_kb.sensor_geometry.features import PlannedFeature, object_errors
from apo_kb.tolerance import TOL

__all__ = [
    "EVALUATORS",
    "Context",
    "Prediction",
    "fuse",
    "predict",
    "priors",
    "sample_rows",
    "success_probability",
]

FloatArray = NDArray[np.float64]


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

    uncertainty: Uncertainty
    """The task's errors before sensing."""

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
    """Predicted success probability (independent form): the insertion's, times
    :attr:`enough_points`."""

    enough_points: float = 1.0
    """Probability that every feature's fit gets the points it needs
    (:mod:`apo_kb.planning.coverage`)."""


def sample_rows(f: PlannedFeature, c: Candidate, ctx: Context) -> tuple[FloatArray, FloatArray]:
    """Rows (one per passing sample) and their variances: what the scan at ``c`` tells
    about ``f``'s object."""
    s = c.passing.get(f.id)
    dim = len(ctx.observe) + (1 if ctx.rotation else 0)
    if s is None or not len(s.points):
        return np.zeros((0, dim)), np.zeros(0)
    p, noise = c.pose, ctx.sensor.noise
    rays = s.points - s.origins
    depth = rays @ p.view
    unit = rays / np.linalg.norm(rays, axis=1)[:, None]
    along = s.measures @ p.slit
    lateral = noise.sigma_lateral_mm**2 * np.ones(len(s.points))
    if kind_of(f).is_edge:  # where the edge falls between two rays
        lateral = lateral + (p.ray_spacing_mm * depth / p.standoff_mm) ** 2 / 12
    var = (noise.sigma_range_mm * np.einsum("ij,ij->i", unit, s.measures)) ** 2
    var = var + along**2 * lateral
    rows = direction_rows(s.measures, s.points, ctx.observe, ctx.rotation)
    return rows, np.maximum(var, TOL.round_off) / s.weight


def fuse(prior: FloatArray, rows: FloatArray, noise: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The linear-Gaussian update of a prior by measurements ``b = rows x + e``,
    ``e ~ N(0, noise)``: the gain ``K`` (the estimate is ``K b`` for a zero prior mean)
    and the posterior covariance.  In covariance form, so a prior that is exactly known in
    some direction (zero variance) needs no inverse."""
    if not len(rows):
        return np.zeros((len(prior), 0)), prior
    innovation = rows @ prior @ rows.T + noise
    gain: FloatArray = np.asarray(np.linalg.solve(innovation, rows @ prior).T, dtype=np.float64)
    posterior: FloatArray = prior - gain @ rows @ prior
    return gain, 0.5 * (posterior + posterior.T)


def priors(
    u: Uncertainty, q: FloatArray, rotation: bool, lever_mm: float | None
) -> tuple[FloatArray, FloatArray]:
    """Covariances before sensing, in the observed DOFs (then the rotation): the
    environment object's (horizontal localisation error) and the manipulated object's (the
    robot's error, which is also the error of each correcting motion)."""
    env, robot = (
        _prior(object_errors(manipulated, u, rotation, lever_mm), q, rotation)
        for manipulated in (False, True)
    )
    return env, robot


def _prior(errors: tuple[float, float, float], q: FloatArray, rotation: bool) -> FloatArray:
    """One object's covariance in the observed DOFs (then the rotation), from its
    :func:`~apo_kb.sensor_geometry.features.object_errors`."""
    xy, z, turn = errors
    translation: FloatArray = q @ np.diag([xy**2, xy**2, z**2]) @ q.T
    return _with_rotation(translation, turn**2) if rotation else translation


def _with_rotation(translation: FloatArray, variance: float) -> FloatArray:
    k = len(translation)
    out = np.zeros((k + 1, k + 1))
    out[:k, :k] = translation
    out[k, k] = variance
    return out


def _inside(half_width: float, sigma: float) -> float:
    """Probability that a zero-mean Gaussian error of ``sigma`` is within ``±half_width``."""
    return math.erf(half_width / (math.sqrt(2) * sigma)) if sigma > 0 else 1.0


def _rotation_inside(ctx: Context, sigma_rad: float) -> float:
    """Probability that the rotation error is within the clearance over the lever."""
    return _inside(ctx.clearance_mm / (ctx.lever_mm or 1.0), sigma_rad)


def predict(c: Candidate, ctx: Context) -> Prediction:
    """Predicted errors and success probability of one feasible candidate."""
    k = len(ctx.observe)
    env, robot = priors(ctx.uncertainty, ctx.observe, ctx.rotation, ctx.lever_mm)
    total = robot.copy()  # the correcting motion
    slots = {f.slot for f in ctx.features}
    for slot in sorted(slots):
        parts = [sample_rows(f, c, ctx) for f in ctx.features if f.slot == slot]
        rows = np.concatenate([r for r, _ in parts])
        variances = np.concatenate([v for _, v in parts])
        total += fuse(robot if slot == ctx.manipulated else env, rows, np.diag(variances))[1]
    if ctx.manipulated not in slots:
        total += robot  # the manipulated object is where the robot thinks it is
    sigma = [math.sqrt(max(float(total[j, j]), 0.0)) for j in range(k)]
    enough = math.prod(_enough(f, c, ctx) for f in ctx.features)
    probability = success_probability(total, k, ctx.clearance_mm, ctx.lever_mm) * enough
    sigma_rot = math.sqrt(max(float(total[k, k]), 0.0)) if ctx.rotation else None
    return Prediction(
        sigma,
        None if sigma_rot is None else math.degrees(sigma_rot),
        total[:k, :k],
        probability,
        enough,
    )


def _enough(f: PlannedFeature, c: Candidate, ctx: Context) -> float:
    """:func:`~apo_kb.planning.coverage.enough_points` with the errors of ``f``'s object."""
    manipulated = f.slot == ctx.manipulated
    errors = object_errors(manipulated, ctx.uncertainty, ctx.rotation, ctx.lever_mm)
    return enough_points(f, c.passing[f.id], c.pose, errors, ctx.sensor.noise)


def success_probability(
    covariance: FloatArray, translations: int, clearance_mm: float, lever_mm: float | None
) -> float:
    """``∏ erf(c / (√2 σ_j))`` over the first ``translations`` DOFs of a zero-mean relative
    error, times the rotation's factor when the covariance has a rotation row after them."""
    p = math.prod(
        _inside(clearance_mm, math.sqrt(max(float(covariance[j, j]), 0.0)))
        for j in range(translations)
    )
    if len(covariance) > translations:
        sigma = math.sqrt(max(float(covariance[translations, translations]), 0.0))
        p *= _inside(clearance_mm / (lever_mm or 1.0), sigma)
    return p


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
    return inside * rotation * p.enough_points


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
