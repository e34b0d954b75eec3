"""A part's surfaces from its mesh: the planar faces and the cylinders that contacts form on.

A mesh is split along its creases: neighbouring triangles whose normals differ by at most
:attr:`~apo_kb.tolerance.Tolerance.coplanar_deg` lie in one planar face; a patch joined by
edges of at most :attr:`~apo_kb.tolerance.Tolerance.smooth_deg` whose normals are all
perpendicular to one axis, and whose vertices lie on one circle about it, is a cylinder
(a tessellated peg, hole or bore).  Everything else (a sphere, a free-form patch) is left
out and counted, so the caller can say so.  Parametric shapes go through the same meshes
(:mod:`apo_kb.sensor_geometry.scene`), so a part gives the same surfaces whichever way it
is written.

Example:
    >>> import trimesh
    >>> s = part_surfaces(trimesh.creation.cylinder(radius=5, height=40, sections=48), "peg")
    >>> len(s.planes), len(s.cylinders), round(s.cylinders[0].radius, 6), s.cylinders[0].convex
    (2, 1, 5.0, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from apo_kb.exceptions import ApoKbError
from apo_kb.tolerance import TOL

__all__ = [
    "CylindricalFace",
    "MeshDefectError",
    "PlanarFace",
    "Surfaces",
    "check_mesh",
    "part_surfaces",
]

FloatArray = NDArray[np.float64]


class MeshDefectError(ApoKbError, ValueError):
    """A mesh whose surfaces cannot be trusted for contacts (open, inverted, duplicated)."""


@dataclass(frozen=True)
class PlanarFace:
    """A planar face of a part: coplanar neighbouring triangles."""

    normal: FloatArray
    """Outward unit normal."""

    offset: float
    """``normal · x`` for every point ``x`` of the plane."""

    triangles: FloatArray
    """Its triangles, shape (k, 3, 3), in the task frame."""

    owner: str
    """Id of the scene object it belongs to."""

    def moved(self, shift: FloatArray) -> PlanarFace:
        """The face translated by ``shift``."""
        return replace(
            self, offset=self.offset + float(self.normal @ shift), triangles=self.triangles + shift
        )


@dataclass(frozen=True)
class CylindricalFace:
    """A cylindrical face of a part (whole, or an arc of it)."""

    point: FloatArray
    """The point of the axis where the face starts."""

    axis: FloatArray
    """Unit axis; the face runs ``length`` along it from :attr:`point`."""

    radius: float
    """Radius."""

    length: float
    """Extent along the axis."""

    convex: bool
    """True for a shaft's face (normals point away from the axis), False for a hole's or a
    bore's (normals point towards it)."""

    start: FloatArray
    """Unit vector perpendicular to the axis where the face's arc starts."""

    span: float
    """Angle of the arc counterclockwise about :attr:`axis` from :attr:`start`, radians;
    ``2 pi`` for a whole cylinder."""

    owner: str
    """Id of the scene object it belongs to."""

    @property
    def full(self) -> bool:
        """Whether the face goes all round."""
        return self.span >= 2 * math.pi

    def moved(self, shift: FloatArray) -> CylindricalFace:
        """The face translated by ``shift``."""
        return replace(self, point=self.point + shift)

    def covers(self, directions: FloatArray) -> NDArray[np.bool_]:
        """Which unit directions perpendicular to the axis point into the face's arc."""
        if self.full:
            return np.ones(len(directions), dtype=bool)
        other = np.cross(self.axis, self.start)
        angle = np.mod(np.arctan2(directions @ other, directions @ self.start), 2 * math.pi)
        return np.asarray(angle <= self.span + math.radians(TOL.facing_deg), dtype=bool)


