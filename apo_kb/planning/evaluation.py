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
  :attr:`~apo_kb.planning.candidates.Candidate.misread`), and a counted point off the
  face's plane (a mixed pixel's) moves it along its ray.  Both depend on where the rays
  fall, so each point's error is a function of the rays' phase, probed at eight
  fractions of the step; the points of one edge share the rays' grid
  (:func:`ray_grid_covariance`).  So the points' errors have the mean of that function
  (``q s_m`` plus the mixed pixels' move) and the covariance ``diag(σ² / 4)`` plus the
  grid's (a misread of one step next to the edge leaves the error uniform over the step
  and adds none; a mixed pixel's move adds some).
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
  the mean ``K β`` (``β`` the fits' errors' mean), for each of :data:`CLAIM_DRAWS`
  draws of the claims' scales, which scatter with their residuals
  (:func:`estimate_errors`, :func:`claim_scales`).
* The relative covariance adds both objects' errors and the robot's error for the
  correcting motion; the relative mean ``μ`` is the environment's less the manipulated
  object's.  With clearance ``c`` per side, ``P = ∏_j P(|μ_j + e_j| ≤ c)`` over the
  observed directions (``erf(c / (√2 σ_j))`` when ``μ_j = 0``), times the rotation's
  ``P(|μ_θ + e_θ| ≤ c / lever)`` when the rotation is observed (the independent form;
  ``joint-probability`` integrates the correlated translational Gaussian by a seeded
  Monte Carlo).
* That is multiplied by the probability that every fit gets its points
  (:mod:`apo_kb.planning.coverage`) and that no other object's shadow moves an edge's
  estimate beyond the clearance (:func:`~apo_kb.planning.shadows.shadowed`; which
  exposed edge points to use is chosen by :func:`predict`).  Where the object's
  displacement may take a laser line off a feature (a plane near a circle's tangent),
  the prediction is the mean over the ways those lines meet it or not, each worked out on
  the points of the lines that do.

Evaluators are pluggable (:data:`EVALUATORS`): ``success-probability``
(default), ``joint-probability``, and ``accuracy`` (the smallest predicted
error relative to the clearance, the simpler criterion of the paper's earlier
version).
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import block_diag
from scipy.special import gammaincinv, ndtr

from apo_kb.contact.subspace import complement_basis, float_rank, span_basis
from apo_kb.models.sensor import Sensor
from apo_kb.models.task_instance import Uncertainty
from apo_kb.planning.candidates import MISREAD_COLUMNS, MISREAD_PROBES, Candidate
from apo_kb.planning.coverage import enough_points
from apo_kb.planning.insertion import (
    success_probabilities,
    success_probability,
)
from apo_kb.planning.lagging import LaggingFit
from apo_kb.planning.shadows import Exposed, Relative, shadowed, tails
from apo_kb.primitives import kind_of
from apo_kb.primitives.base import LineMargin, presence_of
from apo_kb.primitives.fits import pooled_variance
from apo_kb.primitives.level_rule import LevelRule, edge_outlier_mm
from apo_kb.primitives.rows import direction_rows
from apo_kb.sensor_geometry.features import VERTICAL, PlannedFeature, object_errors, turn_limit
from apo_kb.sensor_geometry.pose import Pose, ray_step
from apo_kb.sensor_geometry.samples import Samples
from apo_kb.tolerance import TOL

__all__ = [
    "EVALUATORS",
    "Context",
    "Fitted",
    "Prediction",
    "between_features",
    "claim_scales",
    "estimate_errors",
    "feature_errors",
    "fit_errors",
    "fitted",
    "fuse",
    "point_variances",
    "predict",
    "priors",
    "ray_grid_covariance",
    "sample_rows",
    "success_probability",
]

FloatArray = NDArray[np.float64]


MONTE_CARLO_SAMPLES = 20_000
"""Samples of the joint evaluator (seeded, so results repeat)."""

GRID_HARMONICS = 32
"""Harmonics of the rays' grid covariance worked out one by one (:func:`ray_grid_covariance`)."""

PRESENT = 0.999
"""A laser line that meets a feature with at least this probability is taken to meet it
(:meth:`~apo_kb.primitives.base.Primitive.presence`)."""

FRAGILE_LINES = 3
"""The most laser lines of one feature whose meeting it or not a prediction works out
(``2 ** FRAGILE_LINES`` alternatives); the rest are taken to meet it."""

CLAIM_DRAWS = 256
"""Draws of the fits' claimed scales in a prediction (:func:`claim_scales`)."""

_STRATA_ORDER = np.array([np.random.default_rng(j).permutation(CLAIM_DRAWS) for j in range(64)])
"""The order in which the ``j``-th fit's column of :func:`claim_scales` takes its strata
(a candidate's 65th fit would repeat the first's: the bundled ones have at most four)."""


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

    face_outlier_mm: float = math.inf
    """The limit of the median-level rule of a face's fit
    (:func:`~apo_kb.primitives.level_rule.face_outlier_mm`; inf: the rule leaves every
    point)."""

    @functools.cached_property
    def state(self) -> FloatArray:
        """The directions of translation each object's estimate solves for (rows): the
        observed ones first, then the rest (:func:`state_basis`)."""
        return state_basis(self.observe)

    @property
    def observed(self) -> list[int]:
        """Where the observed DOFs sit in the estimate (:func:`observed_indices`)."""
        return observed_indices(len(self.observe), self.rotation)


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
    clearance (:func:`~apo_kb.planning.shadows.shadowed`, as the share of the insertion's
    probability it leaves)."""

    bias: FloatArray | None = None
    """Mean of the relative error's estimate in the observed DOFs, then the rotation
    (edge points' misreads, :attr:`~apo_kb.planning.candidates.Candidate.misread`)."""


def sample_rows(
    f: PlannedFeature, c: Candidate, ctx: Context, grid: EdgeGrid | None = None
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """What the scan at ``c`` tells about ``f``'s object: rows (one per passing sample, in
    every displacement and the rotation about the vertical, where a fit's parameters
    are told apart: :func:`~apo_kb.primitives.rows.direction_rows` with ``q = I``), their
    errors' variances (a vector) or, for an edge, covariance (a matrix: its points share
    the rays' grid, :func:`grid_covariance`), their errors' means, and the measured
    points each stands for.  An edge's ``grid`` is :func:`edge_grid`'s, worked out here
    unless given."""
    s = c.passing.get(f.id)
    if s is None or not len(s.points):
        return np.zeros((0, 4)), np.zeros(0), np.zeros(0), np.zeros(0)
    var = point_variances(s, c.pose, ctx.sensor) / s.weight
    rows = direction_rows(s.measures, s.points, np.eye(3), True)
    turned = _turn_second_order(f, s, ctx)
    if not kind_of(f).is_edge:
        extra = c.phase_errors.get(f.id)
        if extra is None and turned is None:
            return rows, var, np.zeros(len(s.points)), s.weight
        mean, covariance = np.zeros(len(s.points)), np.diag(var)
        if extra is not None:
            # where the rays fall, the same for every point of the scan, moves some points
            mean = extra.mean(axis=1)
            spread = extra - mean[:, None]
            covariance = covariance + spread @ spread.T / extra.shape[1]
        if turned is not None:
            mean, covariance = mean + turned[0], covariance + turned[1]
        return rows, covariance, mean, s.weight
    # the midpoint of the face's last point and where the next ray meets the face's
    # plane: half the point's error, where the edge falls between the rays (on a grid the
    # scan's points share), and one step on where the next ray's point is taken for the
    # face's (a misread)
    misread = c.misread.get(f.id, np.zeros((len(s.points), MISREAD_COLUMNS)))
    chance, shift, sunk, spread = misread[:, :4].T
    shared = grid_covariance([grid or edge_grid(f, c, ctx)])
    mean, covariance = chance * shift + sunk, np.diag(var / 4 + spread) + shared
    if turned is not None:
        mean, covariance = mean + turned[0], covariance + turned[1]
    return rows, covariance, mean, s.weight


def _turn_second_order(
    f: PlannedFeature, s: Samples, ctx: Context
) -> tuple[FloatArray, FloatArray] | None:
    """What the turn of ``f``'s object about the vertical adds to its samples' errors
    beyond the rows' linear term (:meth:`~apo_kb.primitives.base.Primitive.
    turn_curvature` ``K``, the turn ``r`` of deviation ``σ``): the mean ``σ² K`` and,
    as ``r²`` spreads about it (``var r² = 2 σ⁴``, the same ``r`` for all of them), the
    covariance ``2 σ⁴ K Kᵀ``; None where the object does not turn or the kind is not
    modelled.  (Until 2026-12-25 it was left out: on a rectangular hole turned by 2.5°,
    whose edges lie 10.1 mm from the axis, the scans' fits found each edge
    0.0094 mm a point farther out on average, and the trials' estimate erred by −0.0050
    and −0.0061 mm where the plan said none (cause 48 in docs/calibration.md).)"""
    turn = object_errors(f.slot == ctx.manipulated, ctx.uncertainty, ctx.rotation, ctx.lever_mm)[2]
    curvature = kind_of(f).turn_curvature(f, s) if turn > 0.0 else None
    if curvature is None or not curvature.any():
        return None
    return turn**2 * curvature, 2.0 * turn**4 * np.outer(curvature, curvature)


@dataclass(frozen=True)
class EdgeGrid:
    """Where one edge feature's points fall on the scan's grid of rays: what
    :func:`ray_grid_covariance` takes of them (:func:`edge_grid`)."""

    pose: Pose
    """The candidate's pose (its slit, view and ray spacing)."""

    slot: str
    """The feature's slot: points of one slot move with the same displacement."""

    rays: FloatArray
    """Per passing sample, from its laser line's origin to the crossing."""

    steps: FloatArray
    """Per sample, the rays' step along its measured direction."""

    profile: FloatArray
    """Per sample, the error its misreads add at each fraction of the step
    (:attr:`~apo_kb.planning.candidates.Candidate.misread`, oriented along the fan)."""

    moves: FloatArray
    """Per sample (rows), the steps its point moves along the fan per unit of its
    object's displacement in x, y, z and the rotation about the vertical."""

    spread: FloatArray
    """The variances of that displacement (x, y, z, rotation)."""


def edge_grid(f: PlannedFeature, c: Candidate, ctx: Context) -> EdgeGrid:
    """Edge feature ``f``'s passing samples at ``c`` on the scan's grid of rays."""
    s = c.passing[f.id]
    p = c.pose
    step = np.einsum("ij,ij->i", ray_step(s.points, s.origins, s.normals, p), s.measures)
    misread = c.misread.get(f.id, np.zeros((len(s.points), MISREAD_COLUMNS)))
    shift = misread[:, 1]
    # the profile over where the first ray beyond falls past the edge, along the fan: the
    # other way round where the edge's beyond lies against the fan
    along_fan = misread[:, 4 : 4 + MISREAD_PROBES]
    profile = np.where((shift * step < 0)[:, None], along_fan[:, ::-1], along_fan)
    # the object's displacement moves each point along its measured direction, by a step's
    # fraction that differs from point to point where the directions or levers differ
    xy, z, turn = object_errors(
        f.slot == ctx.manipulated, ctx.uncertainty, ctx.rotation, ctx.lever_mm
    )
    rows = direction_rows(s.measures, s.points, np.eye(3), True)
    moves = rows / np.where(np.abs(step) > TOL.length, step, TOL.length)[:, None]
    return EdgeGrid(
        p, f.slot, s.points - s.origins, step, profile, moves, np.array([xy, xy, z, turn]) ** 2
    )


def grid_covariance(grids: list[EdgeGrid]) -> FloatArray:
    """The covariance of the edge points' errors from where they fall between the rays
    (:func:`ray_grid_covariance`), over the samples of ``grids`` in order: the scan
    places one grid for all its lines, so the points of different edges share it too.
    The points of one slot's edges move with one displacement, of different slots'
    independently."""
    p = grids[0].pose
    sizes = [len(g.rays) for g in grids]
    phases = np.zeros((sum(sizes), sum(sizes)))
    start = np.cumsum([0, *sizes])
    for i, a in enumerate(grids):
        for j, b in enumerate(grids):
            if a.slot == b.slot:
                block = a.moves @ np.diag(a.spread) @ b.moves.T
                phases[start[i] : start[i + 1], start[j] : start[j + 1]] = block
    spacing = p.ray_spacing_mm / p.standoff_mm
    return ray_grid_covariance(
        np.concatenate([g.rays for g in grids]),
        np.concatenate([g.steps for g in grids]),
        p.slit,
        p.view,
        spacing,
        np.concatenate([g.profile for g in grids]),
        phases,
    )


def point_variances(s: Samples, p: Pose, sensor: Sensor) -> FloatArray:
    """The variance of one measured point's error along each sample's measured direction,
    from the scan at ``p``: the sensor's range noise along the sample's ray and its lateral
    noise along the slit."""
    noise = sensor.noise_at(p.standoff_mm)
    rays = s.points - s.origins
    unit = rays / np.linalg.norm(rays, axis=1)[:, None]
    along = s.measures @ p.slit
    sigma_range = sensor.sigma_range_mm(rays @ p.view)
    var = (sigma_range * np.einsum("ij,ij->i", unit, s.measures)) ** 2
    return np.asarray(np.maximum(var + (along * noise.sigma_lateral_mm) ** 2, TOL.round_off))


def ray_grid_covariance(
    rays: FloatArray,
    steps: FloatArray,
    slit: FloatArray,
    view: FloatArray,
    spacing: float,
    profile: FloatArray | None = None,
    phases: FloatArray | None = None,
) -> FloatArray:
    """Covariance of edge points' errors from where the edges fall between the rays.

    Each laser line's rays fan out at the same angular spacing (``spacing``, the tangent
    between neighbours) and the scan places the grid at a phase ``φ`` it does not control,
    the same for every line.  An edge crossed by line ``i`` at ``a_i`` rays along the fan
    (``rays``: from each line's origin to its crossing) gets its point half a step beyond
    the face's last ray: with the first ray beyond the edge along the fan (towards
    ``slit``) a fraction ``u_i = frac(φ − a_i)`` of a step past it, an error of
    ``h_i (u_i − ½)`` (``steps``: the step along the measured direction).  With ``φ``
    uniform, two points' errors have the covariance ``h_i h_j c(d)``,
    ``c(d) = 1/12 − d (1 − d) / 2``, ``d = frac(a_i − a_j)``: an edge across the slit that
    every line meets at the same place in its fan has one error for all its points, which
    a fit cannot average and its residuals do not show.

    Where the ray beyond falls also decides what else moves the point (``profile``: per
    point, rows, the error it adds at :data:`~apo_kb.planning.candidates.MISREAD_PROBES`
    even fractions ``u`` of the step, from its misreads, :func:`sample_rows`): the
    measurement may take the first ray beyond for the face's and move the point a step
    on, or take a mixed pixel's point off the face.  Each point's error is then a function
    ``e_i(u)`` of the phase, the sawtooth plus the profile (held over each fraction's
    share of the step), and two points' covariance is the sum over harmonics ``k`` of
    ``2 Re(E_i(k) E_j(k)*) e^{−2πik(a_i − a_j)}``, ``E_i(k)`` the Fourier coefficients of
    ``e_i``.  A misread over the fraction ``q`` of a step next to the edge (``q`` steps
    there) moves the point exactly when its error would be among the fraction ``q``
    farthest the other way: the error stays uniform over one step and only its phase
    moves; a profile that does not so complement the sawtooth (a mixed pixel's point
    along its ray, a misread of two steps) adds variance, the same in every line that
    meets its edge at the same phase.

    The object's displacement moves each point along its measured direction, and so its
    phase (``phases``: the phases' covariance from it, in steps²); where it moves points
    unlike (a circle's, whose directions differ; a long edge's, which the object's
    rotation turns), ``d`` varies by a Gaussian of variance ``σ² = P_ii + P_jj − 2 P_ij``
    and each harmonic is averaged over it: multiplied by ``exp(−2π²k²σ²)``.  Over an edge
    long against the step, a rotation of a degree leaves its points' errors all but
    independent.  :data:`GRID_HARMONICS` harmonics are summed; beyond them the sawtooth's
    are added at once, smoothed as the last (the profile's are left out).

    Example:
        >>> r = np.array([[0.0, 0, -100], [0.0, 0.15, -100]])
        >>> c = ray_grid_covariance(r, np.array([0.3, 0.3]), np.array([0.0, 1, 0]),
        ...                         np.array([0.0, 0, -1]), 0.003)
        >>> (c * 12 / 0.09).round(3).tolist()  # half a step apart: correlation -1/2
        [[1.0, -0.5], [-0.5, 1.0]]
    """
    phase = (rays @ slit) / (rays @ view) / spacing
    d = np.mod(phase[:, None] - phase[None, :], 1.0)
    k = np.arange(1, GRID_HARMONICS + 1)[:, None]
    # the sawtooth's coefficients, i h / (2πk), turned by each point's phase
    turn = -2 * np.pi * k * phase[None, :]
    size = steps[None, :] / (2 * np.pi * k)
    real, imag = -size * np.sin(turn), size * np.cos(turn)
    if profile is not None and len(profile):
        bins = profile.shape[1]
        centred = profile - profile.mean(axis=1, keepdims=True)
        at = 2 * np.pi * k * (np.arange(bins) + 0.5) / bins  # (harmonics, fractions)
        held = np.sin(np.pi * k / bins) / (np.pi * k)  # each value held over its fraction
        extra_real, extra_imag = held * (np.cos(at) @ centred.T), -held * (np.sin(at) @ centred.T)
        cos_t, sin_t = np.cos(turn), np.sin(turn)
        real = real + extra_real * cos_t - extra_imag * sin_t
        imag = imag + extra_real * sin_t + extra_imag * cos_t
    pairs = 2 * (real[:, :, None] * real[:, None, :] + imag[:, :, None] * imag[:, None, :])
    sawtooth = np.outer(steps, steps)
    exact = 1 / 12 - d * (1 - d) / 2  # the sawtooth's, all its harmonics
    summed = (
        np.cos(2 * np.pi * k[:, :, None] * d[None]) / (2 * np.pi**2 * k[:, :, None] ** 2)
    ).sum(axis=0)
    if phases is None:
        c = pairs.sum(axis=0) + sawtooth * (exact - summed)
    else:
        own = np.diagonal(phases)
        variance = np.maximum(own[:, None] + own[None, :] - 2 * phases, 0.0)
        smooth = np.exp(-2 * np.pi**2 * k[:, :, None] ** 2 * variance[None])
        # the harmonics beyond the last are smoothed at least as much as it
        c = (pairs * smooth).sum(axis=0) + sawtooth * (exact - summed) * smooth[-1]
    return np.asarray(c, dtype=np.float64)


@dataclass(frozen=True)
class Fitted:
    """What one feature's fit gives its object's estimate, as the measurement fits it."""

    rows: FloatArray
    """What the fit's parameters are, in the object's unknowns (rows)."""

    covariance: FloatArray
    """The covariance of their errors."""

    bias: FloatArray
    """The mean of their errors."""

    unit: FloatArray
    """``(JᵀJ)⁻¹`` of the reported parameters: the claim per unit of the residuals' pooled
    mean square."""

    sensitivity: FloatArray
    """How the reported parameters move with each sample's value along its measured
    direction (parameters × samples): :attr:`bias` is it times the samples' means."""

    dof: float = 0.0
    """The residuals' degrees of freedom (``n − p``) behind the claim: the claim's scale is
    the residuals' mean square, so it scatters as ``χ²_ν / ν`` about :attr:`claimed`
    (zero: the fit has no residuals and claims nothing)."""

    rss: float = 0.0
    """The residuals' expected sum of squares behind :attr:`claimed`."""

    floor: float = 0.0
    """The sensor's variance of a point (:meth:`~apo_kb.primitives.base.Primitive.floor`),
    which the fit pools with its residuals' (:func:`~apo_kb.primitives.fits.pooled_variance`)."""

    @property
    def claimed(self) -> FloatArray:
        """The covariance the fit claims for its parameters at its expected residuals, by
        which the estimate weighs them."""
        return np.asarray(self.claims(np.ones(1))[0])

    def claims(self, scales: FloatArray) -> FloatArray:
        """The covariance claimed at each of the residuals' scales ``scales`` (draws of
        :func:`claim_scales`, stacked on a leading axis): the residuals' sum of squares
        ``s RSS`` pooled with :attr:`floor`, times ``(JᵀJ)⁻¹``, and never below round-off
        (a fit through just enough points has no residuals)."""
        square = pooled_variance(scales * self.rss, self.dof, self.floor)
        rounding = np.eye(len(self.unit)) * TOL.round_off
        return np.asarray(np.einsum("s,mn->smn", square, self.unit) + rounding)


def fitted(
    rows: FloatArray,
    variances: FloatArray,
    means: FloatArray,
    weights: FloatArray,
    reported: FloatArray | None = None,
    parameters: int = 0,
    floor: float = 0.0,
) -> Fitted:
    """One feature's least-squares fit to its points, as the simulated measurement makes
    it (:mod:`apo_kb.primitives.fits`): every measured point weighs the same, whatever
    its error (a sample weighs the points it stands for, ``weights``), and the fit claims
    the covariance its residuals give, ``σ² (JᵀJ)⁻¹`` with ``σ² = RSS / (n − p)`` (``p``
    the fit's ``parameters``, or the directions the rows span if more; the parameters
    beyond those directions, such as a plane's tilts, take their share of the expected
    residuals, exactly so where the points' errors are alike: a plane through three
    points claims nothing, and the estimate then trusts it wholly, as the measurement
    does), the residuals pooled with the sensor's variance of a point ``floor`` as the fits
    pool them (:func:`~apo_kb.primitives.fits.pooled_variance`).

    The fit reports the parameters ``reported`` (rows in the object's unknowns; default
    every direction the samples' ``rows`` span), as the feature's kind does
    (:meth:`~apo_kb.primitives.base.Primitive.rows`: a plane's offset at its points'
    centroid, not its tilt).  What else the samples' rows vary by, the fit takes up in
    parameters it does not report (a plane's tilt, a line's direction), and they weigh
    nothing.  With the samples' errors' ``variances`` (or their covariance, a matrix)
    and ``means``, the reported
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
    # the expected residuals: each point's beyond its sample's mean, then the samples'
    if variances.ndim == 2:
        covariance = keep @ variances @ keep.T
        scaled = variances * np.outer(w, w)
        within = np.diagonal(scaled)
        between = float(np.trace(scaled) - np.trace(u.T @ scaled @ u))
    else:
        covariance = keep @ (variances[:, None] * keep.T)
        within = weights * variances  # one measured point's variance
        between = float(((1 - (u**2).sum(axis=1)) * within).sum())
    bias = keep @ means
    residual = float(((weights - 1) * within).sum()) + between
    projected = means * w - u @ (u.T @ (means * w))
    residual += float(projected @ projected)
    # the fit's parameters beyond the rows' directions take up their share of the residuals
    n, p = float(weights.sum()), max(rank, parameters)
    residual *= max(n - p, 0.0) / max(n - rank, 1.0)
    inverse = (vt.T / singular**2) @ vt
    unit = inverse[: len(reported), : len(reported)]
    return Fitted(reported, covariance, bias, unit, keep, max(n - p, 0.0), residual, floor)


def _fitted(f: PlannedFeature, c: Candidate, ctx: Context, grid: EdgeGrid | None = None) -> Fitted:
    """:func:`fitted` for feature ``f`` at ``c``, reporting what its kind's fit reports.

    The fit's parameters are the feature's, whatever the unknowns (a line's offset and
    angle, which the rotation alone does not tell apart), so it is worked out in every
    displacement and the rotation, then reported in the unknowns.  An edge's ``grid``
    (:func:`edge_grid`) is passed on to :func:`sample_rows` where it is already known."""
    rows, variances, means, weights = sample_rows(f, c, ctx, grid)
    kind = kind_of(f)
    s = c.passing.get(f.id)
    if s is None or not len(s.points):
        dim = len(ctx.state) + (1 if ctx.rotation else 0)
        return fitted(np.zeros((0, dim)), variances, means, weights)
    at = f.centre if kind.fit_at_centre else weights @ s.points / weights.sum()
    every = np.eye(3)
    floor = kind.floor(ctx.sensor.noise_at(c.pose.standoff_mm), c.pose.ray_spacing_mm)
    fit = fitted(
        rows,
        variances,
        means,
        weights,
        kind.rows(f, every, True, at),
        kind.fit_parameters,
        floor,
    )
    reported = kind.rows(f, ctx.state, ctx.rotation, at)
    k = len(reported)
    return Fitted(
        reported,
        fit.covariance[:k, :k],
        fit.bias[:k],
        fit.unit[:k, :k],
        fit.sensitivity[:k],
        fit.dof,
        fit.rss,
        floor,
    )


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
    """Covariances before sensing, along the directions ``q`` (rows: the observed ones, or
    an estimate's :func:`state_basis`), then the rotation: the environment object's
    (horizontal localisation error) and the manipulated object's (the robot's error, which
    is also the error of each correcting motion)."""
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


def predict(c: Candidate, ctx: Context) -> Prediction:
    """Predicted errors and success probability of one feasible candidate, with the edge
    points a shadow may cover chosen: narrows ``c.passing`` (and ``c.covered`` and
    ``c.misread``) to them.

    An edge point that a displaced object's shadow may cover adds to the estimate and
    adds the risk of the shadow's boundary taken for the edge
    (:func:`~apo_kb.planning.shadows.shadowed`).  So for each edge feature with such
    points, the most exposed are left out, one more at a time while the feature keeps its
    ``min_points``, and the subset predicted best is kept; the measurement then expects
    the edge only at the points kept.  Only the feature whose points change is worked out
    again for each subset."""
    parts = {f.id: _part(f, c, ctx) for f in ctx.features}
    best = _predict(parts, ctx)
    for f in ctx.features:
        covered = c.covered.get(f.id)
        if covered is None or not np.isfinite(covered[:, :2]).any():
            continue
        measured = _measured(c, f.id)
        choice = (measured, parts[f.id])
        order = np.argsort(-tails(covered, ctx.clearance_mm), kind="stable")
        exposed = int(np.isfinite(covered[:, :2]).any(axis=1).sum())
        for dropped in range(1, min(exposed, len(order) - f.min_points) + 1):
            keep = np.ones(len(order), dtype=bool)
            keep[order[:dropped]] = False
            _measure(c, f.id, _narrowed(measured, keep))
            parts[f.id] = _part(f, c, ctx)
            trial = _predict(parts, ctx)
            if trial.probability > best.probability:
                best = trial
                choice = (_measured(c, f.id), parts[f.id])
        _measure(c, f.id, choice[0])
        parts[f.id] = choice[1]
    return best


def feature_errors(c: Candidate, ctx: Context) -> dict[str, tuple[FloatArray, FloatArray]]:
    """Feature id → the mean and covariance of its fit's errors in its reported
    parameters at ``c`` (:attr:`Fitted.bias`, :attr:`Fitted.covariance`: the edge points'
    misreads, the sensor's noise and the ray grid), the mixture over the ways its laser
    lines may meet it (:func:`_part`), with ``c``'s samples as :func:`predict` chose
    them: what the prediction expects of every scan like this one.  The loop's forecast
    carries them through each update (:class:`~apo_kb.sensing.trial.Trial`), with
    :func:`between_features` (both at once: :func:`fit_errors`).  The ways in which a
    feature gets no points are left out of its mixture, and a feature that gets none in
    every way is left out."""
    return _own_errors(_fitted_ways(c, ctx))


def between_features(c: Candidate, ctx: Context) -> dict[tuple[str, str], FloatArray]:
    """``(i, j)`` → the covariance of edge ``i``'s fit errors with edge ``j``'s (rows:
    ``i``'s reported parameters), for every pair of edges of one slot in
    :func:`feature_errors`, ``i`` before ``j`` in the context's order: the scan's one grid
    of rays that their points share, ``G_i C_ij G_jᵀ`` (:func:`grid_covariance`'s block
    between them, ``G`` each fit's :attr:`Fitted.sensitivity`), averaged over both
    features' ways of meeting the lines, taken as independent (the prediction's
    combinations, :func:`_predict`; their mean errors then add nothing).  What the
    prediction adds across features (:func:`_across_edges`), so that the loop's first
    estimate is expected to err as the plan predicts.  Pairs on two objects are left out:
    the loop keeps each object's error apart, and their points, moving independently,
    correlate by less than 0.001 on the bundled operations (docs/calibration.md).  Until
    2026-12-25 the loop took every pair as independent (cause 45)."""
    return _between(_fitted_ways(c, ctx), ctx)


def fit_errors(
    c: Candidate, ctx: Context
) -> tuple[dict[str, tuple[FloatArray, FloatArray]], dict[tuple[str, str], FloatArray]]:
    """:func:`feature_errors` and :func:`between_features` at ``c``, the features' parts
    worked out once for both."""
    ways = _fitted_ways(c, ctx)
    return _own_errors(ways), _between(ways, ctx)


def _own_errors(
    ways: dict[str, list[tuple[float, _Part]]],
) -> dict[str, tuple[FloatArray, FloatArray]]:
    """Each feature's mixture of its ways' errors (:func:`feature_errors`)."""
    out = {}
    for fid, found in ways.items():
        biases = np.array([p.fit.bias for _, p in found])
        spreads = np.array([p.fit.covariance for _, p in found])
        weights = np.array([w for w, _ in found])
        mean = weights @ biases
        second = np.einsum("a,amn->mn", weights, spreads + np.einsum("am,an->amn", biases, biases))
        out[fid] = (mean, second - np.outer(mean, mean))
    return out


def _between(
    ways: dict[str, list[tuple[float, _Part]]], ctx: Context
) -> dict[tuple[str, str], FloatArray]:
    """The pairs of one slot's edges and their fits' covariance (:func:`between_features`)."""
    ids = [f.id for f in ctx.features if f.id in ways]
    slot = {f.id: f.slot for f in ctx.features}
    out = {}
    for n, i in enumerate(ids):
        for j in ids[n + 1 :]:
            if slot[i] != slot[j]:
                continue
            size = (len(ways[i][0][1].fit.bias), len(ways[j][0][1].fit.bias))
            total = np.zeros(size)
            for (wa, a), (wb, b) in itertools.product(ways[i], ways[j]):
                if a.grid is None or b.grid is None:
                    continue
                shared = grid_covariance([a.grid, b.grid])[: len(a.grid.rays), len(a.grid.rays) :]
                total += wa * wb * (a.fit.sensitivity @ shared @ b.fit.sensitivity.T)
            if total.any():
                out[(i, j)] = total
    return out


def _fitted_ways(c: Candidate, ctx: Context) -> dict[str, list[tuple[float, _Part]]]:
    """Per feature, the ways of :func:`_part` in which its fit gets its points, their
    probabilities normalised over them; a feature with none is left out."""
    out = {}
    for f in ctx.features:
        size = len(kind_of(f).rows(f, ctx.state, ctx.rotation, f.centre))
        found = [(w, p) for w, p in _part(f, c, ctx) if len(p.fit.bias) == size]
        if found:
            total = sum(w for w, _ in found)
            out[f.id] = [(w / total, p) for w, p in found]
    return out


Measured = tuple[
    Samples, FloatArray | None, FloatArray | None, FloatArray | None, FloatArray | None
]
"""What a candidate holds of one feature's samples: the passing ones, and per sample how
far a shadow may cover it, its misread, its detection and its errors from where the rays
fall (None where the candidate has none)."""


def _measured(c: Candidate, fid: str) -> Measured:
    return (
        c.passing[fid],
        c.covered.get(fid),
        c.misread.get(fid),
        c.detected.get(fid),
        c.phase_errors.get(fid),
    )


def _narrowed(m: Measured, keep: NDArray[np.bool_]) -> Measured:
    """The samples where ``keep`` holds."""
    passing, *per_sample = m
    covered, misread, detected, phase = (None if a is None else a[keep] for a in per_sample)
    return passing.subset(keep), covered, misread, detected, phase


def _measure(c: Candidate, fid: str, m: Measured) -> None:
    """Let ``c`` measure feature ``fid`` at the samples ``m``."""
    c.passing[fid] = m[0]
    for table, value in zip((c.covered, c.misread, c.detected, c.phase_errors), m[1:], strict=True):
        if value is not None:
            table[fid] = value


@dataclass(frozen=True)
class _Part:
    """What one feature adds to a candidate's prediction."""

    slot: str
    """The feature's slot (whose object its fit estimates)."""

    fit: Fitted
    """Its fit, as the measurement makes it (:func:`fitted`)."""

    enough: float
    """The probability that its fit gets its points (:func:`_enough`)."""

    covered: FloatArray
    """Per passing sample, how far it may move before another object's shadow covers
    it (:attr:`~apo_kb.planning.candidates.Candidate.covered`; no rows: no such risk)."""

    moved_by: FloatArray
    """Per passing sample, how its point moves along its measured direction with its
    object's displacement (rows in the estimate's unknowns, :func:`direction_rows`)."""

    grid: EdgeGrid | None = None
    """An edge's passing samples on the scan's grid of rays (:func:`edge_grid`), whose
    errors correlate with other edges' (None: a face, or no samples)."""

    lagging: LaggingFit | None = None
    """How an edge's fit leaves out points that lag it (:func:`_lagging`; None: a face,
    or no samples)."""

    given: tuple[Given, ...] = ()
    """The laser lines this way of measuring the feature has meet it or not, each a
    condition on its object's displacement (:func:`_part`; none: the feature's one way)."""

    follows: FloatArray = field(default_factory=lambda: np.zeros(0))
    """Per passing sample, how much its point's error moves per millimetre that its
    object moves along its measured direction relative to the objects that do not move
    with it (the last column of :attr:`~apo_kb.planning.candidates.Candidate.misread`;
    none: a face)."""


@dataclass(frozen=True)
class Given:
    """A condition on an object's displacement that one way of measuring a feature comes
    with: a laser line still meets the feature while ``row · x`` (``x`` the object's
    displacement in the estimate's unknowns) stays below :attr:`margin_mm`, and misses it
    beyond (:class:`~apo_kb.primitives.base.LineMargin`)."""

    slot: str
    """The object's slot."""

    row: FloatArray
    """The displacement's direction in the estimate's unknowns."""

    margin_mm: float
    """How far along it the line still meets the feature."""

    met: bool
    """Whether the line meets the feature in this way."""


Alternatives = list[tuple[float, _Part]]
"""A feature's part as alternatives with their probabilities (one, with probability one,
unless its object's displacement may take some laser lines off it)."""


def _part(f: PlannedFeature, c: Candidate, ctx: Context) -> Alternatives:
    """Feature ``f``'s part at ``c``, with its passing samples as they are: one part per
    way the laser lines that may miss it (:func:`~apo_kb.primitives.base.presence_of` of
    the kind's line margins, at most :data:`FRAGILE_LINES` of them, the most likely to)
    meet it or not, with its probability, worked out on the samples of the lines that
    meet it."""
    passing = c.passing.get(f.id)
    if passing is None or not len(passing.points):
        return [(1.0, _one_part(f, c, ctx))]
    manipulated = f.slot == ctx.manipulated
    errors = object_errors(manipulated, ctx.uncertainty, ctx.rotation, ctx.lever_mm)
    margins = kind_of(f).line_margins(f, passing)
    presence = presence_of(margins, passing, errors)
    if f.id in c.detected:  # and whether the face beside the edge gives the line a point
        presence = presence * c.detected[f.id]
    if presence.min() >= PRESENT:
        return [(1.0, _one_part(f, c, ctx))]
    labels, line = np.unique(passing.line, return_inverse=True)
    line = line.ravel()
    chance = np.ones(int(line.max(initial=-1)) + 1)
    np.minimum.at(chance, line, presence)
    fragile = [int(k) for k in np.argsort(chance, kind="stable") if chance[k] < PRESENT]
    fragile = fragile[:FRAGILE_LINES]
    if not fragile:
        return [(1.0, _one_part(f, c, ctx))]
    measured = _measured(c, f.id)
    out: Alternatives = []
    for met in itertools.product((True, False), repeat=len(fragile)):
        weight = math.prod(
            float(chance[k]) if m else 1.0 - float(chance[k])
            for k, m in zip(fragile, met, strict=True)
        )
        keep = ~np.isin(line, [k for k, m in zip(fragile, met, strict=True) if not m])
        _measure(c, f.id, _narrowed(measured, keep))
        given = tuple(
            _given(f, margins[int(labels[k])], m, ctx)
            for k, m in zip(fragile, met, strict=True)
            if int(labels[k]) in margins
        )
        out.append((weight, replace(_one_part(f, c, ctx), given=given)))
    _measure(c, f.id, measured)
    return out


def _given(f: PlannedFeature, m: LineMargin, met: bool, ctx: Context) -> Given:
    """The condition that line margin ``m`` of ``f`` sets on its object's displacement,
    in the estimate's unknowns: the translation along ``ctx.state``, then the turn about
    the vertical through the origin, which moves the feature's centre by ``z × c``."""
    row = ctx.state @ m.direction
    if ctx.rotation:
        row = np.append(row, float(m.direction @ np.cross(VERTICAL, m.centre)))
    return Given(f.slot, row, m.margin_mm, met)


def _one_part(f: PlannedFeature, c: Candidate, ctx: Context) -> _Part:
    """Feature ``f``'s part at ``c``, every passing sample measured."""
    s = c.passing.get(f.id)
    dim = len(ctx.state) + int(ctx.rotation)
    moved_by = (
        np.zeros((0, dim))
        if s is None
        else direction_rows(s.measures, s.points, ctx.state, ctx.rotation)
    )
    grid = edge_grid(f, c, ctx) if s is not None and len(s.points) and kind_of(f).is_edge else None
    misread = c.misread.get(f.id)
    return _Part(
        f.slot,
        _fitted(f, c, ctx, grid),
        _enough(f, c, ctx),
        c.covered.get(f.id, np.zeros((0, 3))),
        moved_by,
        grid,
        None if grid is None else _lagging(f, c, ctx, grid),
        follows=np.zeros(len(moved_by)) if misread is None else misread[:, -1],
    )


def _lagging(f: PlannedFeature, c: Candidate, ctx: Context, grid: EdgeGrid) -> LaggingFit:
    """Edge ``f``'s fit at ``c`` as it treats lagging points: its points' own errors
    along their measured directions (half the measured point's, :func:`point_variances`,
    and the rays' step, uniform), and the trial's limits."""
    s, p = c.passing[f.id], c.pose
    own = point_variances(s, p, ctx.sensor) / 4 + grid.steps**2 / 12
    limit = edge_outlier_mm(ctx.sensor.noise_at(p.standoff_mm), p.ray_spacing_mm)
    manipulated = f.slot == ctx.manipulated
    turn = turn_limit(manipulated, ctx.uncertainty, ctx.rotation, ctx.lever_mm)
    return LaggingFit.of(f, s, own, limit, turn)


def _predict(parts: dict[str, Alternatives], ctx: Context) -> Prediction:
    """Predicted errors and success probability from each feature's part: over every
    combination of the features' alternatives, their mixture."""
    combos = list(itertools.product(*[parts[f.id] for f in ctx.features]))
    found = [
        (
            math.prod(w for w, _ in combo),
            _predict_one(
                {f.id: part for f, (_, part) in zip(ctx.features, combo, strict=True)}, ctx
            ),
        )
        for combo in combos
    ]
    if len(found) == 1:
        return found[0][1]
    return _mixture(found, len(ctx.observe))


def _mixture(found: list[tuple[float, Prediction]], k: int) -> Prediction:
    """The prediction of alternatives with their probabilities: the mean probability, and
    the covariance and mean of the mixture of their errors."""
    weights = np.array([w for w, _ in found])
    weights = weights / weights.sum()
    means = np.array([p.bias if p.bias is not None else np.zeros(k + 1) for _, p in found])
    mean = weights @ means
    covariance = sum(
        w * (p.covariance + np.outer(m[:k], m[:k]))
        for w, (_, p), m in zip(weights, found, means, strict=True)
    ) - np.outer(mean[:k], mean[:k])
    rotation = None
    if found[0][1].sigma_rotation_deg is not None:
        variance = (
            sum(
                w * (math.radians(p.sigma_rotation_deg or 0.0) ** 2 + m[k] ** 2)
                for w, (_, p), m in zip(weights, found, means, strict=True)
            )
            - mean[k] ** 2
        )
        rotation = math.degrees(math.sqrt(max(float(variance), 0.0)))
    return Prediction(
        [math.sqrt(max(float(covariance[j, j]), 0.0)) for j in range(k)],
        rotation,
        np.asarray(covariance, dtype=np.float64),
        min(1.0, float(weights @ [p.probability for _, p in found])),  # (round-off above 1)
        float(weights @ [p.enough_points for _, p in found]),
        float(weights @ [p.uncovered for _, p in found]),
        mean,
    )


def _predict_one(parts: dict[str, _Part], ctx: Context) -> Prediction:
    """Predicted errors and success probability from one part of each feature.

    The estimate weighs each fit by the covariance it claims, whose scale is its residuals'
    mean square; with few residuals that scatters (:attr:`Fitted.dof`), and a fit whose
    residuals happen to be small outweighs the rest and the prior beyond what its errors
    deserve.  So the errors are worked out for :data:`CLAIM_DRAWS` draws of every fit's
    scale (:func:`claim_scales`), each a Gaussian; the probability is their mean and the
    reported covariance their mixture's."""
    k = len(ctx.observe)
    env, robot = priors(ctx.uncertainty, ctx.state, ctx.rotation, ctx.lever_mm)
    slots = sorted({part.slot for part in parts.values()})
    names = [[f.id for f in ctx.features if f.slot == slot] for slot in slots]
    groups = [[parts[name].fit for name in group] for group in names]
    scales = claim_scales([fit.dof for fits in groups for fit in fits])
    total = np.broadcast_to(robot, (len(scales), *robot.shape)).copy()  # the correcting motion
    bias = np.zeros((len(scales), len(robot)))  # the estimate's mean error (env - manipulated)
    # per feature: its shadows, how its samples move the relative estimate and how they
    # follow the relative displacement (the environment object's less the manipulated's)
    exposed: list[Exposed] = []
    # per edge: its samples on the rays' grid and how they move the relative estimate
    edges: list[tuple[EdgeGrid, FloatArray]] = []
    # how the relative estimate's error follows the objects' own displacements: minus the
    # covariance of each object's error with its displacement (env, and manipulated)
    follows = np.broadcast_to(env + robot, total.shape).copy()
    # how the relative estimate's error moves with the relative displacement through
    # misreads that follow it (draws, unknowns, unknowns)
    misread = np.zeros(total.shape)
    first = 0
    keeps: dict[str, FloatArray] = {}
    for slot, fits, group in zip(slots, groups, names, strict=True):
        prior = robot if slot == ctx.manipulated else env
        scale = scales[:, first : first + len(fits)]
        errors, means, moved, kept = estimate_errors(prior, fits, scale)
        keeps[slot] = kept
        first += len(fits)
        total += errors
        follows += kept - prior
        sign = -1.0 if slot == ctx.manipulated else 1.0
        bias += sign * means
        start = 0
        for name, fit in zip(group, fits, strict=True):
            size = fit.sensitivity.shape[1]
            part = parts[name]
            exposed.append(
                Exposed(
                    part.covered,
                    sign * moved[:, :, start : start + size],
                    sign * part.moved_by,
                    part.lagging,
                )
            )
            if part.grid is not None and size:
                edges.append((part.grid, exposed[-1].moves))
            if part.follows.any():
                e = exposed[-1]
                misread += np.einsum("dki,i,ij->dkj", e.moves, part.follows, e.rows)
            start += size
    total += _across_edges(edges)
    total, follows = _following(total, follows, misread, env + robot)
    given = [g for name in parts for g in parts[name].given]
    total, bias = _conditioned(total, bias, given, keeps, env, robot, ctx.manipulated)
    if ctx.manipulated not in slots:
        total += robot  # the manipulated object is where the robot thinks it is
    seen = ctx.observed  # the insertion needs the observed DOFs only
    total, bias = total[:, seen][:, :, seen], bias[:, seen]
    mixture = total.mean(axis=0) + np.cov(bias.T, bias=True).reshape(total.shape[1:])
    sigma = [math.sqrt(max(float(mixture[j, j]), 0.0)) for j in range(k)]
    enough = math.prod(parts[f.id].enough for f in ctx.features)
    inside = float(success_probabilities(total, k, ctx.clearance_mm, ctx.lever_mm, bias).mean())
    exposed = [replace(e, moves=e.moves[:, seen]) for e in exposed]
    relative = Relative(total, bias, follows[:, seen], env + robot)
    uncovered = shadowed(relative, exposed, k, ctx.clearance_mm, ctx.lever_mm, inside)
    uncovered_ = uncovered / inside if inside > 0 else 1.0
    probability = min(1.0, uncovered * enough)  # (round-off may take it above 1)
    sigma_rot = math.sqrt(max(float(mixture[k, k]), 0.0)) if ctx.rotation else None
    return Prediction(
        sigma,
        None if sigma_rot is None else math.degrees(sigma_rot),
        mixture[:k, :k],
        probability,
        enough,
        uncovered_,
        bias.mean(axis=0),
    )


def _following(
    total: FloatArray, follows: FloatArray, moved: FloatArray, displaced: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The relative estimate's error (per draw: ``total`` covariance, ``follows`` minus
    its covariance with the relative displacement, :class:`~apo_kb.planning.shadows.
    Relative`) once it also moves by ``moved`` times the relative displacement (of
    covariance ``displaced``): edge points whose misreads depend on where the objects that
    do not move with the edge's object lie (the last column of :attr:`~apo_kb.planning.
    candidates.Candidate.misread`) err with that displacement, which the prior's share of
    the estimate errs with too.  Until 2026-12-25 a misread was taken where those objects
    lie nominally: on a hole's edge seen past a block above it, the block's shadow decides
    whether the pixels across the rim mix the rim's depth with the hole's side wall's, and
    the edge's fit erred by 0.040 mm over the scans (0.042 without noise) where the plan
    said 0.025 (cause 52 in docs/calibration.md)."""
    if not moved.any():
        return total, follows
    turned = moved.transpose(0, 2, 1)
    total = (
        total + moved @ displaced @ turned - follows @ turned - moved @ follows.transpose(0, 2, 1)
    )
    return total, follows - moved @ displaced


def _conditioned(
    total: FloatArray,
    bias: FloatArray,
    given: list[Given],
    keeps: dict[str, FloatArray],
    env: FloatArray,
    robot: FloatArray,
    manipulated: str,
) -> tuple[FloatArray, FloatArray]:
    """The relative estimate's error (per draw: ``total`` covariance, ``bias`` mean, in
    the estimate's unknowns) given the conditions its way of measuring comes with.

    A laser line that meets a feature only while its object's displacement stays below a
    margin along ``row`` (:class:`Given`) ties that way's estimate to the displacement: the
    way that misses the line happens only with the object moved far along ``row``, and
    a prior that its fewer points do not wholly override then keeps more of that move.
    With ``w = row · x / s`` (``s²`` = ``row P₀ rowᵀ``) and the error's covariance with
    it ``c = ∓ (I − K R) P₀ rowᵀ / s`` (:func:`estimate_errors`; minus for the environment
    object, whose error is the relative error's, plus for the manipulated), the error
    given ``w`` below the margin ``m`` (the line met) or above it (missed) has its mean
    moved by ``c E[w]`` and its covariance by ``c cᵀ (Var[w] − 1)``, the truncated normal's
    moments.  Several conditions are taken one after the other, as if independent.  Until
    2026-12-25 each way was given the error of an unconditioned displacement: on a
    generated peg's hole whose laser line 0.08 mm inside the rim's tangent is lost with
    the hole moved that far (σ 0.243 mm), the six-point way erred by a mean the trials
    show and the plan did not (cause 51 in docs/calibration.md)."""
    for g in given:
        prior = robot if g.slot == manipulated else env
        s = math.sqrt(max(float(g.row @ prior @ g.row), 0.0))
        kept = keeps.get(g.slot)
        if kept is None or s <= TOL.length:
            continue
        sign = 1.0 if g.slot == manipulated else -1.0
        c = sign * (kept @ g.row) / s  # draws, unknowns
        m = g.margin_mm / s
        mean, variance = _truncated_moments(m, below=g.met)
        bias = bias + c * mean
        total = total + (variance - 1.0) * c[:, :, None] * c[:, None, :]
    return total, bias


def _truncated_moments(m: float, below: bool) -> tuple[float, float]:
    """The mean and variance of a standard normal given it lies below ``m`` (or above).

    Example:
        >>> [round(v, 4) for v in _truncated_moments(0.0, below=False)]
        [0.7979, 0.3634]
    """
    density = math.exp(-0.5 * m * m) / math.sqrt(2 * math.pi)
    mass = float(ndtr(m)) if below else float(ndtr(-m))
    if mass <= TOL.round_off:
        return (m, 0.0)
    mean = -density / mass if below else density / mass
    return mean, max(1.0 + m * mean - mean * mean, 0.0)


def _across_edges(edges: list[tuple[EdgeGrid, FloatArray]]) -> FloatArray | float:
    """What the rays' grid adds to the relative estimate's covariance between different
    edges' fits (per draw): ``Σ M_i C_ij M_jᵀ`` over pairs of edges ``i ≠ j``, ``C_ij``
    their points' :func:`grid_covariance` and ``M_i`` how each edge's points move the
    relative estimate (``edges``: draws, unknowns, samples; negated for the manipulated
    object's).  Each fit's own points' share is in its covariance already.  Until
    2026-12-25 the fits of different edges were taken as independent, where the scan's
    one grid gives, for instance, a screwdriver slot's two walls offsets correlated by
    −0.26 at one azimuth and +0.33 at another (cause 44 in docs/calibration.md)."""
    if len(edges) < 2:
        return 0.0
    covariance = grid_covariance([grid for grid, _ in edges])
    sizes = [len(grid.rays) for grid, _ in edges]
    start = np.cumsum([0, *sizes])
    for i in range(len(edges)):
        covariance[start[i] : start[i + 1], start[i] : start[i + 1]] = 0.0
    moves = np.concatenate([m for _, m in edges], axis=2)
    return np.asarray(moves @ covariance @ moves.transpose(0, 2, 1))


def estimate_errors(
    prior: FloatArray, fits: list[Fitted], scales: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The error of one object's estimate, from its ``prior`` and its ``fits`` weighed by
    what they claim, each claim scaled by a draw of ``scales`` (rows: draws; columns: the
    fits, :func:`claim_scales`): per draw, its covariance ``(I − K R) P₀ (I − K R)ᵀ +
    K C Kᵀ``, its mean ``K β``, how it moves with each sample's value ``K G``
    (unknowns × the fits' samples, :attr:`Fitted.sensitivity` as ``G``), and
    ``(I − K R) P₀``, minus the covariance of the error with the object's displacement
    (stacked on a leading axis)."""
    rows = np.concatenate([f.rows for f in fits])
    covariance = block_diag(*[f.covariance for f in fits])
    claimed = _claimed(fits, scales)
    innovation = rows @ prior @ rows.T + claimed
    towards = np.broadcast_to(rows @ prior, (len(claimed), len(rows), len(prior)))
    gain = np.linalg.solve(innovation, towards).transpose(0, 2, 1)
    keep = np.eye(len(prior)) - gain @ rows
    errors = keep @ prior @ keep.transpose(0, 2, 1) + gain @ covariance @ gain.transpose(0, 2, 1)
    samples = block_diag(*[f.sensitivity for f in fits])
    return errors, gain @ np.concatenate([f.bias for f in fits]), gain @ samples, keep @ prior


def _claimed(fits: list[Fitted], scales: FloatArray) -> FloatArray:
    """Per draw of the fits' scales (rows of ``scales``; columns: the fits), the covariance
    they claim together: block-diagonal, each fit's :meth:`Fitted.claims`."""
    sizes = [len(f.rows) for f in fits]
    out = np.zeros((len(scales), sum(sizes), sum(sizes)))
    start = 0
    for j, (f, size) in enumerate(zip(fits, sizes, strict=True)):
        out[:, start : start + size, start : start + size] = f.claims(scales[:, j])
        start += size
    return out


def claim_scales(dofs: list[float]) -> FloatArray:
    """Draws of each fit's claimed scale ``s² / E[s²] ~ χ²_ν / ν`` (rows: draws; columns:
    the fits, of ``ν = dofs``), stratified: each column takes every one of
    :data:`CLAIM_DRAWS` equal-probability strata once, at its median, in an order fixed by
    the column's index, so a prediction repeats exactly.  A fit without residuals
    (``ν = 0``) claims nothing whatever its scale: its column is ones; so is every column
    when no fit has residuals to scatter (one draw then).

    Example:
        >>> u = claim_scales([2.0, 0.0])
        >>> u.shape, round(float(u[:, 0].mean()), 2), float(u[:, 1].max())
        ((256, 2), 1.0, 1.0)
    """
    nu = np.asarray(dofs, dtype=np.float64)
    if not (nu > 0).any():
        return np.ones((1, len(nu)))
    out = np.ones((CLAIM_DRAWS, len(nu)))
    for j in np.flatnonzero(nu > 0):
        out[:, j] = _claim_column(float(nu[j]), int(j) % len(_STRATA_ORDER))
    return out


@functools.lru_cache(maxsize=4096)
def _claim_column(nu: float, order: int) -> FloatArray:
    """One column of :func:`claim_scales` (read-only: it is shared)."""
    strata = (_STRATA_ORDER[order] + 0.5) / CLAIM_DRAWS
    column: FloatArray = gammaincinv(nu / 2, strata) * 2 / nu
    column.flags.writeable = False
    return column


def _enough(f: PlannedFeature, c: Candidate, ctx: Context) -> float:
    """:func:`~apo_kb.planning.coverage.enough_points` with the errors of ``f``'s object,
    and, for samples on a face's patch, the median-level rule as their points meet it: the
    rule's limit against the deviation of a point's error along the face's normal, on
    average over the samples."""
    manipulated = f.slot == ctx.manipulated
    errors = object_errors(manipulated, ctx.uncertainty, ctx.rotation, ctx.lever_mm)
    passing = c.passing[f.id]
    rule = None
    if passing.patch_mm > 0.0 and len(passing.points) and math.isfinite(ctx.face_outlier_mm):
        sigma = math.sqrt(float(point_variances(passing, c.pose, ctx.sensor).mean()))
        rule = LevelRule(ctx.face_outlier_mm, sigma)
    return enough_points(f, passing, c.pose, errors, rule)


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
        else success_probability(
            np.array([[math.radians(p.sigma_rotation_deg) ** 2]]),
            0,
            ctx.clearance_mm,
            ctx.lever_mm,
            mean[k:],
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


def state_basis(q: FloatArray) -> FloatArray:
    """The directions of translation an object's estimate solves for (rows, orthonormal):
    the observed directions ``q`` first, then the rest of space.

    Only the observed DOFs decide the insertion, but an object displaced in the others
    moves its features as much: a fixed gear displaced sideways moves its tooth's flank,
    which an estimate of its rotation alone takes for a turn.  So each object's estimate
    solves for every direction (the unobserved ones with their prior errors, as nuisance
    unknowns) and reports the observed ones (:func:`observed_indices`); before, the
    unobserved displacement was left out of the estimate and of the prediction, and a
    generated gear's predicted success was optimistic by 0.3 (docs/calibration.md, cause
    20).

    Example:
        >>> state_basis(np.array([[0.0, 1.0, 0.0]])).round(6).tolist()[0]
        [0.0, 1.0, 0.0]
        >>> b = state_basis(np.zeros((0, 3)))
        >>> bool(np.allclose(b @ b.T, np.eye(3)))
        True
    """
    rest = complement_basis(3 - len(q), q) if len(q) else np.eye(3)
    return np.asarray(np.vstack([q, rest]), dtype=np.float64)


def observed_indices(k: int, rotation: bool) -> list[int]:
    """Where the observed DOFs sit in an estimate over :func:`state_basis` (three
    translations, the ``k`` observed first, then the rotation when it is an unknown).

    Example:
        >>> observed_indices(1, True), observed_indices(2, False)
        ([0, 3], [0, 1])
    """
    return [*range(k), *([3] if rotation else [])]
