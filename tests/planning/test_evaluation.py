"""The prediction's model of the measurement: the fits as the measurement makes them, edge
points taken where the next ray's point counts as the face's, and shadows that cover an
edge (``planning/evaluation.py``, ``planning/candidates.py``)."""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from scipy.linalg import block_diag

import apo_kb
from apo_kb.planning.evaluation import (
    EVALUATORS,
    EdgeGrid,
    Prediction,
    claim_scales,
    estimate_errors,
    fitted,
    fuse,
    grid_covariance,
    ray_grid_covariance,
    success_probability,
)
from apo_kb.planning.evaluation import _following as following
from apo_kb.primitives import kind_of
from tests.conftest import with_laser_limit


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fitted_is_what_an_unweighted_least_squares_fit_gives(seed: int) -> None:
    """Against sampling: points with unequal errors (and means), fitted as the measurement
    fits them (each point alike, some standing for several), give the covariance, the mean
    and, on average, the claimed covariance that :func:`fitted` says."""
    rng = np.random.default_rng(seed)
    n, dim = 9, 3
    rows = rng.normal(size=(n, 2)) @ rng.normal(size=(2, dim))  # rank 2 of 3 unknowns
    weights = rng.integers(1, 4, size=n).astype(float)
    variances = rng.uniform(0.001, 0.05, size=n) / weights
    means = rng.normal(0, 0.02, size=n)
    fit = fitted(rows, variances, means, weights)
    assert fit.rows.shape == (2, dim)
    # every measured point: a sample stands for ``weights`` of them, each with the
    # sample's variance times its weight (the sample's is their mean's)
    repeat = weights.astype(int)
    point_rows = np.repeat(rows @ fit.rows.T, repeat, axis=0)
    point_sd = np.repeat(np.sqrt(variances * weights), repeat)
    point_mean = np.repeat(means, repeat)
    draws = 40_000
    errors = point_mean + rng.normal(size=(draws, len(point_sd))) * point_sd
    solution, *_ = np.linalg.lstsq(point_rows, errors.T, rcond=None)
    estimates = solution.T
    assert estimates.mean(axis=0) == pytest.approx(fit.bias, abs=0.004)
    scale = float(np.abs(fit.covariance).max())
    assert np.cov(estimates.T) == pytest.approx(fit.covariance, abs=0.04 * scale)
    residual = errors - (point_rows @ solution).T
    sigma2 = (residual**2).sum(axis=1) / (len(point_sd) - 2)
    claimed = sigma2.mean() * np.linalg.inv(point_rows.T @ point_rows)
    assert claimed == pytest.approx(fit.claimed, abs=0.04 * float(np.abs(fit.claimed).max()))
    # reporting one of the two parameters (the other fitted, not reported: a plane's tilt)
    one = fitted(rows, variances, means, weights, fit.rows[:1])
    assert one.covariance == pytest.approx(fit.covariance[:1, :1])
    assert one.bias == pytest.approx(fit.bias[:1])
    assert one.claimed == pytest.approx(fit.claimed[:1, :1])


@pytest.mark.parametrize("n", [3, 4, 6])
def test_a_planes_claim_counts_its_tilts(n: int) -> None:
    """A plane's fit estimates its offset and two tilts from its points, and reports the
    offset at their centroid: its claim has ``n - 3`` degrees of freedom (none for three
    points, so it claims nothing beyond round-off), which :func:`fitted` says when told
    the fit's parameters."""
    rng = np.random.default_rng(n)
    xy = rng.normal(size=(n, 2))
    xy -= xy.mean(axis=0)
    variances = np.full(n, 0.01)
    fit = fitted(np.ones((n, 1)), variances, np.zeros(n), np.ones(n), np.ones((1, 1)), 3)
    design = np.column_stack([np.ones(n), xy])
    errors = rng.normal(size=(40_000, n)) * 0.1
    solution, *_ = np.linalg.lstsq(design, errors.T, rcond=None)
    residual = ((errors - (design @ solution).T) ** 2).sum(axis=1)
    claimed = residual.mean() / max(n - 3, 1) * np.linalg.inv(design.T @ design)[0, 0]
    assert float(fit.claimed[0, 0]) == pytest.approx(claimed, rel=0.03, abs=1e-9)


