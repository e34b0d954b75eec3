"""The registry of cross-entry rules."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from apo_kb.diagnostics import CODES, Diagnostic
from apo_kb.kb import KnowledgeBase

__all__ = ["RULES", "Rule", "rule"]

RuleFunction = Callable[[KnowledgeBase], list[Diagnostic]]


@dataclass(frozen=True)
class Rule:
    """One registered rule."""

    id: str
    """Stable rule id, e.g. ``states-match-examples``."""

    codes: tuple[str, ...]
    """The diagnostic codes the rule may emit."""

    function: RuleFunction
    """The check."""

    @property
    def doc(self) -> str:
        """What the rule checks (the function's docstring)."""
        return (self.function.__doc__ or "").strip()


RULES: dict[str, Rule] = {}
"""Every rule, in registration order."""


def rule(rule_id: str, *codes: str) -> Callable[[RuleFunction], RuleFunction]:
    """Register a rule function under ``rule_id``.

    Raises:
        ValueError: when the id is taken or a code is not registered.
    """

    def register(function: RuleFunction) -> RuleFunction:
        if rule_id in RULES:
            raise ValueError(f"rule {rule_id!r} registered twice")
        unknown = [c for c in codes if c not in CODES]
        if unknown:
            raise ValueError(f"rule {rule_id!r} uses unregistered codes {unknown}")
        RULES[rule_id] = Rule(rule_id, codes, function)
        return function

    return register
