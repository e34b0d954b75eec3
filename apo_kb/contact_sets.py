"""Load ``contact-configuration`` files into checked contact sets, with diagnostics.

The pipeline is: YAML with positions (:mod:`apo_kb.source`) → model validation
(:mod:`apo_kb.models`) → expansion of every face contact into point contacts,
where degenerate geometry becomes a ``geometry/*`` diagnostic pointing at the
offending value → a :class:`~apo_kb.contact.ContactSet` ready for analysis.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import TypeAdapter, ValidationError

from apo_kb.contact import (
    ContactSet,
    DegenerateGeometryError,
    cylinder_contacts,
    face_contacts,
)
from apo_kb.contact.vectors import as_directions
from apo_kb.diagnostics import Diagnostic
from apo_kb.limits import LIMITS
from apo_kb.models.contact_configuration import (
    Contact,
    ContactConfiguration,
    CylinderContact,
    FaceContact,
    PointContact,
)
from apo_kb.models.validation import validate_document
from apo_kb.source import SourceMap, load_file, load_text

__all__ = [
    "LoadedConfiguration",
    "contact_set_of",
    "expand_contact",
    "load_configuration",
    "load_configuration_text",
]


@dataclass
class LoadedConfiguration:
    """A contact-configuration file after loading: the model, its contacts, and findings."""

    path: str
    """The file as the user named it."""

    model: ContactConfiguration | None = None
    """The validated model, or None when the file did not validate."""

    contacts: ContactSet | None = None
    """The expanded, checked point contacts, or None on any error."""

    diagnostics: list[Diagnostic] = field(default_factory=list)
    """Every problem found, in file order."""


def expand_contact(contact: PointContact | FaceContact | CylinderContact) -> tuple[Any, Any]:
    """Point contacts ``(points, normals)`` of one contact entry.

    Raises:
        DegenerateGeometryError: on degenerate geometry.
    """
    if isinstance(contact, PointContact):
        single = ContactSet.from_arrays([contact.point], [contact.normal])
        return single.points, single.normals
    if isinstance(contact, FaceContact):
        return face_contacts(contact.normal, contact.polygon)
    c = contact.cylinder
    return cylinder_contacts(
        c.axis_point,
        c.axis,
        c.radius,
        c.length,
        c.contact,
        c.towards,
        arc=c.arc,
        surface=c.surface,
    )


def contact_set_of(
    model: ContactConfiguration, source: SourceMap | None = None
) -> tuple[ContactSet | None, list[Diagnostic]]:
    """Expand and check every contact of ``model``; all problems become diagnostics."""
    source = source or SourceMap("<model>")
    diagnostics: list[Diagnostic] = []
    points: list[Any] = []
    normals: list[Any] = []
    for index, contact in enumerate(model.contacts):
        try:
            p, n = expand_contact(contact)
        except DegenerateGeometryError as error:
            diagnostics.append(_geometry(source, error, f"/contacts/{index}", contact))
            continue
        points.append(p)
        normals.append(n)
    try:
        as_directions([model.rotation_axis], "rotation_axis")
    except DegenerateGeometryError as error:
        message = str(error).replace("rotation_axis 0 ", "rotation_axis ")
        diagnostics.append(source.diagnostic(f"geometry/{error.code}", message, "/rotation_axis"))
    count = sum(len(p) for p in points)
    if count > LIMITS.point_contacts:
        message = (
            f"the contacts expand to {count:,} point contacts; the limit is "
            f"{LIMITS.point_contacts} (the analysis is cubic in their number)"
        )
        diagnostics.append(source.diagnostic("limit/contacts", message, "/contacts"))
    if diagnostics:
        return None, diagnostics
    contacts = ContactSet.from_arrays(
        np.concatenate(points) if points else np.zeros((0, 3)),
        np.concatenate(normals) if normals else np.zeros((0, 3)),
        model.rotation_axis,
        model.reference_point,
    )
    return contacts, []


def _geometry(
    source: SourceMap, error: DegenerateGeometryError, base: str, contact: object
) -> Diagnostic:
    pointer = base
    if isinstance(contact, CylinderContact):
        pointer += "/cylinder"
    if error.field:
        pointer += f"/{error.field}"
        if error.field == "polygon" and error.index is not None:
            pointer += f"/{error.index}"
    message = str(error)
    if error.field != "polygon":  # a single vector: its index 0 says nothing
        message = message.replace(f"{error.field} 0 ", f"{error.field} ")
    return source.diagnostic(f"geometry/{error.code}", message, pointer)


def _geometry_of_valid_contacts(document: Any) -> list[Diagnostic]:
    """Geometry findings for the contacts that validate, when the file as a whole does not."""
    data = document.data
    raw = data.get("contacts") if isinstance(data, dict) else None
    if not isinstance(raw, list):
        return []
    found = []
    for index, item in enumerate(raw):
        try:
            contact = _CONTACT.validate_python(item)
        except ValidationError:
            continue  # already reported by model validation
        try:
            expand_contact(contact)
        except DegenerateGeometryError as error:
            found.append(_geometry(document.source, error, f"/contacts/{index}", contact))
    return found


_CONTACT: TypeAdapter[PointContact | FaceContact | CylinderContact] = TypeAdapter(Contact)


def _finish(path: str, document: Any) -> LoadedConfiguration:
    loaded = LoadedConfiguration(path, diagnostics=list(document.diagnostics))
    if loaded.diagnostics:
        return loaded
    model, problems = validate_document(document, ContactConfiguration)
    loaded.diagnostics.extend(problems)
    if model is None:
        loaded.diagnostics.extend(_geometry_of_valid_contacts(document))
        loaded.diagnostics.sort(key=lambda d: (d.line, d.column))
        return loaded
    loaded.model = model
    loaded.contacts, problems = contact_set_of(model, document.source)
    loaded.diagnostics.extend(problems)
    return loaded


def load_configuration(path: Path | str, display: str | None = None) -> LoadedConfiguration:
    """Load and check one contact-configuration file; never raises for bad input."""
    name = display if display is not None else str(path)
    return _finish(name, load_file(path, name))


def load_configuration_text(text: str, path: str = "<string>") -> LoadedConfiguration:
    """:func:`load_configuration` for YAML text."""
    return _finish(path, load_text(text, path))