@dataclass(frozen=True)
class Surfaces:
    """The planar and cylindrical faces of one part, and what was left out."""

    planes: tuple[PlanarFace, ...]
    """Planar faces (the cylinders' facets are not among them)."""

    cylinders: tuple[CylindricalFace, ...]
    """Cylindrical faces."""

    other_triangles: int
    """Triangles of curved patches that are not cylinders (left out of the contacts)."""

    def moved(self, shift: FloatArray) -> Surfaces:
        """The surfaces translated by ``shift``."""
        return Surfaces(
            tuple(p.moved(shift) for p in self.planes),
            tuple(c.moved(shift) for c in self.cylinders),
            self.other_triangles,
        )

    def __add__(self, other: Surfaces) -> Surfaces:
        return Surfaces(
            self.planes + other.planes,
            self.cylinders + other.cylinders,
            self.other_triangles + other.other_triangles,
        )


def check_mesh(mesh: trimesh.Trimesh, name: str) -> None:
    """Refuse a mesh whose faces do not bound a solid with outward normals.

    Raises:
        MeshDefectError: an open mesh (edges with one face), inconsistent winding, inward
            normals (a negative volume), repeated triangles or zero-area triangles.
    """
    faces = np.asarray(mesh.faces)
    unique = np.unique(np.sort(faces, axis=1), axis=0)
    if len(unique) < len(faces):
        raise MeshDefectError(
            f"mesh of {name!r} repeats {len(faces) - len(unique)} of its {len(faces)} "
            "triangles: a doubled face has no one outside; remove the duplicates"
        )
    areas = np.asarray(mesh.area_faces)
    scale = float(np.ptp(mesh.vertices, axis=0).max()) if len(mesh.vertices) else 0.0
    if scale == 0.0 or (areas <= (TOL.length * scale) ** 2).any():
        raise MeshDefectError(
            f"mesh of {name!r} has {int((areas <= (TOL.length * scale) ** 2).sum())} "
            "triangles of zero area (coincident or collinear vertices)"
        )
    if not mesh.is_watertight:
        open_edges = int(
            (np.bincount(mesh.edges_unique_inverse, minlength=len(mesh.edges_unique)) == 1).sum()
        )
        raise MeshDefectError(
            f"mesh of {name!r} is open ({open_edges} edges belong to one triangle): its "
            "inside is undefined, so no contact is derived from it; close the mesh"
        )
    if not mesh.is_winding_consistent:
        raise MeshDefectError(
            f"mesh of {name!r} has triangles wound against their neighbours: its normals "
            "do not all point outwards; fix the winding (trimesh: mesh.fix_normals())"
        )
    if mesh.volume <= 0:
        raise MeshDefectError(
            f"mesh of {name!r} has its normals pointing inwards (volume {mesh.volume:.6g} "
            "mm³): invert its faces (trimesh: mesh.invert())"
        )


def part_surfaces(mesh: trimesh.Trimesh, name: str) -> Surfaces:
    """The planar and cylindrical faces of a checked mesh (:func:`check_mesh`), in the
    mesh's frame."""
    normals = np.asarray(mesh.face_normals, dtype=np.float64)
    pairs = np.asarray(mesh.face_adjacency)
    angles = np.asarray(mesh.face_adjacency_angles, dtype=np.float64)
    n = len(mesh.faces)
    flat = angles <= math.radians(TOL.coplanar_deg)
    smooth = angles <= math.radians(TOL.smooth_deg)
    plane_of = _components(n, pairs[flat])
    patch_of = _components(n, pairs[smooth])
    curved = np.zeros(n, dtype=bool)
    curved[pairs[smooth & ~flat].ravel()] = True  # a face beside a smooth, non-flat edge
    cylinders: list[CylindricalFace] = []
    in_cylinder = np.zeros(n, dtype=bool)
    other = 0
    for patch in np.unique(patch_of[curved]):
        faces = np.flatnonzero(patch_of == patch)
        found = _cylinder(mesh, faces, plane_of, name)
        if found is None:
            other += int(curved[faces].sum())
            continue
        cylinder, members = found
        cylinders.append(cylinder)
        in_cylinder[members] = True
    triangles = np.asarray(mesh.triangles, dtype=np.float64)
    planes = []
    for label in np.unique(plane_of[~in_cylinder]):
        faces = np.flatnonzero((plane_of == label) & ~in_cylinder)
        if curved[faces].all() and len(faces) < 3:
            continue  # a lone facet of a curved patch that is not a cylinder
        weights = np.asarray(mesh.area_faces)[faces]
        normal = (normals[faces] * weights[:, None]).sum(axis=0)
        normal /= np.linalg.norm(normal)
        offset = float(np.mean(triangles[faces].reshape(-1, 3) @ normal))
        planes.append(PlanarFace(normal, offset, triangles[faces], name))
    return Surfaces(tuple(planes), tuple(cylinders), other)


