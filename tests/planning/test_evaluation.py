"""The prediction's model of the measurement: the fits as the measurement makes them, edge
points taken where the next ray's point counts as the face's, and shadows that cover an
edge (``planning/evaluation.py``, ``planning/candidates.py``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import apo_kb
from apo_kb.planning.evaluation import fitted, success_probability, uncovered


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


def test_uncovered_counts_the_most_exposed_point() -> None:
    covered = np.array([[math.inf, math.inf, 0.3], [math.inf, 0.2, 0.3], [0.5, 0.4, 0.3]])
    tail = 0.5 * math.erfc((0.2 + 0.1) / (math.sqrt(2) * 0.3))
    assert uncovered(covered, 0.1) == pytest.approx(1 - tail)
    assert uncovered(np.zeros((0, 3)), 0.1) == 1.0


def test_a_holes_far_rim_is_misread_and_its_near_rim_is_not() -> None:
    """The bundled peg over its hole: beyond the rim's far side (seen from the sensor) the
    next ray meets the hole's far wall just below the rim, which can count as the plate's
    top, so the rim's point moves one ray step into the hole; beyond its near side the
    next ray goes down into the hole, far below the plate.  (The simulated far side's edge
    points lay 0.031 and 0.037 mm inside the rim on average, the near side's 0.005 mm
    outside to 0.006 mm inside: 150 trials of the chosen pose, docs/calibration.md.)"""
    kb = apo_kb.load_catalog()
    strategy = apo_kb.plan(kb, "peg_in_hole_r5")
    chosen = strategy.chosen
    assert chosen is not None
    (rim,) = [f for f in strategy.features if f.kind == "circular_edge"]
    points = chosen.passing[rim.id].points
    chance, shift = chosen.misread[rim.id].T
    view = chosen.pose.view[:2] / np.linalg.norm(chosen.pose.view[:2])
    radial = (points[:, :2] - rim.centre[:2]) / rim.size
    far = radial @ view > 0
    assert far.any() and (~far).any()
    assert (chance[far] > 0.05).all() and (shift[far] < 0).all()  # inwards
    assert (chance[~far] < 0.05).all()
