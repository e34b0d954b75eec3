"""Batched contact analysis: the same results as one configuration at a time."""

from __future__ import annotations

import doctest
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb.contact import (
    ContactAnalysis,
    ContactSet,
    DegenerateGeometryError,
    analyse,
    analyse_batch,
)
from apo_kb.contact.lp_reference import lp_triplet
from apo_kb.contact.subspace import exact_row_space
from apo_kb.tolerance import TOL

small = st.integers(-2, 2)
vector = st.tuples(small, small, small)
normal = vector.filter(lambda v: v != (0, 0, 0))
scale = st.sampled_from([1.0, 0.5, 0.1, 1.0 / 3.0])  # 1/3: not a decimal, the float path
configuration = st.tuples(st.lists(st.tuples(vector, normal), min_size=0, max_size=7), scale)


def _arrays(config: tuple[list, float]) -> tuple[np.ndarray, np.ndarray]:
    contacts, factor = config
    points = np.array([p for p, _ in contacts], dtype=float).reshape(-1, 3)
    normals = np.array([n for _, n in contacts], dtype=float).reshape(-1, 3) * factor
    return points, normals


def _same(a: ContactAnalysis, b: ContactAnalysis) -> None:
    assert a.sextuplet == b.sextuplet
    assert a.exact == b.exact
    ta, tb = a.translation, b.translation
    assert np.array_equal(ta.implicit, tb.implicit)
    assert np.array_equal(ta.working_normals, tb.working_normals)
    for name in ("maintaining", "detaching", "constraining"):
        assert np.array_equal(getattr(ta, name), getattr(tb, name)), name
    assert np.array_equal(a.rotation.signs, b.rotation.signs)


@settings(max_examples=60, deadline=None)
@given(st.lists(configuration, min_size=1, max_size=12))
def test_a_batch_gives_what_each_configuration_gives_alone(configs: list) -> None:
    """Mixed contact counts, exact and float configurations, repeated normals, in one batch."""
    arrays = [_arrays(c) for c in configs]
    axis, ref = (0.0, 0.0, 1.0), (0.5, 0.0, 0.0)
    batch = analyse_batch([p for p, _ in arrays], [n for _, n in arrays], axis, ref)
    assert len(batch) == len(configs)
    for i, (points, normals) in enumerate(arrays):
        alone = analyse(ContactSet.from_arrays(points, normals, axis, ref))
        _same(batch[i], alone)
        assert tuple(batch.sextuplets[i]) == alone.sextuplet
        assert bool(batch.exact[i]) == alone.exact
        assert tuple(batch.sextuplets[i][:3]) == lp_triplet(normals)  # independent LP check
        implicit = [_lp_implicit(normals, n) for n in normals]
        assert batch[i].translation.implicit.tolist() == implicit


def _lp_implicit(normals: np.ndarray, n: np.ndarray) -> bool:
    """Whether ``n · v = 0`` on the whole cone ``{v : normals v >= 0}`` (an LP, HiGHS)."""
    from scipy.optimize import linprog

    result = linprog(-n, A_ub=-normals, b_ub=np.zeros(len(normals)), bounds=[(-1, 1)] * 3)
    return bool(-result.fun <= TOL.lp_feasibility)


def test_repeated_normals_are_one_constraint() -> None:
    """A face's four contacts share a normal: the cone, its rays and subspaces are those of one."""
    square = np.array([[1, 1, 0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0]], dtype=float)
    points = np.concatenate([square, square + np.array([0.0, 0.0, 2.0])])
    normals = np.array([[0, 0, 1]] * 4 + [[1, 0, 0]] * 4, dtype=float)
    many = analyse(ContactSet.from_arrays(points, normals))
    two = analyse(ContactSet.from_arrays(points[[0, 4]], normals[[0, 4]]))
    assert many.translation.triplet == two.translation.triplet == (1, 2, 0)
    rays = many.translation.feasible_rays
    assert len(np.unique(rays, axis=0)) == len(rays)  # each ray once
    assert {tuple(r) for r in rays.tolist()} == {tuple(r) for r in two.translation.feasible_rays}
    assert np.array_equal(many.translation.detaching, two.translation.detaching)


