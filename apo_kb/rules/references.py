"""Rule: every reference by id resolves, with "did you mean" on a miss."""

from __future__ import annotations

from apo_kb.diagnostics import Diagnostic, did_you_mean
from apo_kb.kb import KnowledgeBase
from apo_kb.models.common import RefTo
from apo_kb.models.walk import marked_values
from apo_kb.rules.registry import rule


@rule("references-resolve", "ref/unknown")
def references_resolve(kb: KnowledgeBase) -> list[Diagnostic]:
    """Every field that refers to another entry by id names an existing entry of that kind."""
    found = []
    for table in kb.entries.values():
        for located in table.values():
            for pointer, ref, mark in marked_values(located.value, RefTo):
                target = kb.table(mark.kind)
                if ref not in target:
                    hint = did_you_mean(ref, list(target))
                    found.append(
                        located.diagnostic(
                            "ref/unknown", f"no {mark.kind} has id {ref!r}{hint}", pointer
                        )
                    )
    return found
