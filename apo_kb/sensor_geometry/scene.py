"""Scene geometry for planning: trimesh meshes, collision checking and ray casting.

Collision uses trimesh's collision manager (python-fcl).  Ray casting uses
Embree through embreex when it is installed and trimesh's own ray engine
otherwise; both answer the same question (the first hit along each ray).

Why one module of about 400 lines: reading a scene's meshes (bounded, checked, cached
per knowledge base), placing them by their poses, and answering collision and ray
queries on them are one concern, the scene as the planner and the simulation see it.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray

from apo_kb.exceptions import ApoKbError
from apo_kb.kb import KnowledgeBase
from apo_kb.limits import LIMITS
from apo_kb.models.scene import Scene, SceneObject
from apo_kb.source import InputRefusedError, read_regular
from apo_kb.tolerance import TOL

__all__ = [
    "RAY_BATCH",
    "RayCaster",
    "RayEngine",
    "SceneGeometry",
    "SceneGeometryError",
    "checked_mesh",
    "default_ray_engine",
    "pose_matrix",
    "read_mesh",
    "round_sections",
    "scene_geometry",
]

FloatArray = NDArray[np.float64]

PASSES = 64
"""The most surfaces a ray goes through in :meth:`SceneGeometry.first_hits_past` (an
object in its way has two: in and out)."""


class SceneGeometryError(ApoKbError, ValueError):
    """A scene object whose geometry cannot be built (unreadable or empty mesh file)."""


def pose_matrix(position: list[float], rotation_deg: list[float]) -> FloatArray:
    """4x4 transform: rotations about fixed x, y, z (degrees), then the translation."""
    rx, ry, rz = np.radians(rotation_deg)
    matrix: FloatArray = trimesh.transformations.euler_matrix(rx, ry, rz, axes="sxyz")
    matrix[:3, 3] = position
    return matrix


MIN_ROUND_SECTIONS, MAX_ROUND_SECTIONS = 48, 4096
"""The fewest sides of a round shape's mesh, however small its radius, and the most,
however large (4096 sides keep the chords within 3 µm of a 10 m circle, and bound the
mesh a scene's typo of a radius can ask for)."""


def round_sections(radius_mm: float) -> int:
    """Sides of the mesh of a circle of ``radius_mm``: no chord farther than
    ``TOL.chord_mm`` inside the circle (a chord of ``n`` sides lies ``r (1 - cos(π / n))``
    inside at its middle), from ``MIN_ROUND_SECTIONS`` to ``MAX_ROUND_SECTIONS``.

    Example:
        >>> round_sections(5.0), round_sections(24.0), round_sections(1e6)
        (158, 345, 4096)
    """
    ratio = min(TOL.chord_mm / radius_mm, 1.0)
    wanted = math.ceil(math.pi / math.acos(1.0 - ratio))
    return min(max(MIN_ROUND_SECTIONS, wanted), MAX_ROUND_SECTIONS)


def _object_mesh(obj: SceneObject, folder: Path | None) -> trimesh.Trimesh:
    shape = obj.shape
    if shape.type == "box":
        mesh = trimesh.creation.box(extents=shape.size_mm)
    elif shape.type == "cylinder":
        mesh = trimesh.creation.cylinder(
            radius=shape.radius_mm, height=shape.height_mm, sections=round_sections(shape.radius_mm)
        )
    elif shape.type == "annulus":
        mesh = trimesh.creation.annulus(
            r_min=shape.inner_radius_mm,
            r_max=shape.outer_radius_mm,
            height=shape.height_mm,
            sections=round_sections(shape.outer_radius_mm),
        )
    elif shape.type == "frame":
        mesh = _frame(shape.size_mm, shape.opening_mm)
    elif shape.type == "gear":
        mesh = _gear(
            shape.teeth, shape.module_mm, shape.height_mm, shape.phase_deg, shape.bore_radius_mm
        )
    else:
        try:
            mesh = read_mesh((folder or Path.cwd()) / shape.path, shape.scale, shape.node)
        except SceneGeometryError as error:
            raise SceneGeometryError(f"object {obj.id!r}: {error}") from error
    mesh.apply_transform(pose_matrix(obj.pose.position_mm, obj.pose.rotation_deg))
    return mesh


def read_mesh(path: Path, scale: float = 1.0, node: str | None = None) -> trimesh.Trimesh:
    """A mesh file (STL, OBJ, GLB; STEP through cascadio, tessellated) as one mesh in
    millimetres, checked; with ``node``, only that node of the file's scene (or that
    mesh), placed by its transform there.

    Only a regular file of at most ``LIMITS.mesh_bytes`` is read.  The mesh must have
    triangles, finite vertices within ``LIMITS.length_mm`` once scaled, and faces that
    index existing vertices.

    Raises:
        SceneGeometryError: saying what is wrong with the file.
    """
    try:
        raw = read_regular(path, LIMITS.mesh_bytes)
    except OSError as error:
        raise SceneGeometryError(f"cannot read {path}: {error.strerror or error}") from error
    except InputRefusedError as error:  # not a regular file, or too large
        raise SceneGeometryError(f"{path}: {error}") from error
    kind = path.suffix[1:].lower()
    step = kind in ("step", "stp")
    if step:
        try:
            import cascadio  # noqa: F401  (trimesh reads STEP through it)
        except ImportError as error:
            raise SceneGeometryError(
                f'{path}: reading STEP needs cascadio: pip install "apo-kb[step]"'
            ) from error
    try:
        loaded = trimesh.load(
            trimesh.util.wrap_as_stream(raw),
            file_type="step" if step else kind,
            force="mesh" if node is None else "scene",
        )
    except Exception as error:  # trimesh raises many kinds for bad files
        raise SceneGeometryError(f"{path} is not a readable mesh: {error}") from error
    if node is not None:
        loaded = _node(loaded, path, node)
    if step and isinstance(loaded, trimesh.Trimesh):
        # cascadio tessellates each face apart, in metres (glTF's unit): join the faces'
        # vertices into one solid, and come back to millimetres
        loaded.merge_vertices()
        loaded.apply_scale(1000.0)
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise SceneGeometryError(f"{path} holds no triangles")
    vertices = np.asarray(loaded.vertices, dtype=np.float64)
    faces = np.asarray(loaded.faces)
    if not np.isfinite(vertices).all():
        raise SceneGeometryError(f"{path} has vertices that are NaN or infinite")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise SceneGeometryError(f"{path} has faces that index missing vertices")
    extent = float(np.abs(vertices).max()) * scale
    if extent > LIMITS.length_mm[1]:
        raise SceneGeometryError(
            f"{path} reaches {extent:.3g} mm from its origin (scale {scale:g}); the limit "
            f"is {LIMITS.length_mm[1]:g} mm"
        )
    mesh = loaded.copy()
    mesh.apply_scale(scale)
    mesh.metadata["apo_kb_watertight"] = bool(mesh.is_watertight)
    return mesh


def _node(loaded: object, path: Path, node: str) -> trimesh.Trimesh:
    """One node (or mesh) of a file's scene, placed by its transform in the file."""
    if not isinstance(loaded, trimesh.Scene):
        raise SceneGeometryError(f"{path} holds no scene of named parts to take {node!r} from")
    nodes = sorted(loaded.graph.nodes_geometry)
    if node in nodes:
        transform, name = loaded.graph[node]
        mesh = loaded.geometry[name].copy()
        mesh.apply_transform(transform)
    elif node in loaded.geometry:
        mesh = loaded.geometry[node].copy()
    else:
        from apo_kb.diagnostics import did_you_mean

        shown = ", ".join(nodes[:20]) + (" ..." if len(nodes) > 20 else "")
        raise SceneGeometryError(
            f"{path} has no node {node!r} (it has {shown or 'none'}){did_you_mean(node, nodes)}"
        )
    if not isinstance(mesh, trimesh.Trimesh):
        raise SceneGeometryError(f"node {node!r} of {path} is not a triangle mesh")
    return mesh


def checked_mesh(
    kb: KnowledgeBase, path: Path, scale: float, node: str | None = None
) -> trimesh.Trimesh | str:
    """:func:`read_mesh` once per knowledge base (the catalogue rules share it through
    ``kb.cache``), or the reason the file is not a usable mesh."""
    cache: dict[tuple[str, float, str | None], trimesh.Trimesh | str] = kb.cache.setdefault(
        "checked_meshes", {}
    )
    key = (str(path.resolve()), scale, node)
    if key not in cache:
        try:
            cache[key] = read_mesh(path, scale, node)
        except SceneGeometryError as error:
            cache[key] = str(error)
    return cache[key]


def _frame(size: list[float], opening: list[float]) -> trimesh.Trimesh:
    """A box with a rectangular opening through it along z, as one closed solid: the ring
    between the outline and the opening, four quads on each end face.  An opening as long
    as the box along x or y leaves two separate blocks."""
    (sx, sy, sz), (ox, oy) = size, opening
    if ox >= sx or oy >= sy:  # the opening runs right through: two blocks beside it
        along_y = oy < sy  # the blocks lie on either side of the opening in y
        gap, side = (oy, sy) if along_y else (ox, sx)
        width = (side - gap) / 2
        parts = []
        for sign in (-1, 1):
            offset = sign * (gap + width) / 2
            parts.append(
                trimesh.creation.box(
                    extents=[sx, width, sz] if along_y else [width, sy, sz],
                    transform=trimesh.transformations.translation_matrix(
                        [0, offset, 0] if along_y else [offset, 0, 0]
                    ),
                )
            )
        mesh = trimesh.util.concatenate(parts)
        assert isinstance(mesh, trimesh.Trimesh)
        return mesh
    outer = np.array([[-sx, -sy], [sx, -sy], [sx, sy], [-sx, sy]]) / 2
    inner = np.array([[-ox, -oy], [ox, -oy], [ox, oy], [-ox, oy]]) / 2
    flat = np.vstack([outer, inner])  # outline 0..3, opening 4..7, counterclockwise
    low, high = -sz / 2, sz / 2
    vertices = np.vstack(
        [np.column_stack([flat, np.full(8, low)]), np.column_stack([flat, np.full(8, high)])]
    )
    faces = []
    for k in range(4):
        j = (k + 1) % 4
        ring = [[k, j, 4 + j], [k, 4 + j, 4 + k]]  # counterclockwise seen from above
        faces += [f[::-1] for f in ring] + [[8 + v for v in f] for f in ring]
        faces += [[k, j, 8 + j], [k, 8 + j, 8 + k]]  # the outline's side, facing out
        faces += [[4 + k, 12 + j, 4 + j], [4 + k, 12 + k, 12 + j]]  # the opening's, facing in
    return trimesh.Trimesh(vertices, np.array(faces), process=True)


def _gear(
    teeth: int, module: float, height: float, phase_deg: float, bore: float | None = None
) -> trimesh.Trimesh:
    """A spur-gear prism with straight radial flanks: per tooth, root and tip at its leading
    flank, then tip and root half a pitch later.  The outline is star-shaped about the
    axis, so each end face is triangulated sector by sector between the flanks' angles,
    from the centre (or the bore's circle, sampled at those angles) out to the outline,
    with no triangle of zero area."""
    tip, root = module * (teeth / 2 + 1), module * (teeth / 2 - 1.25)
    pitch = 2 * np.pi / teeth
    outline, angles = [], []
    for i in range(teeth):
        lead = np.radians(phase_deg) + i * pitch
        for radius, angle in (
            (root, lead),
            (tip, lead),
            (tip, lead + pitch / 2),
            (root, lead + pitch / 2),
        ):
            outline.append((radius * np.cos(angle), radius * np.sin(angle)))
            angles.append(angle)
    n = len(outline)
    ring = np.array(outline)
    low, high = -height / 2, height / 2
    # the bore's circle at the outline's distinct angles (two per tooth, its flanks), or
    # without a bore the centre alone
    distinct = np.array(angles[::2])
    hole = (
        np.zeros((1, 2))
        if bore is None
        else bore * np.column_stack([np.cos(distinct), np.sin(distinct)])
    )
    m = len(hole)
    flat = np.vstack([ring, hole])  # outline 0 .. n-1, then the bore or the centre
    cap = []
    for i in range(teeth):
        r_lead, t_lead, t_half, r_half = 4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3
        r_next = (4 * i + 4) % n
        b_lead, b_half, b_next = (n + (2 * i + k) % m for k in range(3))
        cap += [
            [b_lead, b_half, r_half],  # the tooth's sector, bore to tip
            [b_lead, r_half, r_lead],
            [r_lead, r_half, t_half],
            [r_lead, t_half, t_lead],
            [b_half, b_next, r_next],  # the tooth space's sector, bore to root
            [b_half, r_next, r_half],
        ]
    cap_faces = np.array([f for f in cap if len(set(f)) == 3])  # no triangle at the centre
    a, b, c = (flat[cap_faces[:, k]] for k in range(3))
    turn = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    cap_faces[turn < 0] = cap_faces[turn < 0][:, ::-1]  # counterclockwise seen from above
    total = n + m
    vertices = np.vstack(
        [
            np.column_stack([flat, np.full(total, low)]),
            np.column_stack([flat, np.full(total, high)]),
        ]
    )
    faces = [*(cap_faces[:, ::-1]).tolist(), *(cap_faces + total).tolist()]
    for k in range(n):  # the outline's side, facing out
        j = (k + 1) % n
        faces += [[k, j, total + j], [k, total + j, total + k]]
    if bore is not None:
        for q in range(m):  # the bore's wall, facing the axis
            a0, a1 = n + q, n + (q + 1) % m
            faces += [[a0, total + a1, a1], [a0, total + a0, total + a1]]
    return trimesh.Trimesh(vertices, np.array(faces), process=True)


RayEngine = str
"""``"embree"`` or ``"trimesh"``."""


class SlowRayEngineWarning(RuntimeWarning):
    """Embree (embreex, a dependency of apo-kb) could not be imported, so trimesh's own ray
    engine is used: the same results, but the simulator is some 275 times slower."""


def default_ray_engine() -> RayEngine:
    """The fastest ray engine installed: Embree (through embreex) when present; otherwise
    trimesh's own, announced once with a :class:`SlowRayEngineWarning` (on stderr)."""
    if trimesh.ray.has_embree:
        return "embree"
    warnings.warn(
        "embreex is not importable, so trimesh's own ray engine is used (same results, "
        "much slower); reinstall apo-kb with its dependencies to get Embree",
        SlowRayEngineWarning,
        stacklevel=1,  # one place, so the default filter shows it once per process
    )
    return "trimesh"


RAY_BATCH: dict[RayEngine, int | None] = {"embree": None, "trimesh": 241}
"""Most rays per call into the engine, by engine (None: all at once).  Embree pays a fixed
cost per call, so one call per query is fastest; trimesh's own engine slows down with large
batches (measured in ``benchmarks/bench_simulation.py``)."""


class RayCaster:
    """The first hit along each ray on one mesh, through Embree or trimesh's own engine.

    Embree is called directly (``embreex``): one ``run`` returns each ray's first triangle,
    with no per-hit work in Python.  Embree works in single precision, so the distance is
    then computed in double precision from the triangle's plane (both engines agree to
    round-off, not to single precision).
    """

    def __init__(self, mesh: trimesh.Trimesh, engine: RayEngine) -> None:
        self.mesh = mesh
        """The mesh."""
        self.engine = engine
        """``embree`` or ``trimesh``."""
        self.corner = np.asarray(mesh.bounds[0], dtype=np.float64)
        """Origin of the Embree scene's coordinates."""
        self._normals = np.asarray(mesh.face_normals, dtype=np.float64)
        self._anchors = np.asarray(mesh.triangles[:, 0], dtype=np.float64)
        self._scene: object | None = None
        self._trimesh: trimesh.ray.ray_triangle.RayMeshIntersector | None = None
        if engine == "embree":
            from embreex import rtcore_scene
            from embreex.mesh_construction import TriangleMesh

            scene = rtcore_scene.EmbreeScene()
            TriangleMesh(
                scene=scene,
                vertices=(mesh.vertices - self.corner).astype(np.float32),
                indices=np.asarray(mesh.faces, dtype=np.int32),
            )
            # Embree builds its BVH on the first query, with TBB's worker threads.  Build it
            # here, in the process that creates the caster: a forked worker process that
            # builds one can hang in TBB, whose locks the fork copied while another thread
            # held them (apo_kb.parallel).  Queries use no TBB threads.
            scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))
            self._scene = scene
        else:
            self._trimesh = trimesh.ray.ray_triangle.RayMeshIntersector(mesh)

    def __reduce__(self) -> tuple[type[RayCaster], tuple[trimesh.Trimesh, RayEngine]]:
        """Pickled as its mesh and engine: Embree's scene does not pickle, and is built
        again where the caster is unpickled (a Dask worker, :mod:`apo_kb.cluster`)."""
        return RayCaster, (self.mesh, self.engine)

    def face_normals(self, faces: NDArray[np.intp]) -> FloatArray:
        """The unit normals of the mesh's ``faces`` (rows), in the mesh's frame."""
        return np.asarray(self._normals[faces], dtype=np.float64)

    def first(
        self, origins: FloatArray, directions: FloatArray
    ) -> tuple[FloatArray, NDArray[np.intp]]:
        """Distance to the first hit along each unit ray (inf: none) and the face hit (-1)."""
        distances = np.full(len(origins), np.inf)
        faces = np.full(len(origins), -1, dtype=np.intp)
        batch = RAY_BATCH.get(self.engine) or max(len(origins), 1)
        for start in range(0, len(origins), batch):
            part = slice(start, start + batch)
            d, f = self._cast(origins[part], directions[part])
            distances[part], faces[part] = d, f
        return distances, faces

    def _cast(
        self, origins: FloatArray, directions: FloatArray
    ) -> tuple[FloatArray, NDArray[np.intp]]:
        if self._scene is not None:
            faces = np.asarray(
                self._scene.run(  # type: ignore[attr-defined]
                    (origins - self.corner).astype(np.float32), directions.astype(np.float32)
                ),
                dtype=np.intp,
            )  # the triangle hit first, -1 for none
            distances = np.full(len(origins), np.inf)
            hit = np.flatnonzero(faces >= 0)
            n, to_anchor = self._normals[faces[hit]], self._anchors[faces[hit]] - origins[hit]
            facing = np.einsum("ij,ij->i", n, directions[hit])
            exact = np.abs(facing) > TOL.round_off
            # along a ray in the triangle's plane (grazing it), the distance to its corner
            along = np.einsum("ij,ij->i", to_anchor, directions[hit])
            plane = np.einsum("ij,ij->i", n, to_anchor)
            distances[hit] = np.where(exact, plane / np.where(exact, facing, 1.0), along)
            faces[faces < 0] = -1
            return distances, faces
        assert self._trimesh is not None
        distances = np.full(len(origins), np.inf)
        faces = np.full(len(origins), -1, dtype=np.intp)
        # trimesh's barycentric test divides by zero on zero-area triangles (no hit there)
        with np.errstate(divide="ignore", invalid="ignore"):
            locations, rays, tris = self._trimesh.intersects_location(
                origins, directions, multiple_hits=False
            )
        if len(rays):
            d = np.linalg.norm(locations - origins[rays], axis=1)
            order = np.lexsort((d, rays))  # per ray, the nearest hit first
            first = order[np.r_[True, rays[order][1:] != rays[order][:-1]]]
            distances[rays[first]] = d[first]
            faces[rays[first]] = tris[first]
        return distances, faces


