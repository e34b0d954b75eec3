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
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact import ContactAnalysis, analyse, analyse_batch
from apo_kb.contact.rotation import rotation_rates
from apo_kb.contact.subspace import exact_row_space
from apo_kb.contact.vectors import exact_integer_rows, unit_rows
from apo_kb.tolerance import TOL
from apo_kb.transitions.vision import VisionNeed, classify, observe_basis, rotation_observed
from apo_kb.transitions.vocabulary import Element, Vocabulary

__all__ = [
    "RULE_SETS",
    "Enumeration",
    "Motion",
    "Realisation",
    "Rules",
    "enumerate_transitions",
    "state_key",
]

FloatArray = NDArray[np.float64]
Config = frozenset[str]
StateKey = tuple[int, ...]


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


@dataclass(frozen=True)
class Motion:
    """The one motion of an operation."""

    kind: Literal["translation", "rotation"]
    """Translation along ``direction``, or rotation about the vertical axis."""

    direction: tuple[int, int, int] = (0, 0, 0)
    """For a translation: the direction, entries in {-1, 0, 1}."""

    sense: int = 0
    """For a rotation: +1 (counter-clockwise seen from above) or -1."""

    def __str__(self) -> str:
        if self.kind == "rotation":
            return f"rotate {'+' if self.sense > 0 else '-'}"
        return "translate (" + ", ".join(f"{v:+d}" if v else "0" for v in self.direction) + ")"


@dataclass(frozen=True)
class Realisation:
    """One way an operation realises a transition."""

    initial: Config
    """Element ids in contact before."""

    final: Config
    """Element ids in contact after."""

    motion: Motion
    """The motion."""

    stop: str | None
    """The element that stopped the motion, if any."""

    entries: tuple[str, ...]
    """Elements that slid into contact."""


@dataclass
class Enumeration:
    """Every realisation found, with the analyses of the configurations involved."""

    vocabulary: Vocabulary
    """The elements combined."""

    rules: Rules
    """The rules applied."""

    configurations: list[Config]
    """Every valid configuration of the vocabulary (the initial states tried)."""

    analyses: dict[Config, ContactAnalysis] = field(default_factory=dict)
    """Analysis of each configuration."""

    realisations: list[Realisation] = field(default_factory=list)
    """Every (configuration, motion, new contacts) the rules allow."""

    needs: dict[tuple[Config, Config], VisionNeed] = field(default_factory=dict)
    """Vision rule per (initial, final) configuration pair."""

    _states: dict[Config, StateKey] = field(default_factory=dict, repr=False)

    def state(self, config: Config) -> StateKey:
        """State key of a configuration: the triplet or the sextuplet."""
        key = self._states.get(config)
        if key is None:
            key = self._states[config] = state_key(self.analyses[config], self.vocabulary.rotation)
        return key

    @property
    def state_keys(self) -> list[StateKey]:
        """Distinct states of the configurations, sorted."""
        return sorted({self.state(c) for c in self.configurations}, reverse=True)


def state_key(analysis: ContactAnalysis, rotation: bool) -> StateKey:
    """The sextuplet when the rotation is analysed, else the translational triplet."""
    return analysis.sextuplet if rotation else analysis.translation.triplet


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


_DIRECTIONS = np.array(
    [d for d in itertools.product((-1, 0, 1), repeat=3) if d != (0, 0, 0)], dtype=np.float64
)


def _motions(vocab: Vocabulary, rules: Rules, analysis: ContactAnalysis) -> list[Motion]:
    t = analysis.translation
    eps = 0.0 if t.exact else TOL.zero
    kept = (np.abs(t.working_normals @ _DIRECTIONS.T) <= eps).all(axis=0)
    motions = [
        Motion("translation", (int(d[0]), int(d[1]), int(d[2]))) for d in _DIRECTIONS[kept].tolist()
    ]
    if vocab.rotation and rules.rotational_motions and analysis.rotation.kind == "maintaining":
        motions += [Motion("rotation", sense=1), Motion("rotation", sense=-1)]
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


