"""Rules on the paper reference: each Fig. 5 group's example pair is what it claims."""

from __future__ import annotations

from apo_kb.diagnostics import Diagnostic
from apo_kb.facts import classify_paper_groups
from apo_kb.kb import KnowledgeBase
from apo_kb.rules.registry import rule


@rule("paper-groups-match", "paper/group-mismatch", "paper/group-ambiguous")
def paper_groups_match(kb: KnowledgeBase) -> list[Diagnostic]:
    """Each Fig. 5 example pair gives the printed sextuplets and needs vision, and no two
    groups' examples fall into the same derived group."""
    return [d for ref in kb.references.values() for d in classify_paper_groups(kb, ref)[1]]
