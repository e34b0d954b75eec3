"""The ``contact-states`` file: the ten translational contact states with examples."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from apo_kb.models.common import Model
from apo_kb.models.contact_configuration import Contact
from apo_kb.models.envelope import Entry

__all__ = ["ContactState", "ContactStates"]

Triplet = Annotated[list[Annotated[int, Field(ge=0, le=3)]], Field(min_length=3, max_length=3)]


class ContactState(Entry):
    """One translational contact state: its DOF triplet, its region, and an example."""

    triplet: Triplet
    """``[maintaining, detaching, constraining]`` DOFs; they sum to 3."""

    region: str
    """Name of the admissible region on the Gaussian sphere (e.g. ``hemisphere``)."""

    example: list[Contact]
    """Contacts of an example configuration in this state (checked by the engine)."""


class ContactStates(Model):
    """The file that lists the contact states."""

    schema_version: Literal[1]
    """Version of this file format."""

    kind: Literal["contact-states"]
    """Always ``contact-states``."""

    entries: list[ContactState]
    """The states."""
