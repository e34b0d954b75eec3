"""Evaluation of candidate poses: the predicted probability that the operation succeeds.

The model (docs/planning.md):

* **What a scan measures.**  An edge gives one edge point where each laser plane of the
  scan crosses it; a face, the rays of each plane's crossing with it
  (:func:`apo_kb.planning.candidates.samples`).  Only samples that pass the candidate's
  checks count.  A sample measures one direction ``m`` (across a straight edge, radial
  on a circle or cylinder, the normal of a plane).  A face's sample
  is a measured point: its error has the variance ``σ² = (σ_range (v·m))² +
  (σ_lateral (s·m))²`` — ``v`` the laser ray, ``s`` the slit.  An edge's sample is the
  midpoint of the face's last point and where the next ray meets the face's plane
  (:func:`~apo_kb.sensing.events.face_events`): half the point's error, an error uniform
  over the rays' step on the face (``h_m``, :func:`~apo_kb.sensor_geometry.pose.
  ray_step` along ``m``), and a misread: with the chance ``q`` that the next ray's point
  counts as the face's, the point moves one step on (``s_m``,
  :attr:`~apo_kb.planning.candidates.Candidate.misread`).  So its error has the mean
  ``q s_m`` and the variance ``σ² / 4 + h_m² / 12 + q (1 − q) s_m²``.
* **The fits.**  Each feature is fitted as the measurement fits it (:func:`fitted`):
  every measured point weighs the same, and the fit reports what its kind reports (a
  line's offset and, where it fixes the rotation, its angle; a plane's offset; a
  circle's centre), with the covariance its residuals claim.
* **The unknowns** of each observed object are its displacement in the DOFs to observe
  and, when observed, its rotation ``θ`` about the vertical.  A sample at ``p`` measuring
  ``m`` gives the row ``[Q m, m · (z × p)]`` (a point off the axis sees the rotation as a
  displacement, so a straight edge's direction and a circle's centre come out of the same
  rows).
* **Priors.**  Before sensing, the environment object is where the task says within its
  localisation error (``object_position_sigma_mm`` per horizontal axis,
  ``object_rotation_sigma_deg``), the manipulated object within the robot's error
  (``robot_position_sigma_mm`` per axis, ``σ_robot / lever`` in rotation).  Each object's
  fits update its prior (:func:`fuse`, the linear-Gaussian update, weighing each fit by
  the covariance it claims), so what the features do not fix keeps its prior.  The
  simulated execution estimates with the same priors and the same update.  The
  estimate's error has the covariance ``(I − K R) P₀ (I − K R)ᵀ + K C Kᵀ`` (``K`` the
  gain, ``R`` the fits' rows, ``P₀`` the prior, ``C`` the fits' errors' covariance) and
  the mean ``K β`` (``β`` the fits' errors' mean).
* The relative covariance adds both objects' errors and the robot's error for the
  correcting motion; the relative mean ``μ`` is the environment's less the manipulated
  object's.  With clearance ``c`` per side, ``P = ∏_j P(|μ_j + e_j| ≤ c)`` over the
  observed directions (``erf(c / (√2 σ_j))`` when ``μ_j = 0``), times the rotation's
  ``P(|μ_θ + e_θ| ≤ c / lever)`` when the rotation is observed (the independent form;
  ``joint-probability`` integrates the correlated translational Gaussian by a seeded
  Monte Carlo).
* That is multiplied by the probability that every fit gets its points
  (:mod:`apo_kb.planning.coverage`) and that no other object's shadow moves an edge's
  estimate beyond the clearance (:func:`uncovered`; which exposed edge points to use is
  chosen by :func:`predict`).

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
from scipy.linalg import block_diag
from scipy.special import ndtr

from apo_kb.contact.subspace import float_rank, span_basis
from apo_kb.models.sensor import Sensor
from apo_kb.models.task_instance import Uncertainty
from apo_kb.planning.candidates import Candidate
from apo_kb.planning.coverage import enough_points
from apo_kb.primitives import kind_of
from apo_kb.primitives.rows import direction_rows
from apo_kb.sensor_geometry.features import PlannedFeature, object_errors
from apo_kb.sensor_geometry.pose import ray_step
from apo_kb.tolerance import TOL

__all__ = [
    "EVALUATORS",
    "Context",
    "Fitted",
    "Prediction",
    "fitted",
    "fuse",
    "predict",
    "priors",
    "sample_rows",
    "success_probability",
    "uncovered",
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
    :attr:`enough_points` and :attr:`uncovered`."""

    enough_points: float = 1.0
    """Probability that every feature's fit gets the points it needs
    (:mod:`apo_kb.planning.coverage`)."""

    uncovered: float = 1.0
    """Probability that no displaced object's shadow moves the estimate beyond the
    clearance (:func:`uncovered`)."""

    bias: FloatArray | None = None
    """Mean of the relative error's estimate in the observed DOFs, then the rotation
    (edge points' misreads, :attr:`~apo_kb.planning.candidates.Candidate.misread`)."""


