"""Facts derived from the catalogue, computed once per knowledge base and shared by the
rules, the planner, the CLI and the docs (issue 11, step 2).

* :func:`analysis` — a contact configuration's analysis (its sextuplet and subspaces);
* :func:`task_need` — the vision rule applied to a task model's transition;
* :func:`paper_reference` — the catalogue's (first) paper reference;
* :func:`group_names` — the Fig. 5 letters of the derived groups, attached by classifying
  the paper's example pairs (:func:`classify_paper_groups`).  The letters are thus
  attached by the engine's own analysis of the paper's situations, not typed next to a
  key.

They are kept in one typed cache on the knowledge base (:class:`Facts`), so that
``contact/`` and ``transitions/`` compute on values and never read the catalogue.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from apo_kb.contact import ContactAnalysis, analyse
from apo_kb.contact_sets import contact_set_of
from apo_kb.diagnostics import Diagnostic
from apo_kb.kb import KnowledgeBase, Located
from apo_kb.models.paper_reference import PaperGroup, PaperReference
from apo_kb.transitions.groups import GroupKey, GroupNames, group_key
from apo_kb.transitions.vision import VisionNeed, classify

__all__ = [
    "Facts",
    "analysis",
    "classify_paper_groups",
    "group_names",
    "paper_reference",
    "task_need",
]


@dataclass
class Facts:
    """What has been derived from one knowledge base so far."""

    analyses: dict[str, ContactAnalysis | None] = field(default_factory=dict)
    """Configuration id → its analysis (None when unknown or degenerate)."""

    needs: dict[str, VisionNeed | None] = field(default_factory=dict)
    """Task model id → the vision rule applied to its transition (None when the task
    model is unknown or its configurations cannot be analysed)."""

    groups: GroupNames | None = None
    """The Fig. 5 letters, once classified."""


_KEY = "facts"
"""Where a knowledge base keeps its :class:`Facts` (in its ``cache``)."""


def _facts(kb: KnowledgeBase) -> Facts:
    found = kb.cache.get(_KEY)
    if not isinstance(found, Facts):
        found = Facts()
        kb.cache[_KEY] = found
    return found


def analysis(kb: KnowledgeBase, ref: str) -> ContactAnalysis | None:
    """The analysis of catalogue configuration ``ref`` (None if unknown or degenerate)."""
    cache = _facts(kb).analyses
    if ref not in cache:
        located = kb.configurations.get(ref)
        contacts = contact_set_of(located.value, located.source)[0] if located else None
        cache[ref] = analyse(contacts) if contacts is not None else None
    return cache[ref]


def task_need(kb: KnowledgeBase, task_id: str) -> VisionNeed | None:
    """The vision rule applied to a task model's transition (None if the task model is
    unknown or its configurations cannot be analysed)."""
    cache = _facts(kb).needs
    if task_id not in cache:
        task = kb.task_models.get(task_id)
        need = None
        if task is not None:
            initial = analysis(kb, task.value.transition.initial)
            final = analysis(kb, task.value.transition.final)
            if initial is not None and final is not None:
                need = classify(initial, final)
        cache[task_id] = need
    return cache[task_id]


def paper_reference(kb: KnowledgeBase) -> Located[PaperReference] | None:
    """The catalogue's first paper reference, or None."""
    return next(iter(kb.references.values()), None)


def classify_paper_groups(
    kb: KnowledgeBase, ref: Located[PaperReference]
) -> tuple[GroupNames, list[Diagnostic]]:
    """Classify every Fig. 5 example pair; report pairs that do not match their group."""
    letters: dict[GroupKey, str] = {}
    found: list[Diagnostic] = []
    for index, group in enumerate(ref.value.groups):
        initial = analysis(kb, group.example_initial)
        final = analysis(kb, group.example_final)
        if initial is None or final is None:
            continue  # unknown or degenerate: other rules report both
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
    return GroupNames(letters), found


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
    """Letters from the catalogue's paper reference (none when it has none)."""
    f = _facts(kb)
    if f.groups is None:
        ref = paper_reference(kb)
        f.groups = classify_paper_groups(kb, ref)[0] if ref is not None else GroupNames({})
    return f.groups