def test_a_biased_error_is_less_likely_inside_the_clearance() -> None:
    covariance = np.array([[0.01**2]])
    centred = success_probability(covariance, 1, 0.02, None)
    assert centred == pytest.approx(math.erf(2 / math.sqrt(2)))
    shifted = success_probability(covariance, 1, 0.02, None, np.array([0.01]))
    expected = 0.5 * (math.erf(1 / math.sqrt(2)) + math.erf(3 / math.sqrt(2)))
    assert shifted == pytest.approx(expected)
    assert success_probability(covariance, 1, 0.02, None, np.array([-0.01])) == shifted


@pytest.mark.parametrize("manipulated", [False, True])
def test_a_shadow_s_lag_is_integrated_with_the_error_it_comes_with(manipulated: bool) -> None:
    """:func:`~apo_kb.planning.shadows.shadowed` against sampling the model it integrates: three
    samples measure the displacement ``u`` (deviation 0.3 mm) of the edge's object and their
    mean updates a prior of that deviation with gain ``K``; the third is covered by a shadow
    beyond ``d = 0.2 mm`` towards its face and then lags the edge by ``u − d``.  The
    object's estimate errs by ``−(1 − K) u + K (ν − lag / 3)``: the prior's share of ``u``
    and the lag's come together, on the side where the face is (either, half the time each).
    On the manipulated object the relative error is minus that, its samples move the
    relative estimate the other way and follow the relative displacement negated: the same
    probability."""
    from apo_kb.planning.shadows import Exposed, Relative, shadowed

    sigma, d, clearance, gain, noise = 0.3, 0.2, 0.06, 0.9, 0.02
    prior = sigma**2
    variance = (1 - gain) ** 2 * prior + gain**2 * noise**2
    relative = Relative(
        np.array([[[variance]]]),
        np.zeros((1, 1)),
        np.array([[[(1 - gain) * prior]]]),
        np.array([[prior]]),
    )
    covered = np.array([[math.inf, math.inf, sigma]] * 2 + [[d, math.inf, sigma]])
    sign = -1.0 if manipulated else 1.0
    moves = np.full((1, 1, 3), sign * gain / 3)
    rows = np.full((3, 1), sign)
    inside = math.erf(clearance / math.sqrt(2 * variance))
    predicted = shadowed(
        relative, [Exposed(covered, moves, rows, None)], 1, clearance, None, inside
    )
    rng = np.random.default_rng(0)
    n = 400_000
    u, nu = rng.normal(0, sigma, n), rng.normal(0, noise, n)
    face = rng.choice([-1.0, 1.0], n)
    lag = np.maximum(face * u - d, 0.0)
    error = -(1 - gain) * u + gain * (nu - face * lag / 3)
    sampled = float((np.abs(error) <= clearance).mean())
    assert predicted < inside - 0.02  # the shadow costs something here
    assert predicted == pytest.approx(sampled, abs=0.004)  # 3.5 standard errors


@pytest.mark.parametrize("limit_deg", [60.0, 85.0])
def test_a_holes_far_rim_is_misread_where_its_wall_gives_a_point(limit_deg: float) -> None:
    """The bundled peg over its hole: beyond the rim's far side (seen from the sensor) the
    next ray meets the hole's far wall just below the rim, which can count as the plate's
    top, so the rim's point moves one ray step into the hole; beyond its near side the
    next ray goes down into the hole, far below the plate.  (The simulated far side's edge
    points lay 0.031 and 0.037 mm inside the rim on average, the near side's 0.005 mm
    outside to 0.006 mm inside: 150 trials of the chosen pose, docs/calibration.md.)
    The chosen pose's far samples lie 79° round the rim from the view, where the ray
    meets the wall at 82° from its normal: a laser that gives points that steep (85°)
    misreads them; the bundled laser (60°) gives no point there, so it does not (cause
    31, docs/calibration.md)."""
    kb = with_laser_limit(apo_kb.load_catalog(), limit_deg)
    strategy = apo_kb.plan(kb, "peg_in_hole_r5")
    chosen = strategy.chosen
    assert chosen is not None
    (rim,) = [f for f in strategy.features if f.kind == "circular_edge"]
    points = chosen.passing[rim.id].points
    chance, shift = chosen.misread[rim.id][:, :2].T
    view = chosen.pose.view / np.linalg.norm(chosen.pose.view)
    radial = (points[:, :2] - rim.centre[:2]) / rim.size
    far = radial @ view[:2] > 0
    assert far.any() and (~far).any()
    # the ray beyond a far sample meets the wall, whose normal points inwards
    met = np.degrees(np.arccos(np.abs(radial @ view[:2])))
    seen = far & (met <= limit_deg)
    assert (chance[seen] > 0.05).all() and (shift[seen] < 0).all()  # inwards
    assert (chance[~seen] < 0.05).all()
    assert seen.any() == (limit_deg > 82.0)


