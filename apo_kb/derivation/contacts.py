"""The contact configuration of a scene's object, derived from the shapes and meshes.

The manipulated object (with what it carries) touches every other object of the scene but
the robots where two of their surfaces face each other within the gap tolerance:

* **planar**: two planar faces with opposite normals; the contact is the convex hull of
  each piece of their overlap, on the object's face (a face touched on half its width
  gives that half);
* **cylindrical**: a shaft's face in a hole's (or a bore round a shaft) with parallel axes
  and radii within the tolerance, over the length both cover; ``full`` when the arcs
  both cover go all round or more than half round (which constrains the same), ``half``
  otherwise (open below a half circle, closed at it);
* **line**: a shaft's face on a planar face, axis parallel to it; the segment where they
  touch becomes two point contacts.

Edge-on-face and vertex-on-face touches (a gear tooth's tip on a flank) are not derived.
Objects whose volumes overlap deeper than the tolerance are refused: such a scene
cannot be assembled as posed, and the contacts would be wrong.

Example:
    >>> from apo_kb.models.scene import Scene
    >>> scene = Scene.model_validate({"id": "cell", "objects": [
    ...     {"id": "hole", "role": "part", "pose": {"position_mm": [0, 0, -10]},
    ...      "shape": {"type": "annulus", "inner_radius_mm": 5.05, "outer_radius_mm": 20,
    ...                "height_mm": 20}},
    ...     {"id": "peg", "role": "part", "pose": {"position_mm": [0, 0, 5]},
    ...      "shape": {"type": "cylinder", "radius_mm": 5, "height_mm": 20}}]})
    >>> found = derive_contacts(scene, "peg")
    >>> [c.cylinder.contact for c in found.configuration.contacts], found.gaps_mm
    (['full'], [0.05])
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely
import trimesh
from numpy.typing import NDArray

from apo_kb.derivation.surfaces import (
    CylindricalFace,
    MeshDefectError,
    PlanarFace,
    Surfaces,
    check_mesh,
    part_surfaces,
)
from apo_kb.exceptions import ApoKbError
from apo_kb.models.contact_configuration import (
    Contact,
    ContactConfiguration,
    CylinderContact,
    CylinderSpec,
    FaceContact,
    PointContact,
)
from apo_kb.models.scene import Scene
from apo_kb.tolerance import TOL

__all__ = [
    "ContactDerivationError",
    "DerivedContacts",
    "SceneParts",
    "derive_contacts",
    "scene_parts",
]

FloatArray = NDArray[np.float64]

_DIGITS = 6
"""Decimals kept in a derived configuration's coordinates (a micrometre's thousandth):
typed-looking values that the contact analysis reads as exact decimals."""


class ContactDerivationError(ApoKbError, ValueError):
    """Contacts cannot be derived: an unknown object, a defective mesh, or parts that
    interpenetrate."""


@dataclass(frozen=True)
class SceneParts:
    """The manipulated side and the environment of a scene, as meshes and surfaces."""

    moving: dict[str, trimesh.Trimesh]
    """The object and what it carries, by id, in the task frame."""

    environment: dict[str, trimesh.Trimesh]
    """Every other object but the robots, by id."""

    moving_surfaces: Surfaces
    """Surfaces of :attr:`moving`."""

    environment_surfaces: Surfaces
    """Surfaces of :attr:`environment`."""

    origin: FloatArray
    """The object's origin (its pose's position), the default reference point."""

    holders: dict[str, trimesh.Trimesh] = field(default_factory=dict)
    """Robots whose bounding boxes meet the moving objects' (the gripper holding them),
    which move with them, by id."""

    def moved(self, shift: FloatArray) -> SceneParts:
        """The parts with the moving side translated by ``shift``."""
        moving = {}
        for name, mesh in self.moving.items():
            copy = mesh.copy()
            copy.apply_translation(shift)
            moving[name] = copy
        return SceneParts(
            moving,
            self.environment,
            self.moving_surfaces.moved(shift),
            self.environment_surfaces,
            self.origin + shift,
            self.holders,
        )


@dataclass(frozen=True)
class DerivedContacts:
    """A derived contact configuration and what was found on the way."""

    configuration: ContactConfiguration
    """The configuration, ready for ``analyse`` and the catalogue."""

    gaps_mm: list[float]
    """Each contact's gap (its clearance), in the order of the contacts."""

    partners: list[str]
    """The environment object of each contact, in the same order."""

    tolerance_mm: float
    """The gap tolerance they were derived with."""

    notes: list[str] = field(default_factory=list)
    """What was left out (curved patches that are not cylinders)."""

    def to_dict(self) -> dict[str, Any]:
        """What ``apo-kb contacts --format json`` prints (with the analysis)."""
        return {
            "configuration": self.configuration.model_dump(mode="json", exclude_defaults=True),
            "gaps_mm": self.gaps_mm,
            "partners": self.partners,
            "tolerance_mm": self.tolerance_mm,
            "notes": self.notes,
        }


