"""The median-level rule's chance of leaving a face's fit its points
(:mod:`apo_kb.primitives.level_rule`), against draws of the rule itself."""

from __future__ import annotations

import math

import numpy as np
import pytest

from apo_kb.models.sensor import Noise
from apo_kb.primitives.level_rule import OUTLIER_SIGMAS, LevelRule, face_outlier_mm, kept_enough

DRAWS = 200_000


@pytest.mark.parametrize(
    ("count", "needed", "ratio"),
    [
        (2, 2, 1.2),
        (3, 3, 3.0),
        (4, 4, 3.0),
        (4, 3, 1.2),
        (5, 5, 2.0),
        (6, 4, 1.2),
        (7, 7, 3.46),
        (8, 6, 2.0),
        (12, 4, 0.8),
        (30, 20, 1.2),
        (31, 31, 3.0),
    ],
)
def test_the_rules_chance_is_that_of_normal_levels_about_their_median(
    count: int, needed: int, ratio: float
) -> None:
    """Odd and even counts, one point or several to spare, limits from within the noise
    to well beyond it: the integrals agree with the share of draws of ``count`` normal
    levels of which at least ``needed`` lie within ``ratio`` of their median, within four
    standard errors (the rule as ``planar_face.patch_points`` applies it)."""
    rng = np.random.default_rng([count, needed])
    levels = rng.standard_normal((DRAWS, count))
    median = np.median(levels, axis=1, keepdims=True)
    kept = (np.abs(levels - median) <= ratio).sum(axis=1)
    share = float((kept >= needed).mean())
    error = math.sqrt(max(share * (1 - share), 1e-6) / DRAWS)
    assert kept_enough(count, needed, ratio) == pytest.approx(share, abs=4 * error)


def test_the_rule_cannot_fail_a_fit_that_it_gives_no_points_to_leave_out() -> None:
    """Too few points fail whatever the rule; one point is its own median; a noiseless
    level or a fit that needs none is never failed; the chance grows with the ratio and
    with points to spare."""
    assert kept_enough(3, 4, 9.0) == 0.0
    assert kept_enough(1, 1, 0.1) == 1.0
    assert kept_enough(4, 4, math.inf) == 1.0
    assert LevelRule(0.3, 0.0).ratio == math.inf
    chances = [kept_enough(4, 4, r) for r in (1.0, 2.0, 3.0, 4.0)]
    assert chances == sorted(chances) and chances[0] < 0.5 < chances[-1] < 1.0
    assert kept_enough(5, 4, 2.0) > kept_enough(4, 4, 2.0)


def test_the_rules_limit_is_three_deviations_of_a_points_noise() -> None:
    noise = Noise(sigma_range_mm=0.05, sigma_lateral_mm=0.1)
    assert face_outlier_mm(noise) == pytest.approx(OUTLIER_SIGMAS * math.hypot(0.05, 0.1))