def test_the_ray_grids_covariance_is_the_edge_points_as_the_measurement_takes_them() -> None:
    """Against sampling the measurement's rule: the edge of each line falls at ``a_i + φ``
    rays along its fan (``φ`` uniform, shared by the lines; ``a_i`` moved by the object's
    displacement, correlated between the points), the point is half a step beyond the
    face's last ray, one step further when the first ray beyond falls within the fraction
    ``q_i`` of a step past the edge (a misread), and off by what a mixed pixel's point
    adds when it falls within a quarter step (cause 31's profile).  The errors' covariance
    and mean are what :func:`ray_grid_covariance` and the profile's mean say: here an edge
    whose first two points fall at the same place in their fans (one error for both), one
    half a step off, one moved by the displacement, one misread, and one with a mixed
    pixel, which adds variance where the misread does not."""
    rng = np.random.default_rng(4)
    a = np.array([0.0, 1.0, 2.5, 3.2, 4.1, 5.3])  # rays along each line's fan
    h = np.array([0.3, 0.3, 0.32, 0.28, 0.3, 0.31])  # the step along the measured direction
    q = np.array([0.0, 0.0, 0.0, 0.0, 0.375, 0.0])
    mixed = np.array([0.0, 0.0, 0.0, 0.0, 0.0, -0.12])  # mm, where u < 1/4
    jitter = np.zeros((6, 1))
    jitter[3, 0] = 0.25  # steps per deviation of the object's displacement
    spacing, standoff = 0.003, 100.0
    rays = np.column_stack([np.zeros(6), a * spacing * standoff, np.full(6, -standoff)])
    u = (np.arange(8) + 0.5) / 8
    profile = h[:, None] * (u[None, :] < q[:, None]) + mixed[:, None] * (u[None, :] < 0.25)
    slit, view = np.array([0.0, 1, 0]), np.array([0.0, 0, -1])
    predicted = ray_grid_covariance(rays, h, slit, view, spacing, profile, jitter @ jitter.T)
    draws = 400_000
    phase = rng.uniform(0, 1, (draws, 1))
    position = a + phase + rng.normal(size=(draws, 1)) @ jitter.T
    g = np.mod(position, 1.0)  # the face's last ray is floor(position), the next one on
    beyond = 1 - g  # how far past the edge the next ray falls
    errors = h * (beyond - 0.5 + (beyond < q)) + mixed * (beyond < 0.25)
    assert errors.mean(axis=0) == pytest.approx(profile.mean(axis=1), abs=0.002)
    assert np.cov(errors.T) == pytest.approx(predicted, abs=0.0004)
    assert predicted[0, 1] == pytest.approx(0.09 / 12)  # one error for both
    assert predicted[0, 2] < 0  # half a step off: opposite errors
    assert predicted[4, 4] == pytest.approx(0.09 / 12, rel=0.02)  # the misread: none added
    assert predicted[5, 5] > 1.5 * 0.31**2 / 12  # the mixed pixel: added


