"""Contact analysis of one configuration: the sextuplet with its subspaces.

Example:
    >>> import numpy as np
    >>> contacts = ContactSet.from_arrays([[0, 0, 0]], [[0, 0, 1]])
    >>> analyse(contacts).sextuplet
    (2, 1, 0, 1, 0, 0)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from apo_kb.contact.cone import TranslationAnalysis, analyse_checked_normals
from apo_kb.contact.rotation import RotationAnalysis, analyse_rotation
from apo_kb.contact.vectors import DegenerateGeometryError, as_directions, as_points

__all__ = ["ContactAnalysis", "ContactSet", "analyse"]

FloatArray = NDArray[np.float64]
Sextuplet = tuple[int, int, int, int, int, int]


@dataclass(frozen=True, eq=False)
class ContactSet:
    """Point contacts between the manipulated object and its environment, checked.

    Build it with :meth:`from_arrays`, which rejects degenerate geometry.
    """

    points: FloatArray
    """``(k, 3)`` contact points."""

    normals: FloatArray
    """``(k, 3)`` environment normals, pointing towards the manipulated object."""

    rotation_axis: FloatArray
    """Axis of the one allowed rotation (default vertical)."""

    reference_point: FloatArray
    """The manipulated object's reference point, on the rotation axis."""

    @classmethod
    def from_arrays(
        cls,
        points: ArrayLike,
        normals: ArrayLike,
        rotation_axis: ArrayLike = (0.0, 0.0, 1.0),
        reference_point: ArrayLike = (0.0, 0.0, 0.0),
    ) -> ContactSet:
        """Check and build a contact set.

        Raises:
            DegenerateGeometryError: non-finite points, zero or non-finite
                normals or axis, or different numbers of points and normals.
        """
        p = as_points(points)
        n = as_directions(normals)
        if len(p) != len(n):
            raise DegenerateGeometryError(f"{len(p)} points but {len(n)} normals")
        axis = as_directions(np.asarray(rotation_axis, dtype=np.float64).reshape(1, 3), "axis")
        ref = as_points(np.asarray(reference_point, dtype=np.float64).reshape(1, 3), "reference")
        return cls(p, n, axis[0], ref[0])

    def __len__(self) -> int:
        return len(self.points)


@dataclass(frozen=True, eq=False)
class ContactAnalysis:
    """The DOF sextuplet of a contact state, with the translational subspaces."""

    translation: TranslationAnalysis
    """Translational triplet, subspaces and region."""

    rotation: RotationAnalysis
    """Rotational triplet about the configuration's axis."""

    @property
    def sextuplet(self) -> Sextuplet:
        """The translational triplet followed by the rotational one."""
        t, r = self.translation.triplet, self.rotation.triplet
        return (t[0], t[1], t[2], r[0], r[1], r[2])

    @property
    def exact(self) -> bool:
        """Whether every decision was made in exact arithmetic."""
        return self.translation.exact and self.rotation.exact

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (the ``apo-kb analyse`` record)."""
        t = self.translation
        return {
            "translation": {
                "triplet": list(t.triplet),
                "region": t.region,
                "maintaining": _rows(t.maintaining),
                "detaching": _rows(t.detaching),
                "constraining": _rows(t.constraining),
            },
            "rotation": {"triplet": list(self.rotation.triplet), "kind": self.rotation.kind},
            "sextuplet": list(self.sextuplet),
            "exact": self.exact,
        }


def _rows(basis: FloatArray) -> list[list[float]]:
    return [[float(round(x, 15)) + 0.0 for x in row] for row in basis]


def analyse(contacts: ContactSet) -> ContactAnalysis:
    """Compute the sextuplet and the subspaces of a checked contact set."""
    translation = analyse_checked_normals(contacts.normals)
    rotation = analyse_rotation(
        contacts.points,
        contacts.normals,
        contacts.rotation_axis,
        contacts.reference_point,
        translation.working_normals if translation.exact else None,
    )
    return ContactAnalysis(translation, rotation)
