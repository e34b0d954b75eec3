"""Lagging edge points that a straight edge's fit leaves out (cause 49)."""

from __future__ import annotations

import numpy as np
import pytest

from apo_kb.planning.lagging import LaggingFit
from apo_kb.sensor_geometry.features import PlannedFeature
from apo_kb.sensor_geometry.samples import with_normal


def _edge(points: int, needed: int, kind: str = "straight_edge") -> tuple[PlannedFeature, object]:
    """An edge along x through ``points`` crossings 1 mm apart, measured across it (y)."""
    f = PlannedFeature(
        "e",
        "hole",
        kind,
        kind,
        np.array([[0.0, 1.0, 0.0]]),
        False,
        np.zeros(3),
        float(points),
        np.array([1.0, 0.0, 0.0]) if kind == "straight_edge" else None,
        None if kind == "straight_edge" else np.array([0.0, 0.0, 1.0]),
        needed,
    )
    x = np.arange(points, dtype=np.float64) - (points - 1) / 2
    s = with_normal(
        np.column_stack([x, np.zeros(points), np.zeros(points)]),
        np.tile([0.0, 1.0, 0.0], (points, 1)),
        np.arange(points),
        np.zeros((points, 3)),
        np.array([0.0, 0.0, 1.0]),
    )
    return f, s


def _fit(points: int, needed: int, kind: str = "straight_edge") -> LaggingFit:
    f, s = _edge(points, needed, kind)
    return LaggingFit.of(f, s, np.full(points, 0.05**2), 0.4, 0.01)  # type: ignore[arg-type]


def test_a_lag_well_within_the_limit_leaves_every_point_in() -> None:
    found, stays = _fit(3, 3).outcomes(np.array([[0.0, 0.1, 0.1]]))  # type: ignore[misc]
    assert found[0] == pytest.approx(1.0, abs=1e-6)
    assert stays.min() == pytest.approx(1.0, abs=1e-6)


def test_two_of_three_lagging_past_the_limit_lose_an_edge_that_needs_all_three() -> None:
    """The two lagging points make the line; the third is the one left out, and the edge
    is not found."""
    found, stays = _fit(3, 3).outcomes(np.array([[0.0, 0.6, 0.6]]))  # type: ignore[misc]
    assert found[0] < 0.01
    assert stays[0, 0] < 0.01 and stays[0, 1:].min() > 0.99


def test_one_of_four_lagging_past_the_limit_is_left_out_and_the_edge_is_found() -> None:
    found, stays = _fit(4, 3).outcomes(np.array([[0.0, 0.0, 0.0, 0.6]]))  # type: ignore[misc]
    assert found[0] > 0.99
    assert stays[0, 3] < 0.01 and stays[0, :3].min() > 0.99


def test_the_chance_of_leaving_a_point_out_rises_through_the_limit() -> None:
    lags = np.array([[0.0, lag, lag] for lag in (0.3, 0.4, 0.5)])
    found, _ = _fit(3, 3).outcomes(lags)  # type: ignore[misc]
    assert found[0] > found[1] > found[2]
    # at the limit, about half the time (a little more: the line turns by up to its
    # ``max_turn`` towards the lagging pair, which leaves the third point a little nearer)
    assert 0.45 < found[1] < 0.75


def test_a_circle_is_not_failed_by_its_lagging_points() -> None:
    """A circle's fit falls back on its first circle through them all."""
    assert _fit(3, 3, "circular_edge").outcomes(np.array([[0.0, 0.6, 0.6]])) is None
