"""Enumeration of the transitions one assembly operation can cause, from stated rules.

An operation moves the manipulated object by one motion from an initial
configuration of contact elements (:mod:`apo_kb.transitions.vocabulary`) and
ends in a final configuration that keeps every initial contact and adds new
ones.  The rules below decide which new contacts one motion can establish; each
has a physical reason, written out in ``docs/transitions.md``.

M. Motion.  A translation along a maintaining direction of the initial state
   (every ``t`` in ``{-1, 0, 1}^3`` with ``N_initial t = 0``), or, in the
   extended analysis, a rotation in either sense about the vertical axis when
   the rotation is maintaining.  Old contacts are kept: constraint never
   decreases.
P. No penetration before contact.  A new element can be established only if
   none of its points moves away from its surface at the moment of contact
   (every rate ``n_j · t``, or ``s_j w`` for a rotation, is <= 0): a point
   moving away at the final instant was inside the surface just before.
S. One stop, or slide-in.  Elements with a negative rate are approached and
   stop the motion; at most one element stops it, since two separate surfaces
   reached at the same instant are a coincidence that no operation relies on.
   A stopped motion adds no slid-in contact: contacts parallel to the motion
   begin when the object passes a cavity's rim, the stop comes later, at the
   bottom, and the contact state in between is a transition of its own.
H. Held entry.  An element whose points all have rate zero slides into
   contact; with any clearance it would not touch, so it is established only
   when each of its normals is an implicit equality of the final state (the
   object is wedged between opposite surfaces) or has the direction of a kept
   contact's normal (the object is already pressed that way).
R. Invariant surfaces.  A rotation about the axis of a surface of revolution of
   the object (the peg) cannot change that surface's contacts.
N. Novelty.  At least one new element, and a different contact state: a
   contact that changes no DOF type (a redundant face) is no transition.
X. One state per surface.  A cylinder is in one of its cases at a time; a
   full contact may replace a half contact.

Rule variants (:data:`RULE_SETS`) switch rules off or tighten them, to show how
sensitive the counts are to the rule; the default is ``physical``.

Example:
    >>> from apo_kb.transitions.vocabulary import polyhedral_vocabulary
    >>> result = enumerate_transitions(polyhedral_vocabulary())
    >>> len(result.state_keys)
    10
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact import ContactAnalysis, analyse, analyse_batch
from apo_kb.contact.rotation import rotation_rates
from apo_kb.contact.vectors import exact_integer_rows, unit_rows
from apo_kb.tolerance import TOL
from apo_kb.transitions.choices import (
    MAX_CHOICES,
    Block,
    Candidate,
    Choices,
    Shape,
    choice_order,
    shape_of,
)
from apo_kb.transitions.enumeration import (
    DIRECTIONS,
    MOTIONS,
    Config,
    Enumeration,
    Motion,
    Pairs,
    Realisations,
    StateKey,
    state_key,
)
from apo_kb.transitions.masks import Grown, MaskIndex
from apo_kb.transitions.vision import VisionNeed, classify, observe_basis
from apo_kb.transitions.vocabulary import Element, Vocabulary

__all__ = ["RULE_SETS", "Rules", "enumerate_transitions"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class Rules:
    """Which enumeration rules apply (see the module docstring)."""

    name: str
    """Name of the rule set."""

    max_stops: int = 1
    """Rule S: how many elements may stop one motion."""

    held_entries: bool = True
    """Rule H: an element that slides into contact must be wedged or pressed."""

    stop_with_entries: bool = False
    """Whether one motion may both slide into new contacts and be stopped by one."""

    max_new: int | None = None
    """At most this many new elements per operation (None: no limit)."""

    rotational_motions: bool = True
    """Rule M: in the extended analysis, rotations are motions too."""

    description: str = ""
    """One line on what the rule set is for."""


RULE_SETS: dict[str, Rules] = {
    "physical": Rules(
        "physical",
        description="rules M, P, S, H, R, N, X as stated (the default)",
    ),
    "stop-and-entry": Rules(
        "stop-and-entry",
        stop_with_entries=True,
        description="as physical, but one motion may slide into contacts and then be stopped",
    ),
    "one-new-element": Rules(
        "one-new-element", max_new=1, description="as physical, with one new element per operation"
    ),
    "unheld-entries": Rules(
        "unheld-entries",
        held_entries=False,
        description="as physical without rule H: any parallel face may slide into contact",
    ),
    "translations-only": Rules(
        "translations-only",
        rotational_motions=False,
        description="as physical, but rotations are never the motion of an operation",
    ),
}
"""Named rule sets; ``physical`` is the default and the one the docs defend."""


def _configurations(vocab: Vocabulary) -> list[Config]:
    free = [e.id for e in vocab.elements if e.exclusive is None]
    groups: dict[str, list[str]] = {}
    for e in vocab.elements:
        if e.exclusive is not None:
            groups.setdefault(e.exclusive, []).append(e.id)
    choices: list[list[tuple[str, ...]]] = [[(), (i,)] for i in free]
    choices += [[(), *((i,) for i in ids)] for ids in groups.values()]
    return [frozenset(itertools.chain(*combo)) for combo in itertools.product(*choices)]


def _direction_keys(normals: FloatArray) -> frozenset[tuple[float, ...]]:
    exact = exact_integer_rows(normals, TOL.exact_max_translation)
    rows = exact if exact is not None else np.round(unit_rows(normals), 9)
    return frozenset(tuple(row) for row in rows.tolist())


def _motions(vocab: Vocabulary, rules: Rules, analysis: ContactAnalysis) -> list[int]:
    """Numbers (in :data:`MOTIONS`) of the motions that keep a configuration's contacts."""
    t = analysis.translation
    eps = 0.0 if t.exact else TOL.zero
    kept = (np.abs(t.working_normals @ DIRECTIONS.T) <= eps).all(axis=0)
    motions: list[int] = np.flatnonzero(kept).tolist()
    if vocab.rotation and rules.rotational_motions and analysis.rotation.kind == "maintaining":
        motions += [len(DIRECTIONS), len(DIRECTIONS) + 1]
    return motions


