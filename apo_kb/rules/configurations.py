"""Rules on contact configurations: the geometry that ``analyse`` checks, checked at load."""

from __future__ import annotations

from apo_kb.contact_sets import contact_set_of
from apo_kb.diagnostics import CODES, Diagnostic
from apo_kb.kb import KnowledgeBase
from apo_kb.rules.registry import rule

_GEOMETRY_CODES = (*(c for c in CODES if c.startswith("geometry/")), "limit/contacts")


@rule("configurations-geometry", *_GEOMETRY_CODES)
def configurations_geometry(kb: KnowledgeBase) -> list[Diagnostic]:
    """Every catalogue contact configuration expands into valid point contacts (no zero or
    parallel vectors, planar polygons with area, positive sizes, at most the point-contact
    limit): what ``apo-kb analyse`` rejects, ``validate`` rejects too."""
    found: list[Diagnostic] = []
    for located in kb.configurations.values():
        found += contact_set_of(located.value, located.source)[1]
    return found
