"""The transition enumeration: rules re-checked independently, the paper's cases present."""

from __future__ import annotations

import itertools
from functools import cache

import numpy as np
import pytest

from apo_kb.contact.lp_reference import lp_triplet
from apo_kb.facts import group_names
from apo_kb.kb import default_catalog, read_catalog
from apo_kb.tolerance import TOL
from apo_kb.transitions.enumerate import RULE_SETS, enumerate_transitions
from apo_kb.transitions.enumeration import Enumeration
from apo_kb.transitions.graph import transition_table
from apo_kb.transitions.vocabulary import extended_vocabulary, polyhedral_vocabulary


@pytest.fixture(scope="module")
def polyhedral() -> Enumeration:
    return enumerate_transitions(polyhedral_vocabulary())


@pytest.fixture(scope="module")
def extended() -> Enumeration:
    return enumerate_transitions(extended_vocabulary())


def _normals(vocab: object, config: frozenset[str]) -> np.ndarray:
    return vocab.contact_set(config).normals  # type: ignore[attr-defined]


def test_every_realisation_obeys_the_rules(extended: Enumeration) -> None:
    vocab = extended.vocabulary
    for r in extended.realisations:
        new = set(r.final) - set(r.initial)
        assert new  # rule N
        assert not (r.stop and r.entries)  # rule S: a stop or slide-ins, not both
        assert set(r.entries) | ({r.stop} if r.stop else set()) == new
        replaced = set(r.initial) - set(r.final)
        assert all(any(i in vocab.by_id[n].supersedes for n in new) for i in replaced)
        assert extended.state(r.initial) != extended.state(r.final)  # rule N
        if r.motion.kind == "translation":
            t = np.array(r.motion.direction, dtype=float)
            assert np.allclose(_normals(vocab, r.initial) @ t, 0)  # rule M: keeps old contacts
            for element in new:
                rates = vocab.by_id[element].normals @ t
                assert (rates <= 0).all()  # rule P (integer normals and motions: exact)
                assert (rates < 0).any() == (element == r.stop)


@cache
def _lp_implicit(normals: tuple[tuple[float, ...], ...], direction: tuple[float, ...]) -> bool:
    from scipy.optimize import linprog

    n = np.array(normals)
    result = linprog(
        -np.array(direction), A_ub=-n, b_ub=np.zeros(len(n)), bounds=[(-1, 1)] * 3, method="highs"
    )
    return bool(-result.fun <= TOL.lp_feasibility)


def test_entries_are_held_checked_by_lp(polyhedral: Enumeration) -> None:
    """Rule H, re-checked with the LP formulation instead of the cone code."""
    vocab = polyhedral.vocabulary
    for r in polyhedral.realisations:
        final = tuple(map(tuple, _normals(vocab, r.final).tolist()))
        kept = {tuple(n) for n in _normals(vocab, r.initial).tolist()}
        for entry in r.entries:
            for n in vocab.by_id[entry].normals.tolist():
                assert tuple(n) in kept or _lp_implicit(final, tuple(n))


def test_polyhedral_pairs_match_an_independent_brute_force(polyhedral: Enumeration) -> None:
    """The same rules applied by a plain loop over face subsets, triplets by LP."""
    faces = {e.id: tuple(e.normals[0].tolist()) for e in polyhedral.vocabulary.elements}

    @cache
    def triplet(config: frozenset[str]) -> tuple[int, int, int]:
        return lp_triplet([faces[f] for f in config]) if config else (3, 0, 0)

    pairs = set()
    for size in range(7):
        for initial in map(frozenset, itertools.combinations(faces, size)):
            for t in itertools.product((-1, 0, 1), repeat=3):
                if t == (0, 0, 0) or any(np.dot(faces[f], t) != 0 for f in initial):
                    continue
                absent = [f for f in faces if f not in initial]
                stops = [f for f in absent if np.dot(faces[f], t) < 0]
                slides = [f for f in absent if np.dot(faces[f], t) == 0]
                options = [{s} for s in stops]
                options += [
                    set(c)
                    for k in range(1, len(slides) + 1)
                    for c in itertools.combinations(slides, k)
                ]
                for new in options:
                    final = initial | new
                    if new <= set(slides):
                        normals = tuple(faces[f] for f in final)
                        if not all(_lp_implicit(normals, faces[f]) for f in new):
                            continue
                    if triplet(final) != triplet(initial):
                        pairs.add((triplet(initial), triplet(final)))
    table = transition_table(polyhedral)
    assert set(table.pairs) == pairs


def test_all_ten_states_occur(polyhedral: Enumeration) -> None:
    assert len(polyhedral.state_keys) == 10