def _components(n: int, edges: NDArray[np.int64]) -> NDArray[np.int64]:
    """The connected component of each of ``n`` faces through ``edges`` (pairs)."""
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    return np.asarray(labels, dtype=np.int64)


def _cylinder(
    mesh: trimesh.Trimesh, faces: NDArray[np.int64], plane_of: NDArray[np.int64], name: str
) -> tuple[CylindricalFace, NDArray[np.int64]] | None:
    """The cylinder that a smooth patch is, and its faces, or None.  A planar face joined
    to the patch tangentially (a flat beside a fillet) is dropped, largest first, up to
    three times, before the patch is given up."""
    areas = np.asarray(mesh.area_faces)
    for _ in range(4):
        fitted = _fit(mesh, faces)
        if fitted is not None:
            return replace(fitted, owner=name), faces
        labels = np.unique(plane_of[faces])
        if len(labels) < 4:
            return None
        sizes = np.array([areas[faces[plane_of[faces] == lab]].sum() for lab in labels])
        faces = faces[plane_of[faces] != labels[int(np.argmax(sizes))]]
    return None


def _fit(mesh: trimesh.Trimesh, faces: NDArray[np.int64]) -> CylindricalFace | None:
    """Fit a cylinder to the faces: axis from their normals, circle from their vertices."""
    normals = np.asarray(mesh.face_normals, dtype=np.float64)[faces]
    weights = np.asarray(mesh.area_faces)[faces]
    scatter = (normals * weights[:, None]).T @ normals
    _, vectors = np.linalg.eigh(scatter)
    axis = vectors[:, 0]
    if np.abs(normals @ axis).max() > TOL.cylinder_fit:
        return None
    u = vectors[:, 1]
    v = np.cross(axis, u)
    corners = np.unique(np.asarray(mesh.faces)[faces].ravel())
    points = np.asarray(mesh.vertices, dtype=np.float64)[corners]
    x, y, h = points @ u, points @ v, points @ axis
    design = np.column_stack([2 * x, 2 * y, np.ones_like(x)])
    (cx, cy, c), *_ = np.linalg.lstsq(design, x * x + y * y, rcond=None)
    radius_sq = c + cx * cx + cy * cy
    if radius_sq <= 0:
        return None
    radius = math.sqrt(radius_sq)
    if np.abs(np.hypot(x - cx, y - cy) - radius).max() > TOL.cylinder_fit * radius:
        return None
    centroids = np.asarray(mesh.triangles_center)[faces]
    radial = centroids - (cx * u + cy * v) - np.outer(centroids @ axis, axis)
    outward = float(np.sum(np.einsum("ij,ij->i", normals, radial) * weights))
    start, span = _arc(np.arctan2(y - cy, x - cx))
    direction = math.cos(start) * u + math.sin(start) * v
    base = cx * u + cy * v + h.min() * axis
    return CylindricalFace(
        base, axis, radius, float(np.ptp(h)), outward > 0, direction, span, owner=""
    )


def _arc(angles: FloatArray) -> tuple[float, float]:
    """Start and span (radians, counterclockwise) of the arc the angles cover: the whole
    circle when no gap between neighbouring angles exceeds a smooth edge's angle."""
    ordered = np.sort(np.mod(angles, 2 * math.pi))
    gaps = np.diff(np.append(ordered, ordered[0] + 2 * math.pi))
    widest = int(np.argmax(gaps))
    if gaps[widest] <= math.radians(TOL.smooth_deg) + math.radians(TOL.facing_deg):
        return 0.0, 2 * math.pi
    start = ordered[(widest + 1) % len(ordered)]
    return float(start), float(2 * math.pi - gaps[widest])
