"""Face contacts as point contacts: planar polygons and the three cylindrical cases.

A planar face contact contributes the vertices of its contact polygon, each
with the face normal.  A cylindrical contact contributes points around the
contacted arc, at both ends of the contact along the axis, with radial normals
(DESIGN.md section 1, the paper's Fig. 4):

* ``none``: no contact, no points;
* ``full``: the whole circle, sampled every 45 degrees;
* ``half``: half of the circle, centred on the direction ``towards``.  With
  ``arc="closed"`` the half circle includes its end points (directions
  ``towards`` ± 90°), so the translation perpendicular to both the axis and
  ``towards`` is constraining: triplet ``(1, 1, 1)`` for a lone contact.  With
  ``arc="open"`` (the default) it is an arc strictly shorter than a half
  circle, sampled at its centre and ±45°, so both perpendicular translations
  are detaching: ``(1, 2, 0)``, which is how the paper describes half contact.
  Any arc shorter than 180° has this same cone.

Sampled directions are kept as unnormalised integer combinations of the axis
frame (``u``, ``u + v``, ...), so axis-aligned cylinders keep exact normals.

Example:
    >>> import numpy as np
    >>> pts, nrm = cylinder_contacts([0, 0, 0], [0, 0, 1], 5.0, 10.0, "full")
    >>> len(pts)
    16
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from apo_kb.contact.vectors import DegenerateGeometryError, as_directions, as_points
from apo_kb.tolerance import TOL

__all__ = ["CylinderCase", "CylinderSurface", "HalfArc", "cylinder_contacts", "face_contacts"]

FloatArray = NDArray[np.float64]
CylinderCase = Literal["none", "half", "full"]
HalfArc = Literal["open", "closed"]
CylinderSurface = Literal["hole", "shaft"]

_FULL = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))
_HALF = {"closed": ((1, 0), (1, 1), (1, -1), (0, 1), (0, -1)), "open": ((1, 0), (1, 1), (1, -1))}


def face_contacts(normal: ArrayLike, polygon: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Point contacts of a planar face contact: the polygon's vertices with the face normal.

    Raises:
        DegenerateGeometryError: when the normal is zero or not finite, the
            polygon has fewer than three vertices, two consecutive vertices
            coincide, the vertices are collinear, or they do not lie in one
            plane perpendicular to the normal.
    """
    n = as_directions(_one(normal), "normal")[0]
    vertices = as_points(polygon, "polygon")
    if len(vertices) < 3:
        raise DegenerateGeometryError(
            f"a contact polygon needs at least 3 vertices, got {len(vertices)}",
            code="collinear",
            field="polygon",
        )
    size = float(np.ptp(vertices, axis=0).max())
    steps = np.linalg.norm(vertices - np.roll(vertices, 1, axis=0), axis=1)
    if size == 0.0 or (steps <= TOL.length * size).any():
        index = int(np.argmax(steps <= TOL.length * max(size, 1.0)))
        raise DegenerateGeometryError(
            f"polygon vertex {index} coincides with the vertex before it",
            index,
            code="coincident-points",
            field="polygon",
        )
    unit = n / np.linalg.norm(n)
    offsets = (vertices - vertices[0]) @ unit
    off_plane = np.abs(offsets) > TOL.planarity * size
    if off_plane.any():
        index = int(np.argmax(off_plane))
        raise DegenerateGeometryError(
            f"polygon vertex {index} is {abs(offsets[index]):.6g} off the plane through vertex 0 "
            "perpendicular to the face normal",
            index,
            code="non-planar",
            field="polygon",
        )
    spread = np.cross(vertices - vertices[0], np.roll(vertices, -1, axis=0) - vertices[0])
    if np.linalg.norm(spread.sum(axis=0)) <= TOL.planarity * size * size:
        raise DegenerateGeometryError(
            "the polygon's vertices are collinear: it has no area",
            code="collinear",
            field="polygon",
        )
    return vertices, np.tile(n, (len(vertices), 1))


def cylinder_contacts(
    axis_point: ArrayLike,
    axis: ArrayLike,
    radius: float,
    length: float,
    case: CylinderCase,
    towards: ArrayLike | None = None,
    *,
    arc: HalfArc = "open",
    surface: CylinderSurface = "hole",
) -> tuple[FloatArray, FloatArray]:
    """Point contacts of a cylindrical face contact.

    Args:
        axis_point: A point on the cylinder's axis, at one end of the contact.
        axis: Axis direction; the contact runs ``length`` along it from ``axis_point``.
        radius: Cylinder radius, > 0.
        length: Contact length along the axis, >= 0 (0: one circle of points).
        case: ``none``, ``half`` or ``full`` (the paper's three cases).
        towards: For ``half``: the direction, from the axis, of the middle of
            the contacted half.  Its component along the axis is ignored.
        arc: For ``half``: ``closed`` (end points included) or ``open``.
        surface: ``hole`` when the environment surrounds the manipulated
            object's cylinder (normals point to the axis), ``shaft`` when the
            manipulated object surrounds the environment's (normals point away).

    Raises:
        DegenerateGeometryError: zero or non-finite axis, non-positive or
            non-finite radius, negative length, or ``half`` without a
            ``towards`` that has a component perpendicular to the axis.
    """
    centre = as_points(_one(axis_point), "axis_point")[0]
    a = as_directions(_one(axis), "axis")[0]
    if not np.isfinite(radius) or radius <= 0:
        raise DegenerateGeometryError(
            f"cylinder radius must be positive, got {radius}", code="bad-size", field="radius"
        )
    if not np.isfinite(length) or length < 0:
        raise DegenerateGeometryError(
            f"contact length must be >= 0, got {length}", code="bad-size", field="length"
        )
    if case == "none":
        return np.zeros((0, 3)), np.zeros((0, 3))
    if case == "half":
        if towards is None:
            raise DegenerateGeometryError(
                "a half cylinder contact needs 'towards'", code="zero-vector", field="towards"
            )
        t = as_directions(_one(towards), "towards")[0]
        u = t * (a @ a) - a * (t @ a)  # component perpendicular to the axis, scaled by |a|^2
        if np.linalg.norm(u) <= TOL.zero * np.linalg.norm(t) * (a @ a):
            raise DegenerateGeometryError(
                "'towards' is parallel to the cylinder axis", code="parallel", field="towards"
            )
        pairs = _HALF[arc]
    else:
        u = _perpendicular(a)
        pairs = _FULL
    v = np.cross(a, u)
    v = v * (np.abs(u).max() / np.abs(v).max())  # same scale as u, integer when a, u are
    directions = np.array([cu * u + cv * v for cu, cv in pairs], dtype=np.float64)
    unit = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    stations = [centre] if length == 0 else [centre, centre + length * a / np.linalg.norm(a)]
    points = np.concatenate([station + radius * unit for station in stations])
    sign = -1.0 if surface == "hole" else 1.0
    normals = np.tile(sign * directions, (len(stations), 1))
    return points, normals


def _one(vector: ArrayLike | None) -> FloatArray:
    return np.asarray(vector, dtype=np.float64).reshape(1, 3)


def _perpendicular(a: FloatArray) -> FloatArray:
    """A vector perpendicular to ``a``: the cross product with the axis it is least aligned to."""
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(a)))] = 1.0
    return np.cross(a, axis)