def test_fig3_cases_and_their_vision(polyhedral: Enumeration) -> None:
    table = transition_table(polyhedral)
    vision = {(c.initial, c.final): c.needs_vision for c in table.cases}
    assert vision[((3, 0, 0), (2, 1, 0))] is False  # (a) approach a wall
    assert vision[((2, 1, 0), (2, 0, 1))] is False  # (b) slide into a slot beside a wall
    assert vision[((3, 0, 0), (2, 0, 1))] is True  # (c) drop into a slot


def test_a_stopped_motion_never_needs_translational_vision(extended: Enumeration) -> None:
    for r in extended.realisations:
        if r.stop is not None:
            assert len(extended.needs[(r.initial, r.final)].observe_translation) == 0


def test_fig5_groups_each_hold_their_typical_change(extended: Enumeration) -> None:
    kb = read_catalog(default_catalog())
    names = group_names(kb)
    table = transition_table(extended, names)
    reference = next(iter(kb.references.values())).value
    for group in reference.groups:
        typical = (tuple(group.initial), tuple(group.final))
        cases = [c for c in table.cases if (c.initial, c.final) == typical]
        assert cases, f"group ({group.letter}) typical change not enumerated"
        assert [names.name(c.group) for c in cases] == [group.letter]


def test_rule_variants_are_ordered_by_strictness() -> None:
    """Loosening a rule can only add transitions."""
    vocab = polyhedral_vocabulary()
    pairs = {
        name: set(transition_table(enumerate_transitions(vocab, rules)).pairs)
        for name, rules in RULE_SETS.items()
    }
    assert pairs["one-new-element"] <= pairs["physical"] <= pairs["stop-and-entry"]
    assert pairs["physical"] <= pairs["unheld-entries"]


def test_closed_half_arcs_give_the_closed_states() -> None:
    closed = enumerate_transitions(extended_vocabulary("closed"))
    assert (1, 1, 1, 1, 0, 0) in closed.state_keys  # a lone closed half contact
    assert (1, 1, 1, 1, 0, 0) not in enumerate_transitions(extended_vocabulary()).state_keys


def test_the_rich_vocabulary_only_adds(extended: Enumeration) -> None:
    """Letting side faces touch on one half adds states and transitions; every default
    transition stays, and the transitions in the six Fig. 5 groups are the same."""
    names = group_names(read_catalog(default_catalog()))
    default = transition_table(extended, names)
    rich = transition_table(enumerate_transitions(extended_vocabulary(rich=True)), names)
    assert set(default.pairs) <= set(rich.pairs)
    assert set(default.enumeration.state_keys) < set(rich.enumeration.state_keys)

    def lettered(table: object) -> set[tuple[object, ...]]:
        return {
            (c.initial, c.final, names.name(c.group))
            for c in table.cases  # type: ignore[attr-defined]
            if c.group in names.letters
        }

    assert lettered(rich) == lettered(default)
    extra = {names.name(key) for key in rich.groups} - {names.name(key) for key in default.groups}
    assert extra and all("-d" in name for name in extra)  # the new groups: a detaching rotation


def test_a_final_configuration_outside_the_vocabulary_is_analysed_and_tried() -> None:
    """An element that supersedes a contact of another surface can end in a configuration
    that is not one of the vocabulary's (two elements of one surface); it is numbered,
    analysed like any other and then tried as an initial state."""
    from dataclasses import replace

    from apo_kb.contact import analyse
    from apo_kb.transitions.vocabulary import Vocabulary, _block_faces

    faces = {e.id: e for e in _block_faces()}
    vocab = Vocabulary(
        "crossed",
        (
            faces["face_px"],
            replace(faces["face_pz"], exclusive="g"),
            replace(faces["face_py"], exclusive="g", supersedes=frozenset({"face_px"})),
        ),
        rotation=False,
    )
    result = enumerate_transitions(vocab)
    # From {+x, +z}, moving -y stops on +y, which replaces +x: {+y, +z} (no new state, so
    # no realisation); from it, moving -x stops on +x again: {+x, +y, +z}.
    both, all_three = (
        frozenset({"face_py", "face_pz"}),
        frozenset({"face_px", "face_py", "face_pz"}),
    )
    valid = [
        set(),
        {"face_px"},
        {"face_py"},
        {"face_pz"},
        {"face_px", "face_py"},
        {"face_px", "face_pz"},
    ]
    assert sorted(map(sorted, result.configurations[:6])) == sorted(map(sorted, valid))
    assert result.configurations[6:] == [both, all_three]
    for config in (both, all_three):
        assert result.state(config) == analyse(vocab.contact_set(config)).translation.triplet
    found = [r for r in result.realisations if r.initial == both]  # tried in turn
    assert [(r.final, r.stop, str(r.motion)) for r in found] == [
        (all_three, "face_px", "translate (-1, 0, 0)")
    ]
    assert len(result.needs[(both, all_three)].observe_translation) == 0
