"""Choices of new contacts for one motion (rules S and X), and their arrays.

A motion from a configuration reaches some elements as *stops* (a negative rate)
and others as *entries* (sliding in, every rate zero).  Which sets of them one
operation may establish depends only on how many there are and which share a
surface (:func:`shape_of`); :func:`choice_order` lists those choices in a fixed
order, and :class:`Choices` holds chosen contacts of many motions as bit masks.

Example:
    >>> from apo_kb.transitions.enumerate import RULE_SETS
    >>> list(choice_order(RULE_SETS["physical"], (-1,), (0, 1)))
    [(-1, (0,)), (-1, (1,)), (-1, (0, 1)), (0, ())]
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

from apo_kb.transitions.vocabulary import Element

if TYPE_CHECKING:
    from apo_kb.transitions.enumerate import Rules

__all__ = [
    "MAX_CHOICES",
    "Block",
    "Candidate",
    "Choices",
    "Shape",
    "choice_order",
    "one_per_surface",
    "shape_of",
]

IntArray = NDArray[np.int64]


class Candidate(NamedTuple):
    """An element one motion reaches: it stops the motion or slides into contact."""

    element: Element
    number: int
    """The element's position in the vocabulary (its bit)."""
    replaces: int
    """Mask of the configuration's elements it supersedes."""
    keys: int
    """Bits of its contact directions."""


class Choices(NamedTuple):
    """Choices of new contacts (rules S and X), one per row."""

    initial: IntArray
    """Number of the initial configuration."""
    motion: IntArray
    """Number of the motion in :data:`MOTIONS`."""
    stop: IntArray
    """The stopping element's number, or -1."""
    entries: IntArray
    """Mask of the slid-in elements."""
    added: IntArray
    """Mask of every new element."""
    replaced: IntArray
    """Mask of the initial elements the new ones supersede."""
    keys: IntArray
    """Bits of the slid-in elements' contact directions."""
    sequence: IntArray
    """Position in the order configuration, motion, choice."""


Block = tuple[int, int, int, list[Candidate]]
"""One motion from one configuration: its sequence number, the configuration's number,
the motion's, and its candidates (the stops, then the entries)."""

MAX_CHOICES = 1 << 20
"""At most this many choices per motion (a choice's sequence number is block and choice)."""


Shape = tuple[tuple[int, ...], tuple[int, ...]]
"""Per stop and per entry of a motion, the surface code that :func:`shape_of` gives."""


def shape_of(stops: list[Candidate], entries: list[Candidate]) -> Shape:
    """What decides a motion's choices: per entry, the position of the first entry on its
    surface; per stop, that of the first entry on the stop's surface (-1: none)."""
    tags = [c.element.exclusive for c in entries]
    first = {t: k for k, t in reversed(list(enumerate(tags))) if t is not None}
    return (
        tuple(
            -1 if c.element.exclusive is None else first.get(c.element.exclusive, -1) for c in stops
        ),
        tuple(k if t is None else first[t] for k, t in enumerate(tags)),
    )


def choice_order(
    rules: Rules, stop_surfaces: tuple[int, ...], entry_surfaces: tuple[int, ...]
) -> Iterator[tuple[int, tuple[int, ...]]]:
    """The (stop, slid-in entries) choices rules S and X allow, in a fixed order, as
    positions (stop -1: none).  An entry's surface is the position of the first entry on
    it; a stop's, that of the first entry on its surface (-1: no entry shares it).

    Without a stop: every non-empty set of entries with at most one per surface
    (rule X), by size and then in the order of the entries.  Then each stop
    alone, or with entries when the rule set allows both.
    """
    for stop in [-1, *range(len(stop_surfaces))] if rules.max_stops >= 1 else [-1]:
        if stop >= 0 and not rules.stop_with_entries:
            if rules.max_new is None or rules.max_new >= 1:
                yield stop, ()
            continue
        taken = stop_surfaces[stop] if stop >= 0 else -1
        free = [k for k, surface in enumerate(entry_surfaces) if taken < 0 or surface != taken]
        combos = one_per_surface(entry_surfaces, free)
        combos.sort()
        combos.sort(key=len)  # stable: by size, then in the order of the entries
        for chosen in combos:
            size = len(chosen) + (stop >= 0)
            if size == 0 or (rules.max_new is not None and size > rules.max_new):
                continue
            yield stop, chosen


def one_per_surface(surfaces: tuple[int, ...], indices: list[int]) -> list[tuple[int, ...]]:
    """Every subset of ``indices`` with at most one entry per surface (rule X)."""
    members: dict[int, list[int]] = {}
    for i in indices:
        members.setdefault(surfaces[i], []).append(i)
    options = [[(), *((i,) for i in group)] for group in members.values()]
    return [tuple(sorted(itertools.chain(*combo))) for combo in itertools.product(*options)]