def _new_rows(vocab: Vocabulary, element: Element, config: Config) -> tuple[FloatArray, FloatArray]:
    """Point contacts the element adds to ``config`` (minus those of an element it replaces)."""
    replaced = [vocab.by_id[i] for i in config if i in element.supersedes]
    if not replaced:
        return element.points, element.normals
    old = {
        (tuple(p), tuple(n))
        for r in replaced
        for p, n in zip(r.points.tolist(), r.normals.tolist(), strict=True)
    }
    keep = [
        k
        for k, (p, n) in enumerate(
            zip(element.points.tolist(), element.normals.tolist(), strict=True)
        )
        if (tuple(p), tuple(n)) not in old
    ]
    return element.points[keep], element.normals[keep]


def _rates(
    vocab: Vocabulary, points: FloatArray, normals: FloatArray, motion: Motion
) -> tuple[FloatArray, float]:
    if motion.kind == "translation":
        exact = exact_integer_rows(normals, TOL.exact_max_translation)
        if exact is not None:
            return exact @ np.array(motion.direction, dtype=np.float64), 0.0
        return unit_rows(normals) @ unit_rows(np.array([motion.direction], dtype=np.float64))[
            0
        ], TOL.zero
    rates, eps, _ = rotation_rates(points, normals, vocab.rotation_axis, vocab.reference_point)
    return rates * motion.sense, eps


class _Reach:
    """What a motion does to an element: moves it away, stops on it, or slides it in."""

    AWAY, STOP, ENTRY = range(3)