def test_edges_of_one_scan_share_its_grid_as_one_edges_points_do() -> None:
    """:func:`grid_covariance` over two edges is :func:`ray_grid_covariance` over all their
    points: two points at the same place in their fans, one on each edge, have one error
    (the step's ``h² / 12``) while their objects stand still; points of objects that move
    independently by several steps err independently; and each edge's own block is what
    it gets alone."""
    pose: Any = SimpleNamespace(  # what grid_covariance reads of a pose
        ray_spacing_mm=0.3,
        standoff_mm=100.0,
        slit=np.array([0.0, 1, 0]),
        view=np.array([0.0, 0, -1]),
    )
    spacing = 0.003

    def edge(slot: str, at: list[float], spread: float) -> EdgeGrid:
        a = np.array(at)
        rays = np.column_stack([np.zeros(len(a)), a * spacing * 100.0, np.full(len(a), -100.0)])
        moves = np.tile([0.0, 1 / 0.3, 0.0, 0.0], (len(a), 1))  # steps per mm along y
        spreads = np.array([0.0, spread**2, 0.0, 0.0])
        return EdgeGrid(
            pose, slot, rays, np.full(len(a), 0.3), np.zeros((len(a), 8)), moves, spreads
        )

    still = grid_covariance([edge("hole", [0.0, 1.5], 0.0), edge("hole", [3.0], 0.0)])
    assert still[0, 2] == pytest.approx(0.09 / 12)  # the same place in the fan: one error
    assert still[1, 2] < 0  # half a step apart
    alone = grid_covariance([edge("hole", [0.0, 1.5], 0.0)])
    assert np.allclose(still[:2, :2], alone)
    apart = grid_covariance([edge("hole", [0.0], 1.0), edge("peg", [3.0], 1.0)])
    assert abs(apart[0, 1]) < 1e-6 * apart[0, 0]  # independent moves of ~3 steps
    together = grid_covariance([edge("hole", [0.0], 1.0), edge("hole", [3.0], 1.0)])
    assert together[0, 1] == pytest.approx(0.09 / 12)  # one move for both: one error


@pytest.mark.parametrize("dof", [1.0, 2.5, 8.0])
def test_claim_scales_scatter_as_the_residuals_mean_square(dof: float) -> None:
    """A fit's claimed scale ``RSS / (n − p)`` over its expectation scatters as ``χ²_ν / ν``:
    mean one, variance ``2 / ν``; a fit without residuals keeps its claim."""
    scales = claim_scales([dof, 0.0, dof])
    assert scales[:, 0].mean() == pytest.approx(1.0, abs=0.01)
    assert scales[:, 0].var() == pytest.approx(2 / dof, rel=0.05)
    assert (scales[:, 1] == 1.0).all()
    assert not np.array_equal(scales[:, 0], scales[:, 2])  # the fits' draws are independent
    assert np.array_equal(claim_scales([dof, 0.0, dof]), scales)  # and repeat


def test_weighing_by_claims_from_few_residuals_is_what_estimate_errors_says() -> None:
    """Against sampling the estimate as the simulated execution makes it: two fits of one
    object's two unknowns, each claiming its covariance scaled by ``χ²_ν / ν`` (2 and 3
    residual degrees of freedom), fused with the prior by those claims.  The error's
    covariance is the mean over :func:`claim_scales` of :func:`estimate_errors`, larger
    than if every fit claimed its expectation, and the chance that it stays within a
    clearance is the mean of the draws' chances."""
    rng = np.random.default_rng(9)
    prior = np.diag([0.1**2, 0.08**2])
    first = fitted(
        np.array([[1.0, 0.0], [1.0, 0.3], [1.0, -0.4], [1.0, 0.2]]),
        np.full(4, 0.003),
        np.zeros(4),
        np.ones(4),
    )
    second = fitted(
        np.array([[0.0, 1.0], [0.5, 1.0], [-0.2, 1.0], [0.3, 1.0], [0.1, 1.0]]),
        np.full(5, 0.002),
        np.full(5, 0.01),
        np.ones(5),
    )
    fits = [first, second]
    scales = claim_scales([f.dof for f in fits])
    errors, means, _, _ = estimate_errors(prior, fits, scales)
    expected, _, _, _ = estimate_errors(prior, fits, np.ones((1, 2)))
    draws = 20_000
    truth = rng.multivariate_normal(np.zeros(2), prior, draws)
    noisy = [truth @ f.rows.T + rng.multivariate_normal(f.bias, f.covariance, draws) for f in fits]
    scale = [rng.chisquare(f.dof, draws) / f.dof for f in fits]
    rows = np.concatenate([f.rows for f in fits])
    estimates = np.zeros((draws, 2))
    for i in range(draws):  # the simulated execution's update, one trial at a time
        claims = block_diag(*[f.claimed * u[i] for f, u in zip(fits, scale, strict=True)])
        gain, _ = fuse(prior, rows, claims)
        estimates[i] = gain @ np.concatenate([v[i] for v in noisy])
    error = estimates - truth
    mixture = errors.mean(axis=0) + np.cov(means.T, bias=True)
    assert np.cov(error.T) == pytest.approx(mixture, rel=0.06)
    assert error.mean(axis=0) == pytest.approx(means.mean(axis=0), abs=0.001)
    assert np.trace(mixture) > 1.1 * np.trace(expected[0])
    clearance = 0.05
    observed = float((np.abs(error) <= clearance).all(axis=1).mean())
    chances = [
        success_probability(e, 2, clearance, None, m) for e, m in zip(errors, means, strict=True)
    ]
    assert observed == pytest.approx(float(np.mean(chances)), abs=0.01)


