"""The ``paper-reference`` file: the published figures apo_kb is compared with.

These numbers are the paper's, typed in from its text, and are only ever shown
beside the counts apo_kb derives; no result is computed from them.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from apo_kb.models.common import Id, Model, RefTo
from apo_kb.models.envelope import Entry

__all__ = ["PaperCounts", "PaperGroup", "PaperReference", "PaperReferences"]

Count = Annotated[int, Field(ge=0)]
Sextuplet = Annotated[list[Annotated[int, Field(ge=0, le=3)]], Field(min_length=6, max_length=6)]


class PaperCounts(Model):
    """Counts published for one analysis."""

    states: Count | None = None
    """Number of contact states."""

    transitions: Count
    """Number of possible transitions."""

    vision: Count
    """Number of transitions that need visual information."""

    groups: Count | None = None
    """Number of groups the vision-needing transitions fall into."""


class PaperGroup(Model):
    """One group of Fig. 5, with its typical sextuplet change and an example pair."""

    letter: Annotated[str, Field(pattern=r"^[a-z]$")]
    """The figure's letter."""

    initial: Sextuplet
    """Typical initial sextuplet, as printed."""

    final: Sextuplet
    """Typical final sextuplet, as printed."""

    example_initial: Annotated[Id, RefTo("contact-configuration")]
    """Id of a contact-configuration in the catalogue realising the initial state."""

    example_final: Annotated[Id, RefTo("contact-configuration")]
    """Id of a contact-configuration realising the final state."""

    description: str
    """The group's typical situation, in words."""


class PaperReference(Entry):
    """The published figures of one paper."""

    citation: str
    """Full citation."""

    polyhedral: PaperCounts
    """Translation only, polyhedral objects."""

    extended: PaperCounts
    """Planar and cylindrical surfaces with one rotation."""

    groups: list[PaperGroup]
    """The groups of Fig. 5."""


class PaperReferences(Model):
    """The file that lists paper references."""

    schema_version: Literal[1]
    """Version of this file format."""

    kind: Literal["paper-reference"]
    """Always ``paper-reference``."""

    entries: list[PaperReference]
    """The references."""
