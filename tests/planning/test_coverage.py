"""The probability that a feature's fit gets its points (primitives: counts and each
kind's ``enough``)."""

from __future__ import annotations

import numpy as np
import pytest

from apo_kb.primitives import kind_of
from apo_kb.primitives.counts import at_least
from apo_kb.sensor_geometry.features import PlannedFeature
from apo_kb.sensor_geometry.samples import Samples


def _edge(size: float) -> PlannedFeature:
    return PlannedFeature(
        "e1", "gear", "straight_edge", "straight_edge",
        np.array([[0.0, 1.0, 0.0]]), True, np.zeros(3), size,
        np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), 3,
    )  # fmt: skip


def _enough(f: PlannedFeature, passing: Samples, shift_sigma: float) -> float:
    """``f``'s kind's ``enough`` where neither the pose nor the points' error decides."""
    kind = kind_of(f)
    if f.kind == "straight_edge":
        return kind.enough_shifted(f, passing, shift_sigma)  # type: ignore[attr-defined]
    return kind.enough(f, passing, None, (0.0, 0.0, 0.0))  # type: ignore[arg-type]


def _crossings(t: list[float], origins: list[list[float]] | None = None) -> Samples:
    points = np.array([[x, 0.0, 0.0] for x in t])
    n = len(points)
    rows = np.tile([0.0, 1.0, 0.0], (n, 1))
    start = np.array(origins) if origins is not None else np.zeros((n, 3))
    return Samples(points, rows, rows, start, np.ones(n), np.arange(n))


def test_at_least_against_enumeration() -> None:
    rng = np.random.default_rng(4)
    for _ in range(50):
        expected = rng.uniform(0.0, 3.0, size=rng.integers(1, 5))
        needed = int(rng.integers(1, 8))
        draws = np.floor(expected) + (rng.random((20_000, len(expected))) < expected % 1)
        observed = float((draws.sum(axis=1) >= needed).mean())
        assert at_least(expected, needed) == pytest.approx(observed, abs=0.015)


def test_an_edge_with_just_enough_crossings_can_lose_one() -> None:
    edge, crossings = _edge(0.76), _crossings([-0.28, 0.0, 0.28])
    assert _enough(edge, crossings, 0.0) == 1.0
    values = [_enough(edge, crossings, s) for s in (0.02, 0.05, 0.1, 0.2, 0.4)]
    assert values == sorted(values, reverse=True)  # more shift, less chance
    assert 0.0 < values[2] < 1.0
    # the Gaussian integral against sampled shifts: a crossing counts while on the edge
    shifts = np.random.default_rng(1).normal(0.0, 0.1, 50_000)
    on = np.abs(np.array([-0.28, 0.0, 0.28])[None, :] - shifts[:, None]) <= 0.38
    assert values[2] == pytest.approx(float((on.sum(axis=1) >= 3).mean()), abs=0.01)
    # a long edge keeps its crossings whatever the shift
    assert _enough(_edge(20.0), crossings, 0.1) == 1.0
    assert _enough(edge, _crossings([0.0, 0.1]), 0.0) == 0.0


def test_a_face_counts_rays_not_samples() -> None:
    face = PlannedFeature(
        "f2", "shaft", "planar_face", "planar_face", np.array([[0.0, 0.0, 1.0]]), False,
        np.zeros(3), 2.0, None, np.array([0.0, 0.0, 1.0]), 3,
    )  # fmt: skip
    # one laser line, five samples standing for 1.2 rays in all
    line = Samples(
        np.zeros((5, 3)), np.tile([0.0, 0.0, 1.0], (5, 1)), np.tile([0.0, 0.0, 1.0], (5, 1)),
        np.zeros((5, 3)), np.full(5, 0.24), np.zeros(5, dtype=np.intp),
    )  # fmt: skip
    assert _enough(face, line, 0.0) == 0.0
    # two lines of 1.5 rays: three points when both get their second ray
    two = Samples(
        np.zeros((10, 3)), np.tile([0.0, 0.0, 1.0], (10, 1)), np.tile([0.0, 0.0, 1.0], (10, 1)),
        np.repeat([[0.0, 0.0, 0.0], [0.0, 0.0, 2.0]], 5, axis=0), np.full(10, 0.3),
        np.repeat([0, 1], 5),
    )  # fmt: skip
    assert _enough(face, two, 0.0) == pytest.approx(0.75)