def sight_slack(length: FloatArray) -> FloatArray:
    """How far short of its end a sight line of each ``length`` may meet a surface and
    still reach its end: :attr:`~apo_kb.tolerance.Tolerance.visibility` of its length, at
    most :attr:`~apo_kb.tolerance.Tolerance.visibility_mm`.

    Example:
        >>> sight_slack(np.array([200.0, 1300.0])).tolist()
        [0.2, 0.5]
    """
    return np.asarray(np.minimum(TOL.visibility * np.asarray(length), TOL.visibility_mm))


@dataclass
class SceneGeometry:
    """The meshes of a scene, with their collision manager and a ray engine."""

    scene: Scene
    """The scene model."""

    folder: Path | None = None
    """Folder of the scene file, for mesh paths."""

    engine: RayEngine = field(default_factory=default_ray_engine)
    """Which ray engine to use."""

    @cached_property
    def meshes(self) -> dict[str, trimesh.Trimesh]:
        """Mesh of each object, in the task frame.

        Raises:
            SceneGeometryError: for a mesh file that cannot be read.
        """
        return {obj.id: _object_mesh(obj, self.folder) for obj in self.scene.objects}

    @cached_property
    def combined(self) -> tuple[trimesh.Trimesh, NDArray[np.intp]]:
        """All objects as one mesh, and the object index of each face."""
        meshes = list(self.meshes.values())
        owner: NDArray[np.intp] = np.concatenate(
            [np.full(len(m.faces), i, dtype=np.intp) for i, m in enumerate(meshes)]
        )
        mesh = trimesh.util.concatenate(meshes)
        assert isinstance(mesh, trimesh.Trimesh)
        return mesh, owner

    @cached_property
    def collision(self) -> trimesh.collision.CollisionManager:
        """A collision manager holding every object."""
        manager = trimesh.collision.CollisionManager()
        for name, mesh in self.meshes.items():
            manager.add_object(name, mesh)
        return manager

    @cached_property
    def _caster(self) -> RayCaster:
        return RayCaster(self.combined[0], self.engine)

    def __getstate__(self) -> dict[str, Any]:
        """Pickled with its meshes but without the collision manager and the ray caster
        (neither pickles): they are built again when first needed where it is unpickled
        (a Dask worker, :mod:`apo_kb.cluster`)."""
        return {k: v for k, v in self.__dict__.items() if k not in ("collision", "_caster")}

    def build(self) -> SceneGeometry:
        """Read the meshes and build the ray caster and the collision manager now (they are
        otherwise built when first needed), and return this geometry.  Worker processes
        that inherit it by forking then only query it (:mod:`apo_kb.parallel`)."""
        _ = self._caster, self.collision
        return self

    @property
    def warnings(self) -> list[str]:
        """Caveats about the geometry (a mesh that is not watertight)."""
        return [
            f"mesh of {name!r} is not watertight: a sensor body wholly inside it is not "
            "detected as a collision"
            for name, mesh in self.meshes.items()
            if mesh.metadata.get("apo_kb_watertight") is False
        ]

    @property
    def object_ids(self) -> list[str]:
        """Object ids in mesh order."""
        return list(self.meshes)

    def first_hits(
        self, origins: FloatArray, directions: FloatArray
    ) -> tuple[FloatArray, list[str | None]]:
        """Distance to the first hit along each ray (inf: none) and the object hit."""
        distances, faces = self._caster.first(origins, directions)
        owners = np.where(faces >= 0, self.combined[1][np.maximum(faces, 0)], -1)
        ids = self.object_ids
        return distances, [ids[o] if o >= 0 else None for o in owners.tolist()]

    def first_hits_past(
        self, origins: FloatArray, directions: FloatArray, passed: NDArray[np.bool_]
    ) -> tuple[FloatArray, NDArray[np.intp], FloatArray]:
        """Along each ray, the first hit on an object it does not pass through (``passed``:
        rays × :attr:`object_ids`, the objects each ray goes through): its distance (inf:
        none), the object's index in :attr:`object_ids` (−1: none), and where the ray last
        started (just past the last surface it went through, for :meth:`hit_normals`).

        A ray goes on from just past each surface it goes through
        (:attr:`~apo_kb.tolerance.Tolerance.pass_through_mm` on).  The single-precision
        caster may meet that surface again, a little behind the new start: then the ray
        starts ten times farther on, each time it does, up to
        :attr:`~apo_kb.tolerance.Tolerance.pass_through_max_mm` (a ray along the bundled
        wall's face met it again four times, and started 1 mm on).  It goes through at
        most :data:`PASSES` surfaces; past them it stops at the next."""
        distance = np.zeros(len(origins))
        owner = np.full(len(origins), -1, dtype=np.intp)
        start = np.array(origins, dtype=np.float64, copy=True)
        step = np.full(len(origins), TOL.pass_through_mm)
        going = np.arange(len(origins))
        for passes in range(PASSES + 1):
            if not len(going):
                break
            hits, faces = self._caster.first(start[going], directions[going])
            owners = np.where(faces >= 0, self.combined[1][np.maximum(faces, 0)], -1)
            owner[going] = owners
            through = (owners >= 0) & passed[going, np.maximum(owners, 0)] & (passes < PASSES)
            again = through & (hits <= 0.0)  # the surface just gone through, met again
            step[going[again]] = np.minimum(step[going[again]] * 10.0, TOL.pass_through_max_mm)
            advance = np.where(through, np.maximum(hits, 0.0) + step[going], hits)
            distance[going] += advance
            moved = going[through]
            start[moved] += directions[moved] * advance[through][:, None]
            going = moved
        return distance, owner, start

    def hit_normals(self, origins: FloatArray, directions: FloatArray) -> FloatArray:
        """The unit normal of the first surface each ray hits (rows; zero for none)."""
        _, faces = self._caster.first(origins, directions)
        normals = np.zeros((len(origins), 3))
        hit = faces >= 0
        normals[hit] = self._caster.face_normals(faces[hit])
        return normals

    def collides(self, box_size: list[float], transform: FloatArray) -> list[str]:
        """Objects a box of ``box_size`` at ``transform`` intersects (sorted)."""
        hit, names = self.collision.in_collision_single(
            _box(tuple(box_size)), transform=transform, return_names=True
        )
        return sorted(names) if hit else []


@lru_cache(maxsize=16)
def _box(size: tuple[float, ...]) -> trimesh.Trimesh:
    """A box mesh, built once per size (the collision manager caches its BVH by mesh)."""
    return trimesh.creation.box(extents=size)


def scene_geometry(kb: KnowledgeBase, scene_id: str) -> SceneGeometry:
    """The geometry of a catalogue scene, with mesh paths relative to its file.

    Raises:
        SceneGeometryError: when a mesh path leads outside the catalogue's folders (and
            the folders ``kb.mesh_roots`` allows).
    """
    located = kb.scenes[scene_id]
    for obj in located.value.objects:
        if obj.shape.type == "mesh":
            path = kb.mesh_file(located, obj.shape.path)
            if not kb.mesh_allowed(path):
                raise SceneGeometryError(
                    f"object {obj.id!r}: mesh {obj.shape.path!r} lies outside the catalogue "
                    "(allow its folder with --mesh-root)"
                )
    folder = located.source.file.parent if located.source.file else None
    return SceneGeometry(located.value, folder)
