"""Bit masks for the enumeration's set tests: elements, contact directions, subspaces.

Each element of a vocabulary is a bit of a configuration's mask and each distinct
contact direction a bit of a direction mask, so the rules' set tests (is every
slid-in direction held or kept?) are integer operations on whole arrays.

Example:
    >>> grown = Grown([3, 1])
    >>> grown.append(4), grown.values.tolist()
    (2, [3, 1, 4])
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.subspace import exact_row_space
from apo_kb.contact.vectors import exact_integer_rows
from apo_kb.tolerance import TOL
from apo_kb.transitions.enumeration import Config
from apo_kb.transitions.vocabulary import Vocabulary

__all__ = ["MASK_BITS", "Grown", "MaskIndex"]

IntArray = NDArray[np.int64]


MASK_BITS = 62
"""Elements and contact directions are bits of int64 masks: at most this many of each."""


@dataclass
class MaskIndex:
    """Configurations, elements and contact directions as bit masks, for the rules' set tests."""

    vocab: Vocabulary
    configs: list[Config]
    """Every configuration met, by number (the vocabulary's first)."""
    bit: dict[str, int]
    """Element id → its bit."""
    number: dict[int, int] = field(default_factory=dict)
    """Configuration mask → its number in :attr:`configs`."""
    directions: dict[tuple[float, ...], int] = field(default_factory=dict)
    """Contact direction (integer row, or rounded unit row) → its bit."""
    spans: dict[int, int] = field(default_factory=dict)
    """Mask of integer directions → number of the subspace they span."""
    subspaces: dict[tuple[tuple[Fraction, ...], ...], int] = field(default_factory=dict)
    """Subspace (its exact row echelon form) → its number."""
    elements: dict[str, tuple[bool, int]] = field(default_factory=dict)
    """Element id → whether its normals are exact, and their direction bits."""

    @classmethod
    def of(cls, vocab: Vocabulary, configs: list[Config]) -> MaskIndex:
        if len(vocab.elements) > MASK_BITS:
            raise ValueError(f"a vocabulary of more than {MASK_BITS} elements")
        index = cls(vocab, list(configs), {e.id: 1 << i for i, e in enumerate(vocab.elements)})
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
        if len(self.directions) > MASK_BITS:
            raise ValueError(f"more than {MASK_BITS} distinct contact directions")
        return bits

    def span(self, bits: int) -> int:
        """A number for the subspace that integer directions span: equal for equal subspaces."""
        if bits not in self.spans:
            rows = sorted(d for d, bit in self.directions.items() if bits >> bit & 1)
            form = exact_row_space(rows)
            self.spans[bits] = self.subspaces.setdefault(form, len(self.subspaces))
        return self.spans[bits]


class Grown:
    """An int64 array that grows by appending (its capacity doubles)."""

    def __init__(self, values: Iterable[int] = ()) -> None:
        self.array = np.fromiter(values, dtype=np.int64)
        self.size = len(self.array)

    def append(self, value: int) -> int:
        """Append one value; its position."""
        self.extend(np.array([value], dtype=np.int64))
        return self.size - 1

    def extend(self, values: IntArray) -> None:
        """Append values."""
        needed = self.size + len(values)
        if needed > len(self.array):
            grown = np.zeros(max(needed, 2 * len(self.array), 16), dtype=np.int64)
            grown[: self.size] = self.array[: self.size]
            self.array = grown
        self.array[self.size : needed] = values
        self.size = needed

    @property
    def values(self) -> IntArray:
        """The values appended so far."""
        return self.array[: self.size]