@dataclass
class _Index:
    """Configurations, elements and contact directions as bit masks, for the rules' set tests."""

    vocab: Vocabulary
    configs: list[Config]
    bit: dict[str, int]
    """Element id → its bit."""
    number: dict[int, int] = field(default_factory=dict)
    """Configuration mask → its position in :attr:`configs`."""
    directions: dict[tuple[float, ...], int] = field(default_factory=dict)
    """Contact direction (integer row, or rounded unit row) → its bit."""
    spans: dict[int, int] = field(default_factory=dict)
    """Mask of integer directions → number of the subspace they span."""
    subspaces: dict[tuple[tuple[Fraction, ...], ...], int] = field(default_factory=dict)
    """Subspace (its exact row echelon form) → its number."""
    elements: dict[str, tuple[bool, int]] = field(default_factory=dict)
    """Element id → whether its normals are exact, and their direction bits."""

    @classmethod
    def of(cls, vocab: Vocabulary, configs: list[Config]) -> _Index:
        index = cls(vocab, configs, {e.id: 1 << i for i, e in enumerate(vocab.elements)})
        index.number = {index.mask(c): i for i, c in enumerate(configs)}
        return index

    def element_keys(self, element_id: str) -> tuple[bool, int]:
        """Whether an element's normals have exact integer rows, and their bits if so."""
        if element_id not in self.elements:
            normals = self.vocab.by_id[element_id].normals
            rows = exact_integer_rows(normals, TOL.exact_max_translation)
            bits = self.direction_bits(map(tuple, rows.tolist())) if rows is not None else 0
            self.elements[element_id] = (rows is not None, bits)
        return self.elements[element_id]

    def mask(self, ids: frozenset[str]) -> int:
        return sum(self.bit[i] for i in ids)

    def direction_bits(self, keys: Iterable[tuple[float, ...]]) -> int:
        bits = 0
        for key in keys:
            bits |= 1 << self.directions.setdefault(key, len(self.directions))
        return bits

    def span(self, bits: int) -> int:
        """A number for the subspace that integer directions span: equal for equal subspaces."""
        if bits not in self.spans:
            rows = sorted(d for d, bit in self.directions.items() if bits >> bit & 1)
            form = exact_row_space(rows)
            self.spans[bits] = self.subspaces.setdefault(form, len(self.subspaces))
        return self.spans[bits]


def _config_arrays(vocab: Vocabulary, config: Config) -> tuple[FloatArray, FloatArray]:
    """Points and normals of a configuration, in the order of :meth:`Vocabulary.contact_set`."""
    chosen = [vocab.by_id[i] for i in sorted(config)]
    if not chosen:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.concatenate([e.points for e in chosen]), np.concatenate([e.normals for e in chosen])


def enumerate_transitions(vocab: Vocabulary, rules: Rules | None = None) -> Enumeration:
    """Apply the rules to every configuration of ``vocab`` and every allowed motion.

    All configurations are analysed at once (:func:`~apo_kb.contact.analyse_batch`);
    the rules' set tests are bit operations on masks of elements and directions.
    """
    rules = rules or RULE_SETS["physical"]
    configs = _configurations(vocab)
    result = Enumeration(vocab, rules, configs)
    arrays = [_config_arrays(vocab, c) for c in configs]
    batch = analyse_batch(
        [p for p, _ in arrays], [n for _, n in arrays], vocab.rotation_axis, vocab.reference_point
    )
    result.analyses = {config: batch[i] for i, config in enumerate(configs)}
    index = _Index.of(vocab, configs)
    state_ids: dict[StateKey, int] = {}
    states = [
        state_ids.setdefault(tuple(int(v) for v in row), len(state_ids))
        for row in (batch.sextuplets if vocab.rotation else batch.sextuplets[:, :3]).tolist()
    ]
    kept = [
        _kept_bits(index, config, normals)
        for config, (_, normals) in zip(configs, arrays, strict=True)
    ]
    held: list[int | None] = [None] * len(configs)
    reach: dict[tuple[str, frozenset[str], Motion], tuple[int, int]] = {}
    observe: dict[tuple[int, int], FloatArray] = {}  # L_initial ∩ K_final by subspaces

    def number(config: Config) -> int:
        mask = index.mask(config)
        if mask not in index.number:  # not a configuration of the vocabulary
            index.number[mask] = len(index.configs)
            index.configs.append(config)
            analysis = result.analyses[config] = analyse(vocab.contact_set(config))
            key = state_key(analysis, vocab.rotation)
            states.append(state_ids.setdefault(key, len(state_ids)))
            kept.append(_kept_bits(index, config, _config_arrays(vocab, config)[1]))
            held.append(None)
        return index.number[mask]

    def implicit_bits(i: int) -> int:
        bits = held[i]
        if bits is None:
            t = result.analyses[index.configs[i]].translation
            rows = t.working_normals[t.implicit]
            keys = map(tuple, rows.tolist()) if t.exact else _direction_keys(rows)
            bits = held[i] = index.direction_bits(keys)
        return bits

    def element_reach(element: Element, config: Config, motion: Motion) -> tuple[int, int]:
        key = (element.id, element.supersedes & config, motion)
        if key not in reach:
            points, normals = _new_rows(vocab, element, config)
            rates, eps = _rates(vocab, points, normals, motion)
            kind = (
                _Reach.AWAY
                if (rates > eps).any()  # rule P
                else _Reach.STOP
                if (rates < -eps).any()
                else _Reach.ENTRY
            )
            reach[key] = (kind, index.direction_bits(_direction_keys(normals)))
        return reach[key]

    def need(i: int, f: int) -> VisionNeed:
        before, after = result.analyses[index.configs[i]], result.analyses[index.configs[f]]
        if not (before.translation.exact and after.translation.exact):
            return classify(before, after, with_rotation=vocab.rotation)
        key = (index.span(kept[i]), index.span(implicit_bits(f)))  # L_initial⊥, K_final
        if key not in observe:
            observe[key] = observe_basis(before, after)
        rotation = rotation_observed(before, after, vocab.rotation)
        return VisionNeed(before, after, observe[key], rotation, vocab.rotation)

    for i, config in enumerate(configs):
        mask = index.mask(config)
        used = {vocab.by_id[e].exclusive for e in config} - {None}
        for motion in _motions(vocab, rules, result.analyses[config]):
            stops: list[_Candidate] = []
            entries: list[_Candidate] = []
            for element in vocab.elements:
                if element.id in config:
                    continue
                replaces = element.supersedes & config
                if element.exclusive in used and not replaces:
                    continue
                if motion.kind == "rotation" and element.revolution:
                    continue  # rule R
                kind, keys = element_reach(element, config, motion)
                if kind != _Reach.AWAY:
                    bit, replaced_mask = index.bit[element.id], index.mask(replaces)
                    candidate = _Candidate(element, element.id, bit, replaced_mask, keys)
                    (stops if kind == _Reach.STOP else entries).append(candidate)
            for stop, chosen in _choices(rules, stops, entries):
                new = (stop, *chosen) if stop is not None else chosen
                added = replaced = keys = 0
                for c in new:
                    added |= c.bit
                    replaced |= c.replaces
                for c in chosen:
                    keys |= c.keys
                final_mask = (mask & ~replaced) | added
                f = index.number.get(final_mask)
                if f is None:
                    f = number(
                        (config - _ids(vocab, replaced, index)) | {c.element.id for c in new}
                    )
                if states[f] == states[i]:
                    continue  # rule N: the state must change
                if rules.held_entries and keys & ~(implicit_bits(f) | kept[i]):
                    continue  # rule H: each slid-in direction is held or kept
                final = index.configs[f]
                pair = (config, final)
                if pair not in result.needs:
                    result.needs[pair] = need(i, f)
                result.realisations.append(
                    Realisation(
                        config,
                        final,
                        motion,
                        stop.id if stop is not None else None,
                        tuple([c.id for c in chosen]),
                    )
                )
    return result


