"""The one base of every exception apo_kb raises on purpose.

A library user catches :class:`ApoKbError` for anything apo_kb reports about its input
or its outputs; anything else escaping is a bug.  The subclasses that existed before it
also stay :class:`ValueError`, so code that caught them as such keeps working.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from apo_kb.diagnostics import Diagnostic

__all__ = ["ApoKbError", "InvalidInputError"]


class ApoKbError(Exception):
    """Base of every error apo_kb raises for input it cannot use or output it cannot write."""


class InvalidInputError(ApoKbError, ValueError):
    """An input file or model has problems; :attr:`diagnostics` lists every one of them."""

    def __init__(self, what: str, diagnostics: Sequence[Diagnostic]) -> None:
        self.diagnostics: list[Diagnostic] = list(diagnostics)
        """Each problem, with file, line, column, code and JSON pointer."""
        first = f": {self.diagnostics[0]}" if self.diagnostics else ""
        more = len(self.diagnostics) - 1
        super().__init__(f"{what} has problems{first}" + (f" (and {more} more)" if more else ""))
