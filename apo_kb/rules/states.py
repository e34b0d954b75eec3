"""Rules on the contact states: each example gives its declared triplet and region."""

from __future__ import annotations

from apo_kb.contact import TRIPLETS, analyse, region_name
from apo_kb.contact_sets import contact_set_of
from apo_kb.diagnostics import Diagnostic
from apo_kb.kb import KnowledgeBase
from apo_kb.models import ContactConfiguration
from apo_kb.rules.registry import rule


@rule("states-match-examples", "state/mismatch", "geometry/zero-vector")
def states_match_examples(kb: KnowledgeBase) -> list[Diagnostic]:
    """Each contact state's example, analysed by the engine, has the declared triplet and region."""
    found: list[Diagnostic] = []
    for state in kb.states.values():
        entry = state.value
        config = ContactConfiguration(
            schema_version=1, kind="contact-configuration", contacts=entry.example
        )
        contacts, problems = contact_set_of(config)
        if contacts is None:
            found.extend(
                state.diagnostic(
                    p.code, p.message, "/example" + p.pointer.removeprefix("/contacts")
                )
                for p in problems
            )
            continue
        derived = analyse(contacts).translation.triplet
        declared = tuple(entry.triplet)
        if derived != declared:
            found.append(
                state.diagnostic(
                    "state/mismatch",
                    f"the example gives triplet {list(derived)}, not the declared {entry.triplet}",
                    "/triplet",
                )
            )
        elif sum(declared) == 3 and entry.region != region_name(derived):
            found.append(
                state.diagnostic(
                    "state/mismatch",
                    f"triplet {entry.triplet} has region {region_name(derived)!r}, "
                    f"not {entry.region!r}",
                    "/region",
                )
            )
    return found


@rule("states-complete", "state/missing", "state/duplicate")
def states_complete(kb: KnowledgeBase) -> list[Diagnostic]:
    """The catalogue lists each of the ten triplets exactly once (when it lists states at all)."""
    if not kb.states:
        return []
    found = []
    seen: dict[tuple[int, ...], str] = {}
    for state in kb.states.values():
        key = tuple(state.value.triplet)
        if key in seen:
            found.append(
                state.diagnostic(
                    "state/duplicate",
                    f"triplet {list(key)} is already state {seen[key]!r}",
                    "/triplet",
                )
            )
        seen[key] = state.value.id
    first = next(iter(kb.states.values()))
    for triplet in TRIPLETS:
        if triplet not in seen:
            found.append(
                first.source.diagnostic(
                    "state/missing",
                    f"no entry for triplet {list(triplet)} ({region_name(triplet)})",
                    "/entries",
                )
            )
    return found
