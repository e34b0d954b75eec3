"""The contact states an object passes through on its way in, from the scene as assembled.

The manipulated object (with what it carries) is moved back against the approach
direction and its contacts derived (:mod:`apo_kb.derivation.contacts`) a little beyond
the end of each final contact's stretch along the approach and where it has cleared each
object it touches, and at :data:`STEPS` even steps up to the farthest of these.
Consecutive positions with the same DOF sextuplet, translational subspaces and kind of
rotation are one contact state.  A contact state shorter than one step and not ending
where a final contact does may be missed.

Example (the bundled block held against its wall, lifted back off it):
    >>> import apo_kb
    >>> from apo_kb.derivation.contacts import scene_parts
    >>> scene = apo_kb.load_catalog().scenes["wall_cell"].value
    >>> found = approach_states(scene_parts(scene, "block"), np.array([0.0, 0.0, -1.0]), 0.2)
    >>> [(round(s.back_mm, 6), s.analysis.sextuplet) for s in found]
    [(78.4, (3, 0, 0, 1, 0, 0)), (0.0, (2, 1, 0, 0, 0, 1))]
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from apo_kb.derivation.contacts import (
    ContactDerivationError,
    DerivedContacts,
    SceneParts,
    derive_contacts,
)
from apo_kb.models.contact_configuration import ContactConfiguration, CylinderContact, FaceContact
from apo_kb.tolerance import TOL

if TYPE_CHECKING:
    from apo_kb.contact import ContactAnalysis

__all__ = ["STEPS", "DerivedState", "analysed", "approach_states", "stretches"]

FloatArray = NDArray[np.float64]

STEPS = 16
"""Even steps along the way back at which the contacts are derived, besides the ends of
the final contacts' stretches."""


@dataclass(frozen=True)
class DerivedState:
    """One contact state on the way in."""

    back_mm: float
    """How far back along the approach the object was when this state was derived (the
    nearest such position to the assembled one)."""

    contacts: DerivedContacts
    """Its contacts."""

    analysis: ContactAnalysis
    """Its DOF sextuplet and subspaces."""


def analysed(configuration: ContactConfiguration) -> ContactAnalysis:
    """The DOF sextuplet and subspaces of a derived configuration.

    Raises:
        ContactDerivationError: the configuration is degenerate (it cannot be, from
            checked meshes; the message names the problem if it is).
    """
    from apo_kb.contact import analyse
    from apo_kb.contact_sets import contact_set_of

    contacts, problems = contact_set_of(configuration)
    if contacts is None or problems:
        raise ContactDerivationError(
            "the derived contacts cannot be analysed: " + "; ".join(p.message for p in problems)
        )
    return analyse(contacts)


def approach_states(
    parts: SceneParts, direction: FloatArray, tolerance: float
) -> list[DerivedState]:
    """The contact states from the farthest position back to the assembled one."""
    final = derive_contacts(parts, tolerance_mm=tolerance)
    ahead = max(float((m.vertices @ direction).max()) for m in parts.moving.values())
    cleared = [
        ahead - float((parts.environment[p].vertices @ direction).min())
        for p in set(final.partners)
    ]
    stops = {s + 2 * tolerance for s in [*stretches(final, direction), *cleared]}
    farthest = max(stops, default=2 * tolerance)
    stops |= {farthest * k / STEPS for k in range(1, STEPS)}
    states = [DerivedState(0.0, final, analysed(final.configuration))]
    for back in sorted(stops):
        try:
            found = derive_contacts(parts.moved(-back * direction), tolerance_mm=tolerance)
        except ContactDerivationError as error:
            raise ContactDerivationError(
                f"moved {back:.6g} mm back against the approach: {error}; is the approach "
                "the direction the object moves in to be assembled?"
            ) from error
        states.append(DerivedState(back, found, analysed(found.configuration)))
    merged: list[DerivedState] = []
    for state in reversed(states):  # farthest back first
        if merged and same_state(merged[-1].analysis, state.analysis):
            merged[-1] = state  # keep the position nearest the assembled one
            continue
        merged.append(state)
    return merged


def stretches(found: DerivedContacts, direction: FloatArray) -> list[float]:
    """How far each face or cylinder contact reaches along ``direction``."""
    out = []
    for contact in found.configuration.contacts:
        if isinstance(contact, FaceContact):
            out.append(float(np.ptp(np.asarray(contact.polygon) @ direction)))
        elif isinstance(contact, CylinderContact):
            axis = np.asarray(contact.cylinder.axis)
            out.append(abs(float(axis @ direction)) * contact.cylinder.length)
    return out


def same_state(a: ContactAnalysis, b: ContactAnalysis) -> bool:
    """The same sextuplet, translational subspaces and kind of rotation."""
    if a.sextuplet != b.sextuplet or a.rotation.kind != b.rotation.kind:
        return False
    ta, tb = a.translation, b.translation
    for x, y in (
        (ta.maintaining, tb.maintaining),
        (ta.detaching, tb.detaching),
        (ta.constraining, tb.constraining),
    ):
        if np.abs(_projector(x) - _projector(y)).max() > math.sin(math.radians(TOL.facing_deg)):
            return False
    return True


def _projector(basis: FloatArray) -> FloatArray:
    """The orthogonal projector onto the span of an orthonormal basis (rows)."""
    rows = np.asarray(basis, dtype=np.float64).reshape(-1, 3)
    return rows.T @ rows