def scene_parts(
    scene: Scene, object_id: str, carries: Sequence[str] = (), folder: Path | None = None
) -> SceneParts:
    """Split a scene into the manipulated object (and what it carries) and its environment
    (every other object but the robots), as checked meshes and their surfaces.

    Raises:
        ContactDerivationError: an unknown object, a robot named as the object, or a mesh
            that is open, inverted or repeats triangles.
    """
    from apo_kb.sensor_geometry.scene import SceneGeometry, SceneGeometryError

    ids = [o.id for o in scene.objects]
    for name in (object_id, *carries):
        if name not in ids:
            raise ContactDerivationError(
                f"scene {scene.id!r} has no object {name!r} (it has {', '.join(ids)})"
            )
    roles = {o.id: o.role for o in scene.objects}
    if roles[object_id] == "robot":
        raise ContactDerivationError(f"{object_id!r} is a robot; name the object it holds")
    try:
        meshes = SceneGeometry(scene, folder).meshes
    except SceneGeometryError as error:
        raise ContactDerivationError(str(error)) from error
    moving_ids = [object_id, *(c for c in carries if c != object_id)]
    moving = {name: meshes[name] for name in moving_ids}
    environment = {
        o.id: meshes[o.id] for o in scene.objects if o.id not in moving and o.role != "robot"
    }
    found: dict[str, Surfaces] = {}
    for name, mesh in {**moving, **environment}.items():
        try:
            check_mesh(mesh, name)
        except MeshDefectError as error:
            raise ContactDerivationError(str(error)) from error
        found[name] = part_surfaces(mesh, name)
    empty = Surfaces((), (), 0)
    moving_surfaces = sum((found[n] for n in moving), empty)
    environment_surfaces = sum((found[n] for n in environment), empty)
    obj = next(o for o in scene.objects if o.id == object_id)
    holders = {
        o.id: meshes[o.id]
        for o in scene.objects
        if o.role == "robot"
        and any(
            _boxes_meet(meshes[o.id].bounds, m.bounds, TOL.contact_gap_mm) for m in moving.values()
        )
    }
    return SceneParts(
        moving,
        environment,
        moving_surfaces,
        environment_surfaces,
        np.array(obj.pose.position_mm, dtype=np.float64),
        holders,
    )