def _kept_bits(index: _Index, config: Config, normals: FloatArray) -> int:
    """Bits of a configuration's contact directions: the union of its elements' when exact."""
    parts = [index.element_keys(e) for e in config]
    if all(exact for exact, _ in parts):
        bits = 0
        for _, element_bits in parts:
            bits |= element_bits
        return bits
    return index.direction_bits(_direction_keys(normals))


def _ids(vocab: Vocabulary, mask: int, index: _Index) -> frozenset[str]:
    return frozenset(e.id for e in vocab.elements if index.bit[e.id] & mask)


@dataclass(frozen=True)
class _Candidate:
    """An element one motion reaches: it stops the motion or slides into contact."""

    element: Element
    id: str
    """The element's id."""
    bit: int
    """The element's bit."""
    replaces: int
    """Mask of the configuration's elements it supersedes."""
    keys: int
    """Bits of its contact directions."""


def _choices(
    rules: Rules, stops: list[_Candidate], entries: list[_Candidate]
) -> Iterator[tuple[_Candidate | None, tuple[_Candidate, ...]]]:
    """The (stop, slid-in entries) choices rules S and X allow, in a fixed order.

    Without a stop: every non-empty set of entries with at most one per surface
    (rule X), by size and then in the order of the entries.  Then each stop
    alone, or with entries when the rule set allows both.
    """
    for stop in [None, *stops] if rules.max_stops >= 1 else [None]:
        if stop is not None and not rules.stop_with_entries:
            if rules.max_new is None or rules.max_new >= 1:
                yield stop, ()
            continue
        taken = {stop.element.exclusive} - {None} if stop is not None else set()
        free = [i for i, c in enumerate(entries) if c.element.exclusive not in taken]
        combos = _one_per_surface(entries, free)
        combos.sort()
        combos.sort(key=len)  # stable: by size, then in the order of the entries
        for chosen in combos:
            size = len(chosen) + (stop is not None)
            if size == 0 or (rules.max_new is not None and size > rules.max_new):
                continue
            yield stop, tuple([entries[i] for i in chosen])


def _one_per_surface(entries: list[_Candidate], indices: list[int]) -> list[tuple[int, ...]]:
    """Every subset of ``indices`` with at most one entry per exclusive surface (rule X)."""
    surfaces: dict[object, list[int]] = {}
    for i in indices:
        tag = entries[i].element.exclusive
        surfaces.setdefault(tag if tag is not None else ("free", i), []).append(i)
    options = [[(), *((i,) for i in members)] for members in surfaces.values()]
    return [tuple(sorted(itertools.chain(*combo))) for combo in itertools.product(*options)]
