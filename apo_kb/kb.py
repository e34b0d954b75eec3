"""Load a catalogue folder into a :class:`KnowledgeBase`; resolve references by id.

Every ``*.yaml`` file below the folder is one envelope (``schema_version``,
``kind``, then the entries).  Files are loaded with positions, validated with the
model of their kind, and indexed by id per kind.  Problems become diagnostics;
loading never raises for bad input.

Example:
    >>> from pathlib import Path
    >>> kb = load_catalog(Path(__file__).parent.parent / "catalog")
    >>> sorted(kb.states)[:2]
    ['blind_hole', 'closed_slot']
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Generic, TypeVar

from pydantic import BaseModel

from apo_kb.diagnostics import Diagnostic
from apo_kb.models import ContactConfiguration
from apo_kb.models.contact_state import ContactState, ContactStates
from apo_kb.models.paper_reference import PaperReference, PaperReferences
from apo_kb.models.validation import did_you_mean, validate_document
from apo_kb.source import Document, SourceMap, load_file

__all__ = ["KINDS", "KnowledgeBase", "Located", "default_catalog", "load_catalog"]

KINDS: dict[str, type[BaseModel]] = {
    "contact-configuration": ContactConfiguration,
    "contact-states": ContactStates,
    "paper-reference": PaperReferences,
}
"""Every file kind, with its model."""

T = TypeVar("T")


@dataclass(frozen=True)
class Located(Generic[T]):
    """An entry with where it came from."""

    value: T
    """The validated entry."""

    source: SourceMap
    """Positions in its file."""

    pointer: str
    """JSON pointer of the entry inside its file ("" for single-entry files)."""

    def diagnostic(self, code: str, message: str, sub: str = "") -> Diagnostic:
        """An error at this entry (or at ``sub`` below it)."""
        return self.source.diagnostic(code, message, self.pointer + sub)


@dataclass
class KnowledgeBase:
    """The catalogue: entries by kind and id, and what was wrong with the files."""

    root: Path
    """The catalogue folder."""

    configurations: dict[str, Located[ContactConfiguration]] = field(default_factory=dict)
    """Contact configurations by id."""

    states: dict[str, Located[ContactState]] = field(default_factory=dict)
    """The contact states by id."""

    references: dict[str, Located[PaperReference]] = field(default_factory=dict)
    """Paper references by id."""

    diagnostics: list[Diagnostic] = field(default_factory=list)
    """Problems found while loading (the rules add theirs separately)."""

    documents: list[Document] = field(default_factory=list)
    """Every file loaded, in path order."""

    def configuration(
        self, ref: str, at: Located[Any], sub: str
    ) -> ContactConfiguration | Diagnostic:
        """Resolve a reference to a contact configuration, or a ``ref/unknown`` diagnostic."""
        if ref in self.configurations:
            return self.configurations[ref].value
        hint = did_you_mean(ref, list(self.configurations))
        return at.diagnostic("ref/unknown", f"no contact-configuration has id {ref!r}{hint}", sub)


def default_catalog() -> Path:
    """The bundled catalogue folder (``catalog/`` beside the package)."""
    return Path(__file__).resolve().parent.parent / "catalog"


def _display(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def load_catalog(root: Path) -> KnowledgeBase:
    """Load every YAML file below ``root``."""
    kb = KnowledgeBase(root)
    paths = sorted(root.rglob("*.yaml")) if root.is_dir() else [root]
    if not paths:
        kb.diagnostics.append(
            Diagnostic(str(root), 0, 0, "error", "catalog/empty", "no *.yaml file in the folder")
        )
    for path in paths:
        document = load_file(path, _display(path))
        kb.documents.append(document)
        kb.diagnostics.extend(document.diagnostics)
        if document.diagnostics:
            continue
        _index(kb, document)
    return kb


def _index(kb: KnowledgeBase, document: Document) -> None:
    data = document.data
    kind = data.get("kind") if isinstance(data, dict) else None
    if kind not in KINDS:
        hint = did_you_mean(str(kind), list(KINDS)) if isinstance(kind, str) else ""
        kb.diagnostics.append(
            document.source.diagnostic(
                "schema/unknown-kind",
                f"kind {kind!r} is not one of {', '.join(sorted(KINDS))}{hint}",
                "/kind" if isinstance(data, dict) and "kind" in data else "",
            )
        )
        return
    model, problems = validate_document(document, KINDS[kind])
    kb.diagnostics.extend(problems)
    if model is None:
        return
    src = document.source
    if isinstance(model, ContactConfiguration):
        if model.id is None:
            kb.diagnostics.append(
                src.diagnostic("ref/missing-id", "a catalogue configuration needs an 'id'", "")
            )
            return
        _add(kb, kb.configurations, model.id, Located(model, src, ""))
    elif isinstance(model, ContactStates):
        for i, state in enumerate(model.entries):
            _add(kb, kb.states, state.id, Located(state, src, f"/entries/{i}"))
    elif isinstance(model, PaperReferences):
        for i, ref in enumerate(model.entries):
            _add(kb, kb.references, ref.id, Located(ref, src, f"/entries/{i}"))


def _add(kb: KnowledgeBase, table: dict[str, Located[Any]], key: str, item: Located[Any]) -> None:
    if key in table:
        first = table[key]
        line = first.source.position(first.pointer)[0]
        kb.diagnostics.append(
            item.diagnostic(
                "ref/duplicate-id",
                f"id {key!r} is already used in {first.source.path} (line {line})",
                "/id",
            )
        )
        return
    table[key] = item