def test_each_contact_gets_the_implicit_flag_of_its_normal() -> None:
    """Repeated normals in any order: ±x are implicit (the object is wedged), +z is not."""
    normals = np.array(
        [[0, 0, 1], [1, 0, 0], [0, 0, 1], [-1, 0, 0], [1, 0, 0], [0, 0, 1], [-1, 0, 0]]
    )
    points = np.zeros((len(normals), 3))
    t = analyse_batch([points[:1], points], [normals[:1], normals])[1].translation
    assert t.implicit.tolist() == [False, True, False, True, True, False, True]
    assert t.triplet == (1, 1, 1)


def test_an_empty_batch_and_contact_free_configurations() -> None:
    assert len(analyse_batch([], [])) == 0
    batch = analyse_batch([[], np.zeros((0, 3))], [[], np.zeros((0, 3))])
    assert batch.sextuplets.tolist() == [[3, 0, 0, 1, 0, 0]] * 2
    assert batch[1].translation.region == analyse(ContactSet.from_arrays([], [])).translation.region


@pytest.mark.parametrize(
    ("points", "normals", "message", "code"),
    [
        (
            [[[0, 0, 0]], [[0, 0, 0], [1, 0, 0]]],
            [[[0, 0, 1]], [[0, 0, 1], [0, 0, 0]]],
            "configuration 1: normal 1 is a zero vector: [0.0, 0.0, 0.0]",
            "zero-vector",
        ),
        (
            [[[0, 0, 0]], [[0, float("nan"), 0]]],
            [[[0, 0, 1]], [[0, 0, 1]]],
            "configuration 1: point 0 is not finite",
            "non-finite",
        ),
        (
            [[[0, 0, 0]], [[0, 0, 0]]],
            [[[0, 0, 1]], [[0, 0, 1], [1, 0, 0]]],
            "configuration 1: 1 points but 2 normals",
            "bad-size",
        ),
        ([[[0, 0]]], [[[0, 0, 1]]], "configuration 0: points must be 3-vectors", "non-finite"),
        ([[[0, 0, 0]]], [], "1 point lists but 0 normal lists", "bad-size"),
    ],
)
def test_bad_input_names_the_configuration(
    points: list, normals: list, message: str, code: str
) -> None:
    with pytest.raises(DegenerateGeometryError) as caught:
        analyse_batch(points, normals)
    assert str(caught.value).startswith(message)
    assert caught.value.code == code


def test_row_spaces_are_equal_exactly_for_equal_subspaces() -> None:
    plane = exact_row_space([(1, 0, 0), (0, 1, 0)])
    assert exact_row_space([(1, 1, 0), (1, -1, 0), (2, 0, 0)]) == plane
    assert exact_row_space([(1, 1, 0)]) != plane
    assert exact_row_space([(3, 0, 0), (0, 0, -2), (0, 5, 0)]) == exact_row_space(np.eye(3))
    assert exact_row_space([]) == ()


def test_the_contact_analysis_page_runs_as_doctests() -> None:
    page = Path(__file__).resolve().parents[2] / "docs" / "contact-analysis.md"
    result = doctest.testfile(str(page), module_relative=False)
    assert result.attempted >= 3 and result.failed == 0


def test_a_batch_larger_than_one_chunk_gives_the_same_results() -> None:
    """16 contacts each: BATCH_ELEMENTS // 16**3 configurations per chunk, and more here."""
    from apo_kb.contact.analysis import BATCH_ELEMENTS

    count = BATCH_ELEMENTS // 16**3 + 50
    rng = np.random.default_rng(3)
    shift = np.array([0.0, 0.0, 0.5])
    normals = [rng.integers(-2, 3, size=(16, 3)).astype(float) + shift for _ in range(count)]
    points = [rng.integers(-5, 6, size=(16, 3)).astype(float) for _ in range(count)]
    batch = analyse_batch(points, normals)
    for i in (0, count // 2, count - 1):
        _same(batch[i], analyse(ContactSet.from_arrays(points[i], normals[i])))
