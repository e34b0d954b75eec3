"""The paper's Fig. 5 groups, resolved against the catalogue's example configurations.

Each Fig. 5 entry names an example pair of contact configurations.  Classifying
that pair gives its group key (:mod:`apo_kb.transitions.groups`); the key is
then named by the entry's letter.  The letters are thus attached by the
engine's own analysis of the paper's situations, not typed next to a key.
"""

from __future__ import annotations

from dataclasses import dataclass

from apo_kb.configuration import analyse_configuration
from apo_kb.contact import ContactAnalysis
from apo_kb.diagnostics import Diagnostic
from apo_kb.kb import KnowledgeBase, Located
from apo_kb.models.paper_reference import PaperGroup, PaperReference
from apo_kb.transitions.groups import GroupKey, group_key
from apo_kb.transitions.vision import VisionNeed, classify

__all__ = ["GroupNames", "classify_paper_groups", "group_names"]


@dataclass(frozen=True)
class GroupNames:
    """Letters of the derived groups, from the paper's examples."""

    letters: dict[GroupKey, str]
    """Group key → Fig. 5 letter."""

    examples: dict[str, VisionNeed]
    """Letter → the vision rule applied to its example pair."""

    def name(self, key: GroupKey | None) -> str | None:
        """The letter of ``key``, or its descriptive name when Fig. 5 has no such group."""
        if key is None:
            return None
        return self.letters.get(key, key.name)


def _analysis(kb: KnowledgeBase, target: str) -> ContactAnalysis | None:
    """None when the configuration is unknown or degenerate (other rules report both)."""
    return analyse_configuration(kb, target)


def classify_paper_groups(
    kb: KnowledgeBase, ref: Located[PaperReference]
) -> tuple[GroupNames, list[Diagnostic]]:
    """Classify every Fig. 5 example pair; report pairs that do not match their group."""
    letters: dict[GroupKey, str] = {}
    examples: dict[str, VisionNeed] = {}
    found: list[Diagnostic] = []
    for index, group in enumerate(ref.value.groups):
        initial = _analysis(kb, group.example_initial)
        final = _analysis(kb, group.example_final)
        if initial is None or final is None:
            continue
        need = classify(initial, final)
        problem = _mismatch(group, need)
        if problem:
            found.append(ref.diagnostic("paper/group-mismatch", problem, f"/groups/{index}"))
            continue
        key = group_key(need)
        assert key is not None  # _mismatch checked that vision is needed
        if key in letters:
            found.append(
                ref.diagnostic(
                    "paper/group-ambiguous",
                    f"group ({group.letter}) has the same derived group {key.name} as "
                    f"({letters[key]})",
                    f"/groups/{index}",
                )
            )
            continue
        letters[key] = group.letter
        examples[group.letter] = need
    return GroupNames(letters, examples), found


def _mismatch(group: PaperGroup, need: VisionNeed) -> str:
    got_i, got_f = list(need.initial.sextuplet), list(need.final.sextuplet)
    if got_i != group.initial or got_f != group.final:
        return (
            f"group ({group.letter}): the examples give {got_i} -> {got_f}, "
            f"the paper prints {group.initial} -> {group.final}"
        )
    if not need.needs_vision:
        return f"group ({group.letter}): the example transition needs no vision"
    return ""


def group_names(kb: KnowledgeBase) -> GroupNames:
    """Letters from the first paper reference of the catalogue (none when it has none), cached."""
    if "group_names" not in kb.cache:
        names = GroupNames({}, {})
        for ref in kb.references.values():
            names = classify_paper_groups(kb, ref)[0]
            break
        kb.cache["group_names"] = names
    cached: GroupNames = kb.cache["group_names"]
    return cached
