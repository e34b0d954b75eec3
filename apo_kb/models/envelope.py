"""The envelope shared by catalogue files: ``schema_version``, ``kind``, then entries."""

from __future__ import annotations

from typing import Literal

from apo_kb.models.common import Id, Model

__all__ = ["Entry"]


class Entry(Model):
    """Fields every catalogue entry has."""

    id: Id
    """Unique snake_case id within its kind; other entries refer to it by this id."""

    title: str | None = None
    """One line for humans."""

    description: str | None = None
    """A paragraph for humans (shown in the HTML catalogue)."""


SchemaVersion = Literal[1]
