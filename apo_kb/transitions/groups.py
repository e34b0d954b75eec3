"""Transition groups: vision-needing transitions classified by what they observe.

The paper groups its 19 vision-needing transitions "in terms of the change of
the sextuplet" into six groups, Fig. 5 (a)–(f).  apo_kb's group key is the
part of the sextuplet change that decides the sensing strategy:

``(number of translational DOFs to observe, rotation type before, rotation type after)``

— the translational DOFs that go maintaining → constraining, and the rotation's
change (which says both whether the rotation is observed and, when it is not,
whether it was already constrained or stays free).  A group is named by the
letter of the Fig. 5 entry whose example transition has that key; a group with
no Fig. 5 entry gets a descriptive name of its own.

Example:
    >>> GroupKey(2, "maintaining", "constraining").name
    '2t-m-c'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from apo_kb.transitions.vision import VisionNeed

__all__ = ["GroupKey", "GroupNames", "group_key"]

_SHORT = {"maintaining": "m", "detaching": "d", "constraining": "c"}


class GroupKey(NamedTuple):
    """What a vision-needing transition observes, and its rotational context."""

    translations: int
    """Number of translational DOFs that go maintaining → constraining."""

    rotation_before: str | None
    """Rotation type in the initial state (None in the translation-only analysis)."""

    rotation_after: str | None
    """Rotation type in the final state (None in the translation-only analysis)."""

    @property
    def name(self) -> str:
        """A descriptive name, e.g. ``1t-c-c``: one translation observed, rotation constrained."""
        if self.rotation_before is None or self.rotation_after is None:
            return f"{self.translations}t"
        return f"{self.translations}t-{_SHORT[self.rotation_before]}-{_SHORT[self.rotation_after]}"


def group_key(need: VisionNeed) -> GroupKey | None:
    """The group key of a transition, or None when it needs no vision."""
    if not need.needs_vision:
        return None
    if not need.with_rotation:
        return GroupKey(len(need.observe_translation), None, None)
    return GroupKey(
        len(need.observe_translation), need.initial.rotation.kind, need.final.rotation.kind
    )


@dataclass(frozen=True)
class GroupNames:
    """Letters of the derived groups, from the paper's examples
    (:func:`apo_kb.facts.group_names` attaches them from the catalogue)."""

    letters: dict[GroupKey, str]
    """Group key → Fig. 5 letter."""

    def name(self, key: GroupKey | None) -> str | None:
        """The letter of ``key``, or its descriptive name when Fig. 5 has no such group."""
        if key is None:
            return None
        return self.letters.get(key, key.name)