def sample_rows(
    f: PlannedFeature, c: Candidate, ctx: Context
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """What the scan at ``c`` tells about ``f``'s object: rows (one per passing sample),
    their errors' variances and means, and the measured points each stands for."""
    s = c.passing.get(f.id)
    dim = len(ctx.observe) + (1 if ctx.rotation else 0)
    if s is None or not len(s.points):
        return np.zeros((0, dim)), np.zeros(0), np.zeros(0), np.zeros(0)
    p, noise = c.pose, ctx.sensor.noise
    rays = s.points - s.origins
    unit = rays / np.linalg.norm(rays, axis=1)[:, None]
    along = s.measures @ p.slit
    var = (noise.sigma_range_mm * np.einsum("ij,ij->i", unit, s.measures)) ** 2
    var = var + (along * noise.sigma_lateral_mm) ** 2
    mean = np.zeros(len(s.points))
    if kind_of(f).is_edge:
        # the midpoint of the face's last point and where the next ray meets the face's
        # plane: half the point's error, uniform over the rays' step on the face, and one
        # step on where the next ray's point is taken for the face's (a misread)
        step = np.einsum("ij,ij->i", ray_step(s.points, s.origins, s.normals, p), s.measures)
        chance, shift = c.misread[f.id].T if f.id in c.misread else (mean, mean)
        var = var / 4 + step**2 / 12 + chance * (1 - chance) * shift**2
        mean = chance * shift
    rows = direction_rows(s.measures, s.points, ctx.observe, ctx.rotation)
    return rows, np.maximum(var, TOL.round_off) / s.weight, mean, s.weight


@dataclass(frozen=True)
class Fitted:
    """What one feature's fit gives its object's estimate, as the measurement fits it."""

    rows: FloatArray
    """What the fit's parameters are, in the object's unknowns (rows)."""

    claimed: FloatArray
    """The covariance the fit claims for them (from its residuals), by which the estimate
    weighs them."""

    covariance: FloatArray
    """The covariance of their errors."""

    bias: FloatArray
    """The mean of their errors."""


def fitted(
    rows: FloatArray,
    variances: FloatArray,
    means: FloatArray,
    weights: FloatArray,
    reported: FloatArray | None = None,
    parameters: int = 0,
) -> Fitted:
    """One feature's least-squares fit to its points, as the simulated measurement makes
    it (:mod:`apo_kb.primitives.fits`): every measured point weighs the same, whatever
    its error (a sample weighs the points it stands for, ``weights``), and the fit claims
    the covariance its residuals give, ``σ² (JᵀJ)⁻¹`` with ``σ² = RSS / (n − p)`` (``p``
    the fit's ``parameters``, or the directions the rows span if more; the parameters
    beyond those directions, such as a plane's tilts, take their share of the expected
    residuals, exactly so where the points' errors are alike: a plane through three
    points claims nothing, and the estimate then trusts it wholly, as the measurement
    does).

    The fit reports the parameters ``reported`` (rows in the object's unknowns; default
    every direction the samples' ``rows`` span), as the feature's kind does
    (:meth:`~apo_kb.primitives.base.Primitive.rows`: a plane's offset at its points'
    centroid, not its tilt).  What else the samples' rows vary by, the fit takes up in
    parameters it does not report (a plane's tilt, a line's direction), and they weigh
    nothing.  With the samples' errors' ``variances`` and ``means``, the reported
    parameters' errors have the covariance ``G Σ Gᵀ`` and the mean ``G μ`` (``G`` their
    rows of the least-squares solution), and the claim is taken at the expected
    residuals.  Until 2026-12-17 the prediction weighed each sample by its own variance
    (the best linear estimate) and credited a face with the rotation its points' spread
    shows, neither of which the measurement does (cause 15 in docs/calibration.md).

    Example:
        >>> f = fitted(np.array([[1.0], [1.0]]), np.array([0.01, 0.04]), np.zeros(2),
        ...            np.ones(2))
        >>> round(float(f.covariance[0, 0]), 6), round(float(f.claimed[0, 0]), 6)
        (0.0125, 0.0125)
    """
    scale = float(np.abs(rows).max(initial=0.0))
    if reported is None:
        reported = _span(rows, scale)
    design = rows @ np.linalg.pinv(reported)  # the reported parameters' columns
    rest = _span((rows - design @ reported).T, scale)  # what else the rows vary by
    design = np.column_stack([design, rest.T]) if len(rest) else design
    w = np.sqrt(weights)
    u, singular, vt = np.linalg.svd(design * w[:, None], full_matrices=False)
    rank = int((singular > TOL.zero * max(float(singular.max(initial=0.0)), 1.0)).sum())
    u, singular, vt = u[:, :rank], singular[:rank], vt[:rank]
    solve = (vt.T / singular) @ (u.T * w)  # every parameter from the samples' values
    keep = solve[: len(reported)]
    covariance = keep @ (variances[:, None] * keep.T)
    bias = keep @ means
    hat = (u**2).sum(axis=1)  # leverage of each (weighted) sample
    ray = weights * variances  # one measured point's variance
    residual = float(((weights - hat) * ray).sum())
    projected = means * w - u @ (u.T @ (means * w))
    residual += float(projected @ projected)
    # the fit's parameters beyond the rows' directions take up their share of the residuals
    n, p = float(weights.sum()), max(rank, parameters)
    residual *= max(n - p, 0.0) / max(n - rank, 1.0)
    dof = max(n - p, 1.0)
    inverse = (vt.T / singular**2) @ vt
    claimed = residual / dof * inverse[: len(reported), : len(reported)]
    # as the fits do, no claim is below round-off (a fit through just enough points has no
    # residuals)
    claimed = claimed + np.eye(len(reported)) * TOL.round_off
    return Fitted(reported, claimed, covariance, bias)


def _fitted(f: PlannedFeature, c: Candidate, ctx: Context) -> Fitted:
    """:func:`fitted` for feature ``f`` at ``c``, reporting what its kind's fit reports."""
    rows, variances, means, weights = sample_rows(f, c, ctx)
    kind = kind_of(f)
    s = c.passing.get(f.id)
    if s is None or not len(s.points):
        return fitted(rows, variances, means, weights)
    at = f.centre if kind.fit_at_centre else weights @ s.points / weights.sum()
    reported = kind.rows(f, ctx.observe, ctx.rotation, at)
    return fitted(rows, variances, means, weights, reported, kind.fit_parameters)


def _span(rows: FloatArray, scale: float) -> FloatArray:
    """An orthonormal basis (rows) of the directions ``rows`` span, beyond round-off of
    ``scale``."""
    if not rows.size:
        return np.zeros((0, rows.shape[1]))
    _, singular, vt = np.linalg.svd(rows, full_matrices=False)
    rank = int((singular > TOL.zero * max(scale, 1.0)).sum())
    return np.asarray(vt[:rank], dtype=np.float64)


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


def _inside(half_width: float, sigma: float, mean: float = 0.0) -> float:
    """Probability that a Gaussian error of ``sigma`` about ``mean`` is within
    ``±half_width``."""
    if sigma <= 0:
        return 1.0 if abs(mean) <= half_width else 0.0
    scale = math.sqrt(2) * sigma
    return 0.5 * (math.erf((half_width - mean) / scale) + math.erf((half_width + mean) / scale))


def predict(c: Candidate, ctx: Context) -> Prediction:
    """Predicted errors and success probability of one feasible candidate, with the edge
    points a shadow may cover chosen: narrows ``c.passing`` (and ``c.covered`` and
    ``c.misread``) to them.

    An edge point that a displaced object's shadow may cover adds to the estimate and
    adds the risk of the shadow's boundary taken for the edge (:func:`uncovered`).  So for
    each edge feature with such points, the most exposed are left out, one more at a
    time while the feature keeps its ``min_points``, and the subset predicted best is
    kept; the measurement then expects the edge only at the points kept.  Only the
    feature whose points change is worked out again for each subset."""
    parts = {f.id: _part(f, c, ctx) for f in ctx.features}
    best = _predict(parts, ctx)
    for f in ctx.features:
        covered = c.covered.get(f.id)
        if covered is None or not np.isfinite(covered[:, :2]).any():
            continue
        passing, misread = c.passing[f.id], c.misread[f.id]
        choice = (passing, covered, misread, parts[f.id])
        order = np.argsort(-_tails(covered, ctx.clearance_mm), kind="stable")
        exposed = int(np.isfinite(covered[:, :2]).any(axis=1).sum())
        for dropped in range(1, min(exposed, len(order) - f.min_points) + 1):
            keep = np.ones(len(order), dtype=bool)
            keep[order[:dropped]] = False
            c.passing[f.id], c.covered[f.id], c.misread[f.id] = (
                passing.subset(keep),
                covered[keep],
                misread[keep],
            )
            parts[f.id] = _part(f, c, ctx)
            trial = _predict(parts, ctx)
            if trial.probability > best.probability:
                best = trial
                choice = (c.passing[f.id], c.covered[f.id], c.misread[f.id], parts[f.id])
        c.passing[f.id], c.covered[f.id], c.misread[f.id], parts[f.id] = choice
    return best


@dataclass(frozen=True)
class _Part:
    """What one feature adds to a candidate's prediction."""

    slot: str
    """The feature's slot (whose object its fit estimates)."""

    fit: Fitted
    """Its fit, as the measurement makes it (:func:`fitted`)."""

    enough: float
    """The probability that its fit gets its points (:func:`_enough`)."""

    uncovered: float
    """The probability that no shadow moves its estimate beyond the clearance
    (:func:`uncovered`)."""


def _part(f: PlannedFeature, c: Candidate, ctx: Context) -> _Part:
    """Feature ``f``'s part at ``c``, with its passing samples as they are."""
    return _Part(
        f.slot,
        _fitted(f, c, ctx),
        _enough(f, c, ctx),
        uncovered(c.covered.get(f.id, np.zeros((0, 3))), ctx.clearance_mm),
    )


def _predict(parts: dict[str, _Part], ctx: Context) -> Prediction:
    """Predicted errors and success probability from each feature's part."""
    k = len(ctx.observe)
    env, robot = priors(ctx.uncertainty, ctx.observe, ctx.rotation, ctx.lever_mm)
    total = robot.copy()  # the correcting motion
    bias = np.zeros(len(robot))  # the estimate's mean error (environment minus manipulated)
    slots = {part.slot for part in parts.values()}
    for slot in sorted(slots):
        fits = [parts[f.id].fit for f in ctx.features if f.slot == slot]
        rows = np.concatenate([f.rows for f in fits])
        claimed = block_diag(*[f.claimed for f in fits])
        covariance = block_diag(*[f.covariance for f in fits])
        prior = robot if slot == ctx.manipulated else env
        # the estimate weighs the fits by what they claim; its error is what they give
        gain, _ = fuse(prior, rows, claimed)
        keep = np.eye(len(prior)) - gain @ rows
        total += keep @ prior @ keep.T + gain @ covariance @ gain.T
        bias += (-1.0 if slot == ctx.manipulated else 1.0) * (
            gain @ np.concatenate([f.bias for f in fits])
        )
    if ctx.manipulated not in slots:
        total += robot  # the manipulated object is where the robot thinks it is
    sigma = [math.sqrt(max(float(total[j, j]), 0.0)) for j in range(k)]
    enough = math.prod(parts[f.id].enough for f in ctx.features)
    uncovered_ = math.prod(parts[f.id].uncovered for f in ctx.features)
    probability = (
        success_probability(total, k, ctx.clearance_mm, ctx.lever_mm, bias) * enough * uncovered_
    )
    sigma_rot = math.sqrt(max(float(total[k, k]), 0.0)) if ctx.rotation else None
    return Prediction(
        sigma,
        None if sigma_rot is None else math.degrees(sigma_rot),
        total[:k, :k],
        probability,
        enough,
        uncovered_,
        bias,
    )


def uncovered(covered: FloatArray, clearance_mm: float) -> float:
    """Probability that a shadow does not move an edge's estimate beyond the clearance.

    ``covered`` holds the edge's points that a displaced object's shadow may cover
    (:attr:`~apo_kb.planning.candidates.Candidate.covered`): how far the edge may move
    towards its face (``d₁``) or the other way (``d₂``) relative to the other objects
    before the shadow covers the point, and the deviation ``σ`` of that displacement.
    Beyond it, the scan shows the shadow's boundary, which stays where it was while the
    edge moves on, so the estimate lags the edge by what the displacement goes beyond it,
    and the insertion fails where the lag passes the clearance ``c``: with probability
    ``(1 - Φ((d₁ + c) / σ)) + (1 - Φ((d₂ + c) / σ))``.  The edge's points move together
    (the same displacement covers them in turn), so the point most exposed counts.

    Example:
        >>> round(uncovered(np.array([[math.inf, 0.6, 0.5]]), 0.4), 4)
        0.9772
    """
    if not len(covered):
        return 1.0
    return max(0.0, 1.0 - float(_tails(covered, clearance_mm).max()))


def _tails(covered: FloatArray, clearance_mm: float) -> FloatArray:
    """Per point of :func:`uncovered`: the chance that a shadow moves the estimate beyond
    the clearance."""
    sigma = np.maximum(covered[:, 2:3], TOL.length)
    return np.asarray(ndtr(-(covered[:, :2] + clearance_mm) / sigma).sum(axis=1))


def _enough(f: PlannedFeature, c: Candidate, ctx: Context) -> float:
    """:func:`~apo_kb.planning.coverage.enough_points` with the errors of ``f``'s object."""
    manipulated = f.slot == ctx.manipulated
    errors = object_errors(manipulated, ctx.uncertainty, ctx.rotation, ctx.lever_mm)
    return enough_points(f, c.passing[f.id], c.pose, errors, ctx.sensor.noise)


def success_probability(
    covariance: FloatArray,
    translations: int,
    clearance_mm: float,
    lever_mm: float | None,
    mean: FloatArray | None = None,
) -> float:
    """``∏ P(|e_j| ≤ c)`` over the first ``translations`` DOFs of a Gaussian relative
    error of ``covariance`` about ``mean`` (zero when not given; ``erf(c / (√2 σ_j))``
    then), times the rotation's factor when the covariance has a rotation row after
    them."""
    mu = np.zeros(len(covariance)) if mean is None else mean
    p = math.prod(
        _inside(clearance_mm, math.sqrt(max(float(covariance[j, j]), 0.0)), float(mu[j]))
        for j in range(translations)
    )
    if len(covariance) > translations:
        sigma = math.sqrt(max(float(covariance[translations, translations]), 0.0))
        p *= _inside(clearance_mm / (lever_mm or 1.0), sigma, float(mu[translations]))
    return p


def _success(c: Candidate, ctx: Context, p: Prediction) -> float:
    return p.probability


def _joint(c: Candidate, ctx: Context, p: Prediction) -> float:
    if not p.sigma_mm:
        return p.probability
    k = len(p.sigma_mm)
    mean = np.zeros(k + 1) if p.bias is None else p.bias
    rotation = (
        1.0
        if p.sigma_rotation_deg is None
        else _inside(
            ctx.clearance_mm / (ctx.lever_mm or 1.0),
            math.radians(p.sigma_rotation_deg),
            float(mean[k]),
        )
    )
    samples = np.random.default_rng(0).multivariate_normal(
        mean[:k], p.covariance, MONTE_CARLO_SAMPLES
    )
    inside = float((np.abs(samples) <= ctx.clearance_mm).all(axis=1).mean())
    return inside * rotation * p.enough_points * p.uncovered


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
