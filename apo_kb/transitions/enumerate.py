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
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact import ContactAnalysis, analyse
from apo_kb.contact.rotation import rotation_rates
from apo_kb.contact.vectors import exact_integer_rows, unit_rows
from apo_kb.tolerance import TOL
from apo_kb.transitions.vision import VisionNeed, classify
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

    def state(self, config: Config) -> StateKey:
        """State key of a configuration: the triplet or the sextuplet."""
        return state_key(self.analyses[config], self.vocabulary.rotation)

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


def _direction_keys(normals: FloatArray) -> set[tuple[float, ...]]:
    exact = exact_integer_rows(normals, TOL.exact_max_translation)
    rows = exact if exact is not None else np.round(unit_rows(normals), 9)
    return {tuple(row) for row in rows.tolist()}


def _implicit_keys(analysis: ContactAnalysis) -> set[tuple[float, ...]]:
    t = analysis.translation
    return _direction_keys(t.working_normals[t.implicit]) if len(t.implicit) else set()


def _motions(vocab: Vocabulary, rules: Rules, analysis: ContactAnalysis) -> Iterator[Motion]:
    t = analysis.translation
    for direction in itertools.product((-1, 0, 1), repeat=3):
        if direction == (0, 0, 0):
            continue
        products = t.working_normals @ np.array(direction, dtype=np.float64)
        eps = 0.0 if t.exact else TOL.zero
        if (np.abs(products) <= eps).all():
            yield Motion("translation", direction)  # type: ignore[arg-type]
    if vocab.rotation and rules.rotational_motions and analysis.rotation.kind == "maintaining":
        yield Motion("rotation", sense=1)
        yield Motion("rotation", sense=-1)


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


def enumerate_transitions(vocab: Vocabulary, rules: Rules | None = None) -> Enumeration:
    """Apply the rules to every configuration of ``vocab`` and every allowed motion."""
    rules = rules or RULE_SETS["physical"]
    configs = _configurations(vocab)
    result = Enumeration(vocab, rules, configs)

    def analysis(config: Config) -> ContactAnalysis:
        if config not in result.analyses:
            result.analyses[config] = analyse(vocab.contact_set(config))
        return result.analyses[config]

    for config in configs:
        initial = analysis(config)
        kept = _direction_keys(vocab.contact_set(config).normals) if config else set()
        used = {vocab.by_id[i].exclusive for i in config} - {None}
        for motion in _motions(vocab, rules, initial):
            stops: list[Element] = []
            entries: list[tuple[Element, set[tuple[float, ...]]]] = []
            for element in vocab.elements:
                if element.id in config:
                    continue
                replaces = element.supersedes & config
                if element.exclusive in used and not replaces:
                    continue
                if motion.kind == "rotation" and element.revolution:
                    continue  # rule R
                points, normals = _new_rows(vocab, element, config)
                rates, eps = _rates(vocab, points, normals, motion)
                if (rates > eps).any():
                    continue  # rule P
                if (rates < -eps).any():
                    stops.append(element)
                else:
                    entries.append((element, _direction_keys(normals)))
            _combine(vocab, rules, result, analysis, config, motion, stops, entries, kept)
    return result


def _combine(
    vocab: Vocabulary,
    rules: Rules,
    result: Enumeration,
    analysis: Callable[[Config], ContactAnalysis],
    config: Config,
    motion: Motion,
    stops: list[Element],
    entries: list[tuple[Element, set[tuple[float, ...]]]],
    kept: set[tuple[float, ...]],
) -> None:
    stop_choices: list[Element | None] = [None]
    if rules.max_stops >= 1:
        stop_choices += stops
    for stop in stop_choices:
        for size in range(len(entries) + 1):
            if size and stop is not None and not rules.stop_with_entries:
                break
            for chosen in itertools.combinations(entries, size):
                new = ([stop] if stop is not None else []) + [e for e, _ in chosen]
                if not new or (rules.max_new is not None and len(new) > rules.max_new):
                    continue
                tags = [e.exclusive for e in new if e.exclusive]
                if len(tags) != len(set(tags)):
                    continue  # rule X
                replaced = frozenset().union(*(e.supersedes & config for e in new))
                final = (config - replaced) | {e.id for e in new}
                after = analysis(final)
                if state_key(after, vocab.rotation) == result.state(config):
                    continue  # rule N: the state must change
                if rules.held_entries:
                    held = _implicit_keys(after) | kept
                    if any(not keys <= held for _, keys in chosen):
                        continue  # rule H
                pair = (config, final)
                if pair not in result.needs:
                    result.needs[pair] = classify(
                        analysis(config), after, with_rotation=vocab.rotation
                    )
                result.realisations.append(
                    Realisation(
                        config,
                        final,
                        motion,
                        stop.id if stop else None,
                        tuple(e.id for e, _ in chosen),
                    )
                )
