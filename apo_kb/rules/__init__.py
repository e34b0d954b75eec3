"""Cross-entry checks of the catalogue, in an explicit registry.

Each rule has an id, the diagnostic codes it may emit, and a docstring; it is a
function of the loaded :class:`~apo_kb.kb.KnowledgeBase` that returns
diagnostics.  :func:`check` runs every rule.  Rules run after loading, so a
problem is reported when the catalogue is validated, never later when an entry
is first used.
"""

from __future__ import annotations

from apo_kb.diagnostics import Diagnostic
from apo_kb.kb import KnowledgeBase
from apo_kb.rules import configurations as _configurations  # noqa: F401  (registers its rules)
from apo_kb.rules import fits as _fits  # noqa: F401
from apo_kb.rules import instances as _instances  # noqa: F401
from apo_kb.rules import paper as _paper  # noqa: F401
from apo_kb.rules import references as _references  # noqa: F401
from apo_kb.rules import sensing as _sensing  # noqa: F401
from apo_kb.rules import states as _states  # noqa: F401
from apo_kb.rules.registry import RULES, Rule, rule

__all__ = ["RULES", "Rule", "check", "rule"]


def check(kb: KnowledgeBase) -> list[Diagnostic]:
    """Run every registered rule on ``kb``; diagnostics in rule order."""
    found: list[Diagnostic] = []
    for registered in RULES.values():
        found.extend(registered.function(kb))
    return found