def _config_arrays(vocab: Vocabulary, config: Config) -> tuple[FloatArray, FloatArray]:
    """Points and normals of a configuration, in the order of :meth:`Vocabulary.contact_set`."""
    chosen = [vocab.by_id[i] for i in sorted(config)]
    if not chosen:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.concatenate([e.points for e in chosen]), np.concatenate([e.normals for e in chosen])


def enumerate_transitions(vocab: Vocabulary, rules: Rules | None = None) -> Enumeration:
    """Apply the rules to every configuration of ``vocab`` and every allowed motion.

    All configurations are analysed at once (:func:`~apo_kb.contact.analyse_batch`);
    the rules' set tests are bit operations on masks of elements and directions, made
    on all the choices of new contacts of one motion at once.
    """
    walk = _Walk(vocab, rules or RULE_SETS["physical"])
    start = 0
    while start < len(walk.index.configs):  # again for final configurations found new
        end = len(walk.index.configs)
        walk.round(range(start, end))
        start = end
    return walk.result()


class _Walk:
    """The rules applied to one configuration after another; realisations kept as arrays."""

    def __init__(self, vocab: Vocabulary, rules: Rules) -> None:
        self.vocab, self.rules = vocab, rules
        configurations = _configurations(vocab)
        arrays = [_config_arrays(vocab, c) for c in configurations]
        batch = analyse_batch(
            [p for p, _ in arrays],
            [n for _, n in arrays],
            vocab.rotation_axis,
            vocab.reference_point,
        )
        self.analyses = {c: batch[i] for i, c in enumerate(configurations)}
        self.index = MaskIndex.of(vocab, configurations)
        keys = batch.sextuplets if vocab.rotation else batch.sextuplets[:, :3]
        self.state_ids: dict[StateKey, int] = {}
        self.states = Grown(
            self.state_ids.setdefault(tuple(row), len(self.state_ids)) for row in keys.tolist()
        )
        self.rotating = Grown(batch.sextuplets[:, 3].tolist())  # rotation maintaining
        self.constrained = Grown(batch.sextuplets[:, 5].tolist())  # rotation constraining
        self.exact = Grown(int(self.analyses[c].translation.exact) for c in configurations)
        self.kept = Grown(
            _kept_bits(self.index, c, n) for c, (_, n) in zip(configurations, arrays, strict=True)
        )
        unknown = [-1] * len(configurations)
        self.held = Grown(unknown)  # bits of the implicit directions (-1: not yet)
        self.span_of = Grown(unknown)  # number of the subspace K (-1: not yet)
        self.kept_span_of = Grown(unknown)  # number of the span of its normals (-1: not yet)
        self.masks = Grown(self.index.mask(c) for c in configurations)
        self.order = np.argsort(self.masks.values, kind="stable")
        self.sorted_masks = self.masks.values[self.order]
        self.reach: dict[tuple[int, frozenset[str], int], tuple[int, Candidate]] = {}
        self.patterns: dict[Shape, tuple[IntArray, BoolArray]] = {}
        self.observed: list[FloatArray | VisionNeed] = []
        self.bases: dict[tuple[int, int], int] = {}  # (span L_initial⊥, span K_final) → basis
        self.dims = Grown()  # per entry of observed: its dimension
        self.pairs = [Grown() for _ in range(4)]  # initial, final, dimension, rotation
        self.basis_of = Grown()
        self.rows: list[list[IntArray]] = [[] for _ in range(6)]

    def number(self, config: Config) -> int:
        """The number of a final configuration that is not one of the vocabulary's."""
        index = self.index
        mask = index.mask(config)
        if mask not in index.number:
            index.number[mask] = len(index.configs)
            index.configs.append(config)
            analysis = self.analyses[config] = analyse(self.vocab.contact_set(config))
            key = state_key(analysis, self.vocab.rotation)
            self.states.append(self.state_ids.setdefault(key, len(self.state_ids)))
            self.rotating.append(analysis.rotation.triplet[0])
            self.constrained.append(analysis.rotation.triplet[2])
            self.exact.append(int(analysis.translation.exact))
            self.kept.append(_kept_bits(index, config, _config_arrays(self.vocab, config)[1]))
            self.masks.append(mask)
            for unknown in (self.held, self.span_of, self.kept_span_of):
                unknown.append(-1)
        return index.number[mask]

    def implicit_bits(self, f: int) -> int:
        """Bits of the implicit-equality directions of configuration ``f`` (rule H)."""
        bits = int(self.held.array[f])
        if bits < 0:
            t = self.analyses[self.index.configs[f]].translation
            rows = t.working_normals[t.implicit]
            keys = map(tuple, rows.tolist()) if t.exact else _direction_keys(rows)
            bits = self.index.direction_bits(keys)
            self.held.array[f] = bits
        return bits

    def element_reach(
        self, number: int, element: Element, replaces: frozenset[str], motion: int
    ) -> tuple[int, Candidate]:
        """What ``motion`` does to the element (rule P), where it replaces ``replaces``."""
        key = (number, replaces, motion)
        if key not in self.reach:
            points, normals = _new_rows(self.vocab, element, replaces)
            rates, eps = _rates(self.vocab, points, normals, MOTIONS[motion])
            kind = (
                _Reach.AWAY
                if (rates > eps).any()  # rule P
                else _Reach.STOP
                if (rates < -eps).any()
                else _Reach.ENTRY
            )
            keys = self.index.direction_bits(_direction_keys(normals))
            self.reach[key] = (kind, Candidate(element, number, self.index.mask(replaces), keys))
        return self.reach[key]

    def round(self, initials: range) -> None:
        """Every realisation from the configurations ``initials``, all choices at once."""
        choices = self.choices_of(initials)
        finals = self.finals(
            (self.masks.array[choices.initial] & ~choices.replaced) | choices.added
        )
        states = self.states.array
        ok = states[finals] != states[choices.initial]  # rule N: the state must change
        if self.rules.held_entries:  # rule H: each slid-in direction is held or kept
            held = self.implicit(finals) | self.kept.array[choices.initial]
            ok &= (choices.keys & ~held) == 0
        rows = np.flatnonzero(ok)
        initial, finals = choices.initial[rows], finals[rows]
        pairs = self.pair_numbers(initial, finals)
        columns = (initial, finals, choices.motion[rows], choices.stop[rows], choices.entries[rows])
        for column, values in zip(self.rows, (*columns, pairs), strict=True):
            column.append(values)

    def choices_of(self, initials: range) -> Choices:
        """Every (configuration, motion, choice of new contacts) from ``initials``, in the
        order configuration, motion, choice; the choices of equal shape made at once."""
        vocab, index = self.vocab, self.index
        shapes: dict[Shape, list[Block]] = {}
        block = 0
        for i in initials:
            config = index.configs[i]
            used = {vocab.by_id[e].exclusive for e in config} - {None}
            eligible = [  # not in contact, and its surface free unless it replaces a contact
                (number, element, element.supersedes & config)
                for number, element in enumerate(vocab.elements)
                if element.id not in config
                and (element.exclusive not in used or element.supersedes & config)
            ]
            for motion in _motions(vocab, self.rules, self.analyses[config]):
                rotation = MOTIONS[motion].kind == "rotation"
                stops: list[Candidate] = []
                entries: list[Candidate] = []
                for number, element, replaces in eligible:
                    if rotation and element.revolution:
                        continue  # rule R
                    kind, candidate = self.element_reach(number, element, replaces, motion)
                    if kind == _Reach.STOP:
                        stops.append(candidate)
                    elif kind == _Reach.ENTRY:
                        entries.append(candidate)
                shape = shape_of(stops, entries)
                shapes.setdefault(shape, []).append((block, i, motion, [*stops, *entries]))
                block += 1
        parts = [self.shaped(shape, blocks) for shape, blocks in shapes.items()]
        parts = [p for p in parts if len(p.initial)]
        if not parts:
            return Choices(*(np.zeros(0, np.int64) for _ in Choices._fields))
        joined = Choices(*(np.concatenate(column) for column in zip(*parts, strict=True)))
        order = np.argsort(joined.sequence, kind="stable")
        return Choices(*(column[order] for column in joined))

    def shaped(self, shape: Shape, blocks: list[Block]) -> Choices:
        """The choices of blocks (configuration and motion) whose candidates have one shape."""
        stop_of, member = self.choice_pattern(shape)
        stops = len(shape[0])
        table = np.array(
            [[(1 << c.number, c.replaces, c.keys, c.number) for c in b[3]] for b in blocks],
            dtype=np.int64,
        ).reshape(len(blocks), stops + member.shape[1], 4)
        none = np.array([[[0, 0, 0, -1]]] * len(blocks), dtype=np.int64)
        stop = np.concatenate([table[:, :stops], none], axis=1)[:, stop_of]  # (block, choice, 4)
        entry = np.where(member[None, :, :, None], table[:, None, stops:], 0)
        ored = np.bitwise_or.reduce(entry, axis=2) if entry.shape[2] else np.zeros_like(stop)
        heads = np.array([b[:3] for b in blocks], dtype=np.int64)
        count = len(stop_of)
        return Choices(
            np.repeat(heads[:, 1], count),
            np.repeat(heads[:, 2], count),
            stop[:, :, 3].ravel(),
            ored[:, :, 0].ravel(),
            (stop[:, :, 0] | ored[:, :, 0]).ravel(),
            (stop[:, :, 1] | ored[:, :, 1]).ravel(),
            ored[:, :, 2].ravel(),
            (heads[:, :1] * MAX_CHOICES + np.arange(count)).ravel(),
        )

    def choice_pattern(self, shape: Shape) -> tuple[IntArray, BoolArray]:
        """The choices rules S and X allow for candidates of this shape, in
        :func:`~apo_kb.transitions.choices.choice_order`'s order: per choice, its stop's
        position (-1: none) and which entries it takes."""
        if shape not in self.patterns:
            stops, entries = shape
            chosen = list(choice_order(self.rules, stops, entries))
            if len(chosen) >= MAX_CHOICES:
                raise ValueError(f"more than {MAX_CHOICES} choices of new contacts for a motion")
            stop_of = np.array([s for s, _ in chosen], dtype=np.int64)
            member = np.zeros((len(chosen), len(entries)), dtype=bool)
            for row, (_, picked) in enumerate(chosen):
                member[row, list(picked)] = True
            self.patterns[shape] = (stop_of, member)
        return self.patterns[shape]

    def finals(self, masks: IntArray) -> IntArray:
        """Numbers of the final configurations with these element masks (numbering, in
        order, any that is not yet a configuration)."""
        where = np.minimum(np.searchsorted(self.sorted_masks, masks), len(self.sorted_masks) - 1)
        numbers = self.order[where]
        for row in np.flatnonzero(self.sorted_masks[where] != masks).tolist():
            mask = int(masks[row])
            ids = frozenset(e.id for k, e in enumerate(self.vocab.elements) if mask >> k & 1)
            numbers[row] = self.number(ids)
        return numbers

    def implicit(self, finals: IntArray) -> IntArray:
        """Per final configuration, the bits of its implicit-equality directions."""
        held = self.held.array[finals]
        if (held < 0).any():
            for f in np.unique(finals[held < 0]).tolist():
                self.implicit_bits(f)
            held = self.held.array[finals]
        return held

    def pair_numbers(self, initial: IntArray, finals: IntArray) -> IntArray:
        """The pair number of each (initial, final), numbering the pairs in the order first
        found (a round's initial configurations are its own: its pairs are all new)."""
        code = initial * len(self.index.configs) + finals
        _, first, inverse = np.unique(code, return_index=True, return_inverse=True)
        order = np.argsort(first, kind="stable")
        rank = np.empty(len(order), dtype=np.int64)
        rank[order] = np.arange(len(order))
        start = self.pairs[0].size
        self.new_pairs(initial[first[order]], finals[first[order]])
        numbers: IntArray = start + rank[inverse]
        return numbers

    def new_pairs(self, initial: IntArray, finals: IntArray) -> None:
        """Apply the vision rule to the new pairs (each initial, final)."""
        vocab, configs = self.vocab, self.index.configs
        basis = np.empty(len(finals), dtype=np.int64)
        rotation = np.zeros(len(finals), dtype=np.int64)
        if vocab.rotation:  # maintaining before, constraining after
            rotation = self.constrained.array[finals] * self.rotating.array[initial]
        exact = (self.exact.array[finals] != 0) & (self.exact.array[initial] != 0)
        rows = np.flatnonzero(exact)
        if len(rows):  # L_initial ∩ K_final, one basis per pair of subspaces
            before = self.spans(self.kept_span_of, initial[rows], implicit=False)
            after = self.spans(self.span_of, finals[rows], implicit=True)
            code = before * (int(after.max()) + 1) + after
            _, first, inverse = np.unique(code, return_index=True, return_inverse=True)
            numbers = []
            for row in rows[first].tolist():
                i, f = int(initial[row]), int(finals[row])
                key = (int(self.kept_span_of.array[i]), int(self.span_of.array[f]))
                if key not in self.bases:
                    basis_of = observe_basis(self.analyses[configs[i]], self.analyses[configs[f]])
                    self.bases[key] = self.observe(basis_of)
                numbers.append(self.bases[key])
            basis[rows] = np.array(numbers, dtype=np.int64)[inverse]
        for row in np.flatnonzero(~exact).tolist():
            before_analysis = self.analyses[configs[int(initial[row])]]
            after_analysis = self.analyses[configs[int(finals[row])]]
            need = classify(before_analysis, after_analysis, with_rotation=vocab.rotation)
            basis[row], rotation[row] = self.observe(need), need.observe_rotation
        pair = (initial, finals, self.dims.array[basis], rotation)
        for column, values in zip(self.pairs, pair, strict=True):
            column.extend(values)
        self.basis_of.extend(basis)

    def observe(self, observed: FloatArray | VisionNeed) -> int:
        """Keep a basis of ``L_initial ∩ K_final`` (or a whole vision rule); its number."""
        basis = observed.observe_translation if isinstance(observed, VisionNeed) else observed
        self.observed.append(observed)
        return self.dims.append(len(basis))

    def spans(self, cache: Grown, configs: IntArray, *, implicit: bool) -> IntArray:
        """Per configuration, the number of the subspace its contact directions span (with
        ``implicit``: its implicit-equality directions, ``K``); exact path only."""
        spans = cache.array[configs]
        if (spans < 0).any():
            for c in np.unique(configs[spans < 0]).tolist():
                bits = self.implicit_bits(c) if implicit else int(self.kept.array[c])
                cache.array[c] = self.index.span(bits)
            spans = cache.array[configs]
        return spans

    def result(self) -> Enumeration:
        rows = [np.concatenate(c) if c else np.zeros(0, np.int64) for c in self.rows]
        pairs = [p.values.copy() for p in self.pairs]
        return Enumeration(
            self.vocab,
            self.rules,
            self.index.configs,
            self.analyses,
            self.states.values.copy(),
            Realisations(*rows),
            Pairs(pairs[0], pairs[1], pairs[2], pairs[3].astype(bool)),
            self.observed,
            self.basis_of.values.copy(),
        )


def _kept_bits(index: MaskIndex, config: Config, normals: FloatArray) -> int:
    """Bits of a configuration's contact directions: the union of its elements' when exact."""
    parts = [index.element_keys(e) for e in config]
    if all(exact for exact, _ in parts):
        bits = 0
        for _, element_bits in parts:
            bits |= element_bits
        return bits
    return index.direction_bits(_direction_keys(normals))