def derive_contacts(
    scene: Scene | SceneParts,
    object_id: str = "",
    *,
    carries: Sequence[str] = (),
    folder: Path | None = None,
    tolerance_mm: float | None = None,
    reference_point: Sequence[float] | None = None,
    rotation_axis: Sequence[float] = (0.0, 0.0, 1.0),
    title: str | None = None,
) -> DerivedContacts:
    """The contact configuration of ``object_id`` (with ``carries``) against the rest of
    the scene but its robots, from the geometry (see the module's description).

    The reference point is the object's origin unless given; mesh paths are relative to
    ``folder``; the gap tolerance is :attr:`~apo_kb.tolerance.Tolerance.contact_gap_mm`
    unless given.

    Raises:
        ContactDerivationError: see :func:`scene_parts`; and parts that interpenetrate
            deeper than ``tolerance_mm``.
    """
    if tolerance_mm is None:
        tolerance_mm = TOL.contact_gap_mm
    if not (math.isfinite(tolerance_mm) and tolerance_mm > 0):
        raise ContactDerivationError(f"the tolerance must be a positive length, not {tolerance_mm}")
    axis = np.asarray(rotation_axis, dtype=np.float64)
    if axis.shape != (3,) or not np.isfinite(axis).all() or np.linalg.norm(axis) <= TOL.length:
        raise ContactDerivationError(
            f"the rotation axis must be a nonzero direction of three numbers, not {axis.tolist()}"
        )
    if reference_point is not None and not np.isfinite(np.asarray(reference_point)).all():
        raise ContactDerivationError(
            f"the reference point must be three finite numbers, not {list(reference_point)}"
        )
    parts = (
        scene if isinstance(scene, SceneParts) else scene_parts(scene, object_id, carries, folder)
    )
    _refuse_overlap(parts, tolerance_mm)
    found: list[tuple[Contact, float, str]] = []
    ours, theirs = parts.moving_surfaces, parts.environment_surfaces
    for face, other in _facing_planes(ours.planes, theirs.planes, tolerance_mm):
        found += _planar(face, other, tolerance_mm)
    for cylinder in ours.cylinders:
        for other_cylinder in theirs.cylinders:
            found += _coaxial(cylinder, other_cylinder, tolerance_mm)
        for other in theirs.planes:
            found += _line(cylinder, other, tolerance_mm, on_object=True)
    for other_cylinder in theirs.cylinders:
        for face in ours.planes:
            found += _line(other_cylinder, face, tolerance_mm, on_object=False)
    notes = []
    if ours.other_triangles or theirs.other_triangles:
        notes.append(
            f"{ours.other_triangles + theirs.other_triangles} triangles of curved patches that "
            "are neither planar nor cylindrical were left out"
        )
    reference = parts.origin if reference_point is None else np.asarray(reference_point)
    configuration = ContactConfiguration(
        schema_version=1,
        kind="contact-configuration",
        title=title,
        reference_point=_rounded(reference),
        rotation_axis=[float(v) for v in axis],
        contacts=[c for c, _, _ in found],
    )
    return DerivedContacts(
        configuration,
        [round(g, _DIGITS) + 0.0 for _, g, _ in found],
        [p for _, _, p in found],
        tolerance_mm,
        notes,
    )


def _rounded(vector: FloatArray) -> list[float]:
    return [round(float(v), _DIGITS) + 0.0 for v in vector]