def test_a_plane_near_the_rims_tangent_meets_it_as_the_displaced_geometry_says() -> None:
    """The bundled peg's hole: each laser plane's chance of still crossing the rim when
    the hole is displaced (:meth:`CircularEdge.presence`) against sampling the hole's
    displacement and intersecting the plane with the displaced circle directly (it meets
    the circle where its distance from the centre, in the circle's plane, is at most the
    radius).  One plane, 0.05 mm inside the tangent, is lost about one time in four (the
    simulated execution lost its two points in 30 % of 300 trials); the rest never."""
    kb = apo_kb.load_catalog()
    strategy = apo_kb.plan(kb, "peg_in_hole_r5")
    chosen = strategy.chosen
    assert chosen is not None
    (rim,) = [f for f in strategy.features if f.kind == "circular_edge"]
    samples = chosen.passing[rim.id]
    sigma = kb.instances["peg_in_hole_r5"].value.uncertainty.object_position_sigma_mm
    presence = kind_of(rim).presence(rim, samples, (sigma, 0.0, 0.0))
    rng = np.random.default_rng(2)
    shift = np.column_stack([rng.normal(0, sigma, (20_000, 2)), np.zeros(20_000)])
    lines, first = np.unique(samples.origins, axis=0, return_index=True)
    for origin, i in zip(lines, first, strict=True):
        pair = np.flatnonzero((samples.origins == origin).all(axis=1))
        if len(pair) != 2:
            continue
        normal = np.cross(samples.points[pair[0]] - origin, samples.points[pair[1]] - origin)
        normal /= np.linalg.norm(normal)
        in_plane = math.hypot(normal[0], normal[1])  # the rim is horizontal
        distance = np.abs((rim.centre + shift - origin) @ normal) / in_plane
        assert presence[i] == pytest.approx(float((distance <= rim.size).mean()), abs=0.01)
    assert presence.min() == pytest.approx(0.73, abs=0.03)
    assert (presence[presence < 0.99] == presence.min()).sum() == 2  # one plane's two points


def test_the_joint_evaluator_is_the_independent_form_for_uncorrelated_errors() -> None:
    """``joint-probability`` integrates the translational Gaussian by sampling and takes
    the rotation's factor as the independent form does: with uncorrelated errors the two
    agree within the sampling's error."""
    covariance = np.diag([0.03**2, 0.05**2])
    bias = np.array([0.01, -0.02, 0.001])
    p = Prediction([0.03, 0.05], math.degrees(0.004), covariance, 0.0, 0.9, 0.95, bias)
    ctx = SimpleNamespace(clearance_mm=0.06, lever_mm=10.0)
    full = np.diag([0.03**2, 0.05**2, 0.004**2])
    independent = success_probability(full, 2, 0.06, 10.0, bias) * 0.9 * 0.95
    joint = EVALUATORS["joint-probability"](None, ctx, p)  # type: ignore[arg-type]
    assert joint == pytest.approx(independent, abs=0.01)


def test_an_error_that_follows_the_displacement_changes_the_estimates_error_as_its_sum() -> None:
    """Cause 52's term (``evaluation._following``): an estimate whose error is
    ``-(1 - g) D`` (the prior's share of the displacement ``D``) gains ``g s D`` from a
    point that errs by ``s`` per unit of ``D``; its variance is then that of the sum,
    ``((1 - g) - g s)² σ²``, and its covariance with ``D`` that sum's."""
    sigma2, g = 0.09**2, 0.6
    for s in (-0.8, 0.0, 0.5, 1.7):
        total = np.array([[[(1 - g) ** 2 * sigma2]]])
        follows = np.array([[[(1 - g) * sigma2]]])  # minus Cov(E, D)
        moved = np.array([[[g * s]]])
        new_total, new_follows = following(total, follows, moved, np.array([[sigma2]]))
        assert new_total[0, 0, 0] == pytest.approx(((1 - g) - g * s) ** 2 * sigma2)
        assert new_follows[0, 0, 0] == pytest.approx(((1 - g) - g * s) * sigma2)
