"""Invariance of the contact analysis (hypothesis): rigid motions, permutation, duplication,
rescaling."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb.contact import ContactAnalysis, ContactSet, analyse
from apo_kb.contact.subspace import projector
from apo_kb.tolerance import TOL

small = st.integers(-2, 2)
vector = st.tuples(small, small, small)
normal = vector.filter(lambda v: v != (0, 0, 0))
contact = st.tuples(vector, normal)
configuration = st.lists(contact, min_size=0, max_size=8)
quaternion = st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 4).filter(
    lambda q: sum(x * x for x in q) > 0.1
)


def _rotation(q: tuple[float, ...]) -> np.ndarray:
    w, x, y, z = np.array(q) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _analyse(config: list, transform: np.ndarray | None = None) -> ContactAnalysis:
    points = np.array([p for p, _ in config], dtype=float).reshape(-1, 3)
    normals = np.array([n for _, n in config], dtype=float).reshape(-1, 3)
    axis, ref = np.array([0.0, 0.0, 1.0]), np.array([0.5, 0.0, 0.0])
    if transform is not None:
        points, normals = points @ transform.T, normals @ transform.T
        axis, ref = transform @ axis, transform @ ref
    return analyse(ContactSet.from_arrays(points, normals, axis, ref))


@settings(max_examples=300, deadline=None)
@given(configuration, quaternion)
def test_rigid_rotation_rotates_subspaces_and_keeps_triplets(config: list, q: tuple) -> None:
    r = _rotation(q)
    before, after = _analyse(config), _analyse(config, r)
    assert after.sextuplet == before.sextuplet
    for name in ("maintaining", "detaching", "constraining"):
        p_before = projector(getattr(before.translation, name))
        p_after = projector(getattr(after.translation, name))
        assert np.allclose(p_after, r @ p_before @ r.T, atol=TOL.zero), name


@settings(max_examples=300, deadline=None)
@given(configuration, st.randoms(use_true_random=False))
def test_permutation_changes_nothing(config: list, rnd: object) -> None:
    shuffled = list(config)
    rnd.shuffle(shuffled)  # type: ignore[attr-defined]
    a, b = _analyse(config), _analyse(shuffled)
    assert a.sextuplet == b.sextuplet
    assert np.allclose(a.translation.maintaining, b.translation.maintaining, atol=TOL.round_off)
    assert np.allclose(a.translation.constraining, b.translation.constraining, atol=TOL.round_off)


@settings(max_examples=300, deadline=None)
@given(configuration.filter(bool), st.data())
def test_duplicated_contacts_change_nothing(config: list, data: st.DataObject) -> None:
    extra = data.draw(st.lists(st.sampled_from(config), min_size=1, max_size=4))
    a, b = _analyse(config), _analyse(config + extra)
    assert a.sextuplet == b.sextuplet
    assert np.allclose(projector(a.translation.detaching), projector(b.translation.detaching))


@settings(max_examples=300, deadline=None)
@given(
    configuration,
    st.lists(st.sampled_from([0.001, 0.5, 3.0, 7.25, 1000.0]), min_size=8, max_size=8),
)
def test_rescaled_normals_change_nothing(config: list, scales: list) -> None:
    scaled = [(p, tuple(s * x for x in n)) for (p, n), s in zip(config, scales, strict=False)]
    a, b = _analyse(config), _analyse(scaled)
    assert a.sextuplet == b.sextuplet
    assert np.allclose(projector(a.translation.constraining), projector(b.translation.constraining))