def _basis(normal: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Two unit vectors spanning the plane perpendicular to ``normal``."""
    helper = np.eye(3)[int(np.argmin(np.abs(normal)))]
    u = np.cross(normal, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(normal, u)


def _region(triangles: FloatArray, u: FloatArray, v: FloatArray) -> shapely.Geometry:
    """The union of triangles projected onto the plane of ``u``, ``v``."""
    flat = np.stack([triangles @ u, triangles @ v], axis=-1)
    return shapely.union_all(shapely.polygons(flat))


def _boxes_meet(a: FloatArray, b: FloatArray, margin: float) -> bool:
    low_a, high_a = a.reshape(-1, 3).min(axis=0), a.reshape(-1, 3).max(axis=0)
    low_b, high_b = b.reshape(-1, 3).min(axis=0), b.reshape(-1, 3).max(axis=0)
    return bool(np.all(low_a <= high_b + margin) and np.all(low_b <= high_a + margin))


def _facing_planes(
    ours: Sequence[PlanarFace], theirs: Sequence[PlanarFace], tolerance: float
) -> list[tuple[PlanarFace, PlanarFace]]:
    """The pairs of an object's and an environment's planar faces that face each other
    (opposite normals, planes at most ``tolerance`` apart, bounding boxes that meet),
    found with one array operation per object face."""
    if not ours or not theirs:
        return []
    normals = np.array([p.normal for p in theirs])
    offsets = np.array([p.offset for p in theirs])
    low = np.array([p.triangles.reshape(-1, 3).min(axis=0) for p in theirs])
    high = np.array([p.triangles.reshape(-1, 3).max(axis=0) for p in theirs])
    facing = -math.cos(math.radians(TOL.facing_deg))
    pairs = []
    for face in ours:
        corners = face.triangles.reshape(-1, 3)
        near = (
            (normals @ face.normal <= facing)
            & (np.abs(face.offset + offsets) <= tolerance)  # the gap between the planes
            & np.all(low <= corners.max(axis=0) + tolerance, axis=1)
            & np.all(corners.min(axis=0) <= high + tolerance, axis=1)
        )
        pairs += [(face, theirs[int(i)]) for i in np.flatnonzero(near)]
    return pairs


def _planar(
    face: PlanarFace, other: PlanarFace, tolerance: float
) -> list[tuple[Contact, float, str]]:
    """Face contacts between an object's planar face and an environment's facing it
    (:func:`_facing_planes`)."""
    gap = -(face.offset + other.offset)  # the environment's plane beyond the object's face
    u, v = _basis(face.normal)
    overlap = shapely.intersection(
        _region(face.triangles, u, v), _region(other.triangles, u, v), grid_size=None
    )
    pieces = getattr(overlap, "geoms", [overlap])
    found: list[tuple[Contact, float, str]] = []
    for piece in pieces:
        if not isinstance(piece, shapely.Polygon) or piece.area <= (tolerance / 10) ** 2:
            continue  # an edge or a corner touching, or a sliver
        hull = shapely.get_coordinates(piece.convex_hull)[:-1]
        if _turn(hull) < 0:
            hull = hull[::-1]
        corners = hull[:, :1] * u + hull[:, 1:] * v + face.offset * face.normal
        found.append(
            (
                FaceContact(
                    normal=_rounded(other.normal),
                    polygon=[_rounded(c) for c in corners],
                    label=f"{face.owner}-{other.owner} face",
                ),
                gap,
                other.owner,
            )
        )
    return found


def _turn(points: FloatArray) -> float:
    """Twice the signed area of a 2-D polygon (positive counterclockwise)."""
    x, y = points[:, 0], points[:, 1]
    return float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _coaxial(
    ours: CylindricalFace, theirs: CylindricalFace, tolerance: float
) -> list[tuple[Contact, float, str]]:
    """A cylindrical contact between the object's cylinder and an environment's."""
    if ours.convex == theirs.convex:
        return []  # two shafts, or two holes, do not fit into each other
    if abs(ours.axis @ theirs.axis) < math.cos(math.radians(TOL.facing_deg)):
        return []
    offset = theirs.point - ours.point
    across = offset - (offset @ ours.axis) * ours.axis
    if np.linalg.norm(across) > tolerance:
        return []
    gap = theirs.radius - ours.radius if ours.convex else ours.radius - theirs.radius
    if abs(gap) > tolerance:
        return []
    near_end = float(offset @ ours.axis)
    far_end = near_end + theirs.length * float(theirs.axis @ ours.axis)
    low, high = max(0.0, min(near_end, far_end)), min(ours.length, max(near_end, far_end))
    if high - low <= tolerance:
        return []
    circle = np.linspace(0, 2 * math.pi, 720, endpoint=False)
    u = ours.start
    w = np.cross(ours.axis, u)
    directions = np.outer(np.cos(circle), u) + np.outer(np.sin(circle), w)
    both = ours.covers(directions) & theirs.covers(directions)
    if not both.any():
        return []
    start, span = _covered(circle, both)
    point = ours.point + low * ours.axis
    spec: dict[str, object] = {
        "axis_point": _rounded(point),
        "axis": _rounded(ours.axis),
        "radius": round(ours.radius, _DIGITS),
        "length": round(high - low, _DIGITS),
        "surface": "hole" if ours.convex else "shaft",
    }
    half_circle = math.radians(180 - TOL.facing_deg), math.radians(180 + TOL.facing_deg)
    label = f"{ours.owner}-{theirs.owner} cylinder"
    if span > half_circle[1]:
        spec["contact"] = "full"
        if span < 2 * math.pi:
            label += f" (arc of {math.degrees(span):.0f} degrees: constrains as all round)"
    else:
        middle = start + span / 2
        spec |= {
            "contact": "half",
            "towards": _rounded(math.cos(middle) * u + math.sin(middle) * w),
            "arc": "closed" if span >= half_circle[0] else "open",
        }
    return [
        (
            CylinderContact(cylinder=CylinderSpec.model_validate(spec), label=label),
            gap,
            theirs.owner,
        )
    ]


def _covered(circle: FloatArray, inside: NDArray[np.bool_]) -> tuple[float, float]:
    """Start angle and span of the arc of ``circle`` samples marked ``inside`` (one arc:
    the widest run, wrapping round)."""
    if inside.all():
        return 0.0, 2 * math.pi
    step = circle[1] - circle[0]
    first = int(np.argmin(inside))  # a sample outside: runs start after it
    rolled = np.roll(inside, -first)
    best, best_start, run, run_start = 0, 0, 0, 0
    for k, flag in enumerate(rolled):
        if flag:
            if run == 0:
                run_start = k
            run += 1
            if run > best:
                best, best_start = run, run_start
        else:
            run = 0
    return float(circle[(best_start + first) % len(circle)]), float((best - 1) * step)


def _line(
    cylinder: CylindricalFace, plane: PlanarFace, tolerance: float, *, on_object: bool
) -> list[tuple[Contact, float, str]]:
    """A shaft's face lying on a planar face: two point contacts at the ends of the
    segment where they touch.  ``on_object``: the cylinder is the object's (else the
    environment's, lying on the object's face)."""
    if not cylinder.convex or abs(cylinder.axis @ plane.normal) > math.sin(
        math.radians(TOL.facing_deg)
    ):
        return []
    gap = float(plane.normal @ cylinder.point) - plane.offset - cylinder.radius
    if abs(gap) > tolerance or not cylinder.covers(-plane.normal[None, :])[0]:
        return []
    foot = cylinder.point - (cylinder.radius + gap) * plane.normal
    u, v = _basis(plane.normal)
    ends = np.array([foot, foot + cylinder.length * cylinder.axis])
    segment = shapely.intersection(
        shapely.LineString(np.column_stack([ends @ u, ends @ v])), _region(plane.triangles, u, v)
    )
    if segment.is_empty or segment.length <= tolerance:
        return []
    coords = np.asarray(
        shapely.get_coordinates(segment)
    )  # the touching stretch (its two ends once merged)
    t = (coords[:, 0] - foot @ u) * (cylinder.axis @ u) + (coords[:, 1] - foot @ v) * (
        cylinder.axis @ v
    )
    points = [foot + t.min() * cylinder.axis, foot + t.max() * cylinder.axis]
    normal = plane.normal if on_object else -plane.normal
    object_side = cylinder.owner if on_object else plane.owner
    partner = plane.owner if on_object else cylinder.owner
    return [
        (
            PointContact(
                point=_rounded(p),
                normal=_rounded(normal),
                label=f"{object_side}-{partner} line, end {k + 1}",
            ),
            gap,
            partner,
        )
        for k, p in enumerate(points)
    ]


def _refuse_overlap(parts: SceneParts, tolerance: float) -> None:
    """Refuse parts whose volumes overlap deeper than ``tolerance``: a vertex or face
    centre of one lies inside the other, farther than that from its surface."""
    for ours_name, ours in parts.moving.items():
        for theirs_name, theirs in parts.environment.items():
            if not _boxes_meet(ours.bounds, theirs.bounds, 0.0):
                continue
            for a_name, a, b_name, b in (
                (ours_name, ours, theirs_name, theirs),
                (theirs_name, theirs, ours_name, ours),
            ):
                depth, where = _depth(a, b)
                if depth > tolerance:
                    raise ContactDerivationError(
                        f"{a_name!r} reaches {depth:.3g} mm into {b_name!r} (at "
                        f"{', '.join(f'{x:.6g}' for x in where)}): the parts overlap as "
                        "posed, so their contacts cannot be derived; check the poses, or "
                        "model the hole or bore the other passes through"
                    )


def _depth(a: trimesh.Trimesh, b: trimesh.Trimesh) -> tuple[float, FloatArray]:
    """How far the vertices and face centres of ``a`` reach inside ``b``, and where."""
    points = np.vstack([a.vertices, a.triangles_center])
    low, high = b.bounds
    near = points[np.all((points >= low) & (points <= high), axis=1)]
    if len(near) == 0:
        return 0.0, np.zeros(3)
    inside = near[b.contains(near)]
    if len(inside) == 0:
        return 0.0, np.zeros(3)
    _, distance, _ = trimesh.proximity.closest_point(b, inside)  # type: ignore[no-untyped-call]
    k = int(np.argmax(distance))
    return float(distance[k]), inside[k]
