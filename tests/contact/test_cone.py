"""The translational triplet and its subspaces."""

from __future__ import annotations

import numpy as np
import pytest

from apo_kb.contact import REGIONS, DegenerateGeometryError, analyse_translation
from apo_kb.contact.lp_reference import lp_triplet

X, Y, Z = [1, 0, 0], [0, 1, 0], [0, 0, 1]
NX, NY, NZ = [-1, 0, 0], [0, -1, 0], [0, 0, -1]

# One configuration per triplet, with the subspaces read off the geometry.
# (normals, maintaining span, detaching span, constraining span)
STATES = [
    ([], [X, Y, Z], [], []),
    ([Z], [X, Y], [Z], []),
    ([Z, NZ], [X, Y], [], [Z]),
    ([Z, X], [Y], [X, Z], []),
    ([X, NX, Z], [Y], [Z], [X]),
    ([X, NX, Y, NY], [Z], [], [X, Y]),
    ([X, Y, Z], [], [X, Y, Z], []),
    ([X, NX, Y, Z], [], [Y, Z], [X]),
    ([X, NX, Y, NY, Z], [], [Z], [X, Y]),
    ([X, NX, Y, NY, Z, NZ], [], [], [X, Y, Z]),
]


def _projector(rows: object) -> np.ndarray:
    a = np.array(rows, dtype=float).reshape(-1, 3)
    if len(a) == 0:
        return np.zeros((3, 3))
    q, _ = np.linalg.qr(a.T)
    return q @ q.T


@pytest.mark.parametrize(("normals", "m", "d", "k"), STATES)
def test_each_state(normals: list, m: list, d: list, k: list) -> None:
    result = analyse_translation(np.array(normals, dtype=float).reshape(-1, 3))
    assert result.triplet == (len(m), len(d), len(k))
    assert result.exact
    for basis, expected in (
        (result.maintaining, m),
        (result.detaching, d),
        (result.constraining, k),
    ):
        assert np.allclose(basis @ basis.T, np.eye(len(expected)))
        assert np.allclose(_projector(basis), _projector(expected))


def test_ten_triplets_ten_regions() -> None:
    assert len(REGIONS) == 10
    assert len(set(REGIONS.values())) == 10
    assert all(sum(t) == 3 for t in REGIONS)
    assert {
        analyse_translation(np.array(n, float).reshape(-1, 3)).triplet for n, *_ in STATES
    } == set(REGIONS)


def test_decimal_normals_are_exact() -> None:
    """[0.6, 0.8, 0] and [-3, -4, 0] are opposite: exactly a slot."""
    result = analyse_translation([[0.6, 0.8, 0.0], [-3, -4, 0]])
    assert result.exact
    assert result.triplet == (2, 0, 1)
    assert np.allclose(result.constraining, [[0.6, 0.8, 0.0]])


def test_float_normals_use_the_tolerance() -> None:
    s = np.sqrt(0.5)
    result = analyse_translation([[s, s, 0.0], [-s, -s, 0.0]])
    assert not result.exact
    assert result.triplet == (2, 0, 1)


def test_nearly_opposite_is_not_opposite() -> None:
    """A tilt far above the tolerance is a real tilt: a lune, not a great circle."""
    result = analyse_translation([[0, 0, 1], [1e-6, 0, -1]])
    assert result.triplet == (1, 2, 0)


def test_oblique_positive_span_is_fully_constrained() -> None:
    """Four normals spanning R^3 positively (a tetrahedron's) leave no translation."""
    result = analyse_translation([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]])
    assert result.triplet == (0, 0, 3)


def test_implicit_equalities_are_reported_per_contact() -> None:
    result = analyse_translation([X, NX, Z])
    assert result.implicit.tolist() == [True, True, False]


@pytest.mark.parametrize(
    "normals", [[[0, 0, 0]], [[np.nan, 0, 1]], [[np.inf, 0, 0]], [[0, 0]], [[1e-12, 0, 0]]]
)
def test_degenerate_normals_are_rejected(normals: list) -> None:
    with pytest.raises(DegenerateGeometryError):
        analyse_translation(normals)


def test_agrees_with_the_lp_formulation_on_small_integer_normals() -> None:
    rng = np.random.default_rng(7)
    for _ in range(150):
        n = rng.integers(-1, 2, size=(int(rng.integers(1, 9)), 3))
        n = n[np.abs(n).sum(axis=1) > 0]
        if len(n):
            assert analyse_translation(n).triplet == lp_triplet(n), n.tolist()
