"""The one base of every exception apo_kb raises on purpose.

A library user catches :class:`ApoKbError` for anything apo_kb reports about its input
or its outputs; anything else escaping is a bug.  The subclasses that existed before it
also stay :class:`ValueError`, so code that caught them as such keeps working.
"""

from __future__ import annotations

__all__ = ["ApoKbError"]


class ApoKbError(Exception):
    """Base of every error apo_kb raises for input it cannot use or output it cannot write."""
