"""The result of an enumeration: realisations of transitions, kept as arrays.

:func:`apo_kb.transitions.enumerate.enumerate_transitions` finds every way one
operation (one motion) turns an initial configuration of contact elements into a
final one; :class:`Enumeration` holds them as columns (:class:`Realisations`) and
the distinct configuration pairs with what the vision rule observes in each
(:class:`Pairs`), and gives both as objects when asked (:attr:`Enumeration.realisations`,
:attr:`Enumeration.needs`).

Example:
    >>> str(MOTIONS[0]), str(MOTIONS[-1]), len(MOTIONS)
    ('translate (-1, -1, -1)', 'rotate -', 28)
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact import ContactAnalysis
from apo_kb.transitions.vision import VisionNeed
from apo_kb.transitions.vocabulary import Vocabulary

if TYPE_CHECKING:
    from apo_kb.transitions.enumerate import Rules

__all__ = [
    "DIRECTIONS",
    "MOTIONS",
    "Config",
    "Enumeration",
    "Motion",
    "Pairs",
    "Realisation",
    "Realisations",
    "StateKey",
    "state_key",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]
Config = frozenset[str]
StateKey = tuple[int, ...]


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


DIRECTIONS = np.array(
    [d for d in itertools.product((-1, 0, 1), repeat=3) if d != (0, 0, 0)], dtype=np.float64
)
"""The translations rule M may choose: every direction in ``{-1, 0, 1}^3`` but zero."""

MOTIONS: tuple[Motion, ...] = (
    *(Motion("translation", (int(d[0]), int(d[1]), int(d[2]))) for d in DIRECTIONS.tolist()),
    Motion("rotation", sense=1),
    Motion("rotation", sense=-1),
)
"""Every motion rule M may choose, numbered as in :attr:`Realisations.motion`."""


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


class Realisations(NamedTuple):
    """Every realisation of an enumeration as columns, one row per realisation, in the
    order the enumeration found them (configuration, then motion, then choice)."""

    initial: IntArray
    """Number of the initial configuration (:attr:`Enumeration.configurations` order)."""

    final: IntArray
    """Number of the final configuration."""

    motion: IntArray
    """Index of the motion in :data:`MOTIONS`."""

    stop: IntArray
    """Index of the stopping element in the vocabulary, or -1."""

    entries: IntArray
    """Bit mask of the slid-in elements (bit ``k``: the vocabulary's element ``k``)."""

    pair: IntArray
    """Index of the (initial, final) configuration pair in :attr:`Enumeration.pairs`."""


class Pairs(NamedTuple):
    """The distinct (initial, final) configuration pairs of the realisations, in the order
    first found, with what the vision rule observes in each."""

    initial: IntArray
    """Number of the initial configuration."""

    final: IntArray
    """Number of the final configuration."""

    translations: IntArray
    """``dim(L_initial ∩ K_final)``: translational DOFs to observe."""

    rotation: BoolArray
    """Whether the rotation goes maintaining → constraining."""


@dataclass(eq=False)
class Enumeration:
    """Every realisation found, with the analyses of the configurations involved.

    The realisations and pairs are kept as arrays (:attr:`columns`, :attr:`pairs`);
    :attr:`realisations` and :attr:`needs` give them as objects, made when first read.
    """

    vocabulary: Vocabulary
    """The elements combined."""

    rules: Rules
    """The rules applied."""

    configurations: list[Config]
    """Every configuration tried as the initial state, by number: the vocabulary's valid
    configurations, then any final configuration that is not one of them."""

    analyses: dict[Config, ContactAnalysis]
    """Analysis of each configuration (also of any final one outside the vocabulary's)."""

    states: IntArray
    """Per configuration: a number for its state (equal numbers, equal states)."""

    columns: Realisations
    """The realisations as arrays."""

    pairs: Pairs
    """The distinct configuration pairs as arrays."""

    _observed: list[FloatArray | VisionNeed] = field(repr=False)
    """Per pair: the basis of ``L_initial ∩ K_final`` shared by pairs of equal subspaces,
    or the whole vision rule where an analysis is not exact."""

    _basis_of: IntArray = field(repr=False)
    """Per pair: its entry in :attr:`_observed`."""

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

    def realisation(self, row: int) -> Realisation:
        """Realisation ``row`` of :attr:`columns` as an object."""
        return self._realisations([row])[0]

    @cached_property
    def realisations(self) -> list[Realisation]:
        """Every (configuration, motion, new contacts) the rules allow."""
        return self._realisations(range(len(self.columns.initial)))

    def _realisations(self, rows: Sequence[int] | range) -> list[Realisation]:
        ids, configs = [e.id for e in self.vocabulary.elements], self.configurations
        picked = np.asarray(rows, dtype=np.intp)
        c = self.columns
        columns = (c.initial, c.final, c.motion, c.stop, c.entries)
        return [
            Realisation(
                configs[initial],
                configs[final],
                MOTIONS[motion],
                ids[stop] if stop >= 0 else None,
                tuple([ids[k] for k in range(len(ids)) if entries >> k & 1]),
            )
            for initial, final, motion, stop, entries in zip(
                *(column[picked].tolist() for column in columns), strict=True
            )
        ]

    def need(self, pair: int) -> VisionNeed:
        """The vision rule applied to pair ``pair`` of :attr:`pairs`."""
        observed = self._observed[int(self._basis_of[pair])]
        if isinstance(observed, VisionNeed):
            return observed
        before = self.analyses[self.configurations[int(self.pairs.initial[pair])]]
        after = self.analyses[self.configurations[int(self.pairs.final[pair])]]
        rotation = bool(self.pairs.rotation[pair])
        return VisionNeed(before, after, observed, rotation, self.vocabulary.rotation)

    @cached_property
    def needs(self) -> Mapping[tuple[Config, Config], VisionNeed]:
        """Vision rule per (initial, final) configuration pair, in the order first found."""
        return _Needs(self)


class _Needs(Mapping[tuple[Config, Config], VisionNeed]):
    """:attr:`Enumeration.needs`: each pair's vision rule, made when first read."""

    def __init__(self, enumeration: Enumeration) -> None:
        self._enumeration = enumeration
        numbered, pairs = enumeration.configurations, enumeration.pairs
        self._index = {
            (numbered[i], numbered[f]): k
            for k, (i, f) in enumerate(
                zip(pairs.initial.tolist(), pairs.final.tolist(), strict=True)
            )
        }
        self._made: dict[int, VisionNeed] = {}

    def __getitem__(self, pair: tuple[Config, Config]) -> VisionNeed:
        k = self._index[pair]
        if k not in self._made:
            self._made[k] = self._enumeration.need(k)
        return self._made[k]

    def __iter__(self) -> Iterator[tuple[Config, Config]]:
        return iter(self._index)

    def __len__(self) -> int:
        return len(self._index)


def state_key(analysis: ContactAnalysis, rotation: bool) -> StateKey:
    """The sextuplet when the rotation is analysed, else the translational triplet."""
    return analysis.sextuplet if rotation else analysis.translation.triplet
