"""Contact elements: the face contacts an enumeration may combine.

A *vocabulary* is the finite set of face contacts that the manipulated object
can have with its environment in an enumeration.  Each element is a real face
contact, expanded into point contacts by :mod:`apo_kb.contact.elements`, so
every state of the enumeration is analysed by the same engine as a user's
configuration file.

Two vocabularies reproduce the paper's two analyses (docs/transitions.md):

* :func:`polyhedral_vocabulary`: the six faces of a block, environment normals
  along ±x, ±y, ±z (translation only; Ikeuchi and Suehiro's polyhedral case).
* :func:`extended_vocabulary`: the object of the paper's Fig. 4, a block with
  a cylindrical peg below it whose axis is the vertical rotation axis; the six
  block faces plus the cylinder's contact cases none, half (towards ±x or ±y)
  and full.

Example:
    >>> vocab = extended_vocabulary()
    >>> [e.id for e in vocab.elements][:3]
    ['face_px', 'face_nx', 'face_py']
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact import ContactSet, cylinder_contacts, face_contacts
from apo_kb.contact.elements import HalfArc

__all__ = ["Element", "Vocabulary", "extended_vocabulary", "polyhedral_vocabulary"]

FloatArray = NDArray[np.float64]

_AXES = {
    "px": (1, 0, 0),
    "nx": (-1, 0, 0),
    "py": (0, 1, 0),
    "ny": (0, -1, 0),
    "pz": (0, 0, 1),
    "nz": (0, 0, -1),
}


@dataclass(frozen=True, eq=False)
class Element:
    """One face contact the manipulated object can have."""

    id: str
    """Short id, e.g. ``face_px`` (environment normal +x) or ``cyl_full``."""

    description: str
    """What the contact is, in words."""

    points: FloatArray
    """Point contacts of the element: points (rows)."""

    normals: FloatArray
    """Point contacts of the element: environment normals (rows)."""

    exclusive: str | None = None
    """Elements sharing this tag are states of one surface: at most one at a time."""

    supersedes: frozenset[str] = frozenset()
    """Elements this one contains (a full cylinder contains each half)."""

    revolution: bool = False
    """A surface of revolution about the rotation axis: rotation carries it onto itself."""


@dataclass(frozen=True, eq=False)
class Vocabulary:
    """The elements an enumeration combines, and the rotation they are analysed with."""

    name: str
    """``polyhedral`` or ``extended``."""

    elements: tuple[Element, ...]
    """The elements, in a fixed order."""

    rotation: bool
    """Whether the one rotation about the vertical axis is part of the analysis."""

    rotation_axis: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    """Axis of the rotation (vertical)."""

    reference_point: FloatArray = field(default_factory=lambda: np.zeros(3))
    """The object's reference point (the block's centre, on the peg's axis)."""

    @cached_property
    def by_id(self) -> dict[str, Element]:
        """Elements by id."""
        return {e.id: e for e in self.elements}

    def contact_set(self, ids: frozenset[str]) -> ContactSet:
        """Point contacts of a configuration (a set of element ids)."""
        chosen = [self.by_id[i] for i in sorted(ids)]
        points = [e.points for e in chosen] or [np.zeros((0, 3))]
        normals = [e.normals for e in chosen] or [np.zeros((0, 3))]
        return ContactSet.from_arrays(
            np.concatenate(points),
            np.concatenate(normals),
            self.rotation_axis,
            self.reference_point,
        )


def _block_faces(half: float = 1.0) -> list[Element]:
    """The six faces of a cube of half-size ``half`` centred on the reference point."""
    elements = []
    for name, normal in _AXES.items():
        n = np.array(normal, dtype=np.float64)
        axis = int(np.argmax(np.abs(n)))
        u, v = (np.eye(3)[i] for i in range(3) if i != axis)
        centre = -half * n  # the object's face touching an environment face of normal n
        polygon = [
            centre + half * (su * u + sv * v) for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1))
        ]
        points, normals = face_contacts(n, polygon)
        side = {"p": "+", "n": "-"}[name[0]] + name[1]
        elements.append(
            Element(
                f"face_{name}",
                f"block face on an environment face of normal {side}",
                points,
                normals,
            )
        )
    return elements


def polyhedral_vocabulary() -> Vocabulary:
    """The six faces of a block; translation only."""
    return Vocabulary("polyhedral", tuple(_block_faces()), rotation=False)


def _half_faces(faces: list[Element], half: float = 1.0) -> list[Element]:
    """Each side face of the block also touching only on one half (a face overhanging a ledge):
    off the rotation axis, such a contact detaches the rotation instead of constraining it."""
    result: list[Element] = []
    for face in faces:
        n = face.normals[0]
        if abs(n[2]) > 0:
            continue  # a top or bottom face: rotation keeps it either way
        tangent = np.cross([0.0, 0.0, 1.0], n)
        halves = []
        for sign, label in ((1.0, "a"), (-1.0, "b")):
            centre = -half * n
            polygon = [
                centre + t * tangent + z * np.array([0.0, 0, 1])
                for t, z in ((0, -half), (sign * half, -half), (sign * half, half), (0, half))
            ]
            points, normals = face_contacts(n, polygon)
            halves.append(
                Element(
                    f"{face.id}_half_{label}",
                    f"{face.description}, one half only",
                    points,
                    normals,
                    exclusive=face.id,
                )
            )
        result.append(replace(face, exclusive=face.id, supersedes=frozenset(h.id for h in halves)))
        result += halves
    return result


def extended_vocabulary(arc: HalfArc = "open", *, rich: bool = False) -> Vocabulary:
    """Block faces plus the contact cases of a vertical peg on the rotation axis (Fig. 4).

    Args:
        arc: How half contact of the cylinder is modelled (see
            :func:`apo_kb.contact.cylinder_contacts`); ``open`` is the paper's reading.
        rich: Also let each side face touch on one half only (a sensitivity study of the
            vocabulary: such contacts detach the rotation, a state the default cannot reach).
    """
    elements = _block_faces()
    if rich:
        vertical = [f for f in elements if abs(f.normals[0][2]) > 0]
        elements = [*vertical, *_half_faces(elements)]
    base, axis, radius, length = [0.0, 0.0, -3.0], [0.0, 0.0, 1.0], 0.5, 2.0
    halves = []
    for name in ("px", "nx", "py", "ny"):
        points, normals = cylinder_contacts(
            base, axis, radius, length, "half", _AXES[name], arc=arc
        )
        halves.append(
            Element(
                f"cyl_half_{name}",
                f"peg touching half of its hole, on the {name} side",
                points,
                normals,
                exclusive="cylinder",
                revolution=True,
            )
        )
    points, normals = cylinder_contacts(base, axis, radius, length, "full")
    full = Element(
        "cyl_full",
        "peg in a hole, touching all round",
        points,
        normals,
        exclusive="cylinder",
        supersedes=frozenset(h.id for h in halves),
        revolution=True,
    )
    return Vocabulary(
        "extended-rich" if rich else "extended", (*elements, *halves, full), rotation=True
    )
