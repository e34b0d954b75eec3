"""Figures of geometry as SVG: a scene's meshes seen from above and from the front (their
silhouettes, not their bounding boxes), and a contact configuration's contacts in an
oblique view (issue 13, item 5).  Pure functions of meshes and models.

Example:
    >>> import trimesh
    >>> svg = scene_svg({"peg": trimesh.creation.cylinder(radius=5, height=40)}, {}, "a peg")
    >>> svg.startswith("<svg") and "<title>peg</title>" in svg
    True
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from xml.sax.saxutils import escape

import numpy as np
import shapely
import trimesh
from numpy.typing import NDArray

from apo_kb.models.contact_configuration import (
    ContactConfiguration,
    CylinderContact,
    FaceContact,
    PointContact,
)

__all__ = ["contacts_svg", "scene_svg", "silhouette", "silhouette_path"]

FloatArray = NDArray[np.float64]

ROLE_COLOURS = {
    "part": "#5d8aa8",
    "fixture": "#b0b7bf",
    "obstacle": "#d4a373",
    "robot": "#e59866",
}
"""Fill of each role of scene object."""


def silhouette(mesh: trimesh.Trimesh, axes: tuple[int, int]) -> shapely.Geometry:
    """The outline of a mesh projected onto two coordinate axes: the union of its
    triangles' projections (those seen edge-on left out)."""
    flat = np.asarray(mesh.triangles)[:, :, list(axes)]
    a, b, c = flat[:, 0], flat[:, 1], flat[:, 2]
    area = np.abs(
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    )
    scale = float(np.ptp(flat.reshape(-1, 2), axis=0).max()) or 1.0
    keep = area > (scale * 1e-9) ** 2
    return shapely.union_all(shapely.polygons(flat[keep]))


def silhouette_path(
    shape: shapely.Geometry, sx: Callable[[float], float], sy: Callable[[float], float]
) -> str:
    """SVG path data of a (multi)polygon with its holes."""
    rings: list[FloatArray] = []
    for poly in getattr(shape, "geoms", [shape]):
        if not isinstance(poly, shapely.Polygon) or poly.is_empty:
            continue
        rings.append(np.asarray(poly.exterior.coords))
        rings += [np.asarray(hole.coords) for hole in poly.interiors]
    out = []
    for ring in rings:
        points = " L ".join(f"{sx(x):.1f} {sy(y):.1f}" for x, y in ring)
        out.append(f"M {points} Z")
    return " ".join(out)


def scene_svg(
    meshes: Mapping[str, trimesh.Trimesh], roles: Mapping[str, str], title: str, size: int = 360
) -> str:
    """The meshes from above (x right, y up) and from the front (x right, z up), side by
    side, each object's silhouette filled by its role, with its id as a tooltip."""
    panels = [((0, 1), "from above (x, y)"), ((0, 2), "from the front (x, z)")]
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{2 * size}" height="{size}" '
        f'viewBox="0 0 {2 * size} {size}" role="img" aria-label="{escape(title)}">',
        f"<title>{escape(title)}</title>",
        f'<rect width="{2 * size}" height="{size}" fill="#ffffff"/>',
    ]
    for index, (axes, label) in enumerate(panels):
        shapes = {name: silhouette(mesh, axes) for name, mesh in meshes.items()}
        bounds = np.array([shapely.bounds(s) for s in shapes.values() if not shapely.is_empty(s)])
        low = bounds[:, :2].min(axis=0)
        high = bounds[:, 2:].max(axis=0)
        scale = (size - 40) / float(max(high - low) or 1.0)
        left = index * size

        def sx(x: float, left: int = left, low: FloatArray = low, scale: float = scale) -> float:
            return float(left + 20 + (x - low[0]) * scale)

        def sy(y: float, low: FloatArray = low, scale: float = scale) -> float:
            return float(size - 20 - (y - low[1]) * scale)

        # drawn from the farthest to the nearest: lowest first from above, back first
        depth = 2 if axes == (0, 1) else 1
        order = sorted(
            meshes,
            key=lambda n: meshes[n].bounds[1][depth] if depth == 2 else -meshes[n].bounds[1][1],
        )
        for name in order:
            fill = ROLE_COLOURS.get(roles.get(name, "part"), "#5d8aa8")
            outline = silhouette_path(shapes[name], sx, sy)
            parts.append(
                f'<path d="{outline}" fill="{fill}" fill-opacity="0.75" stroke="#2c3e50" '
                f'stroke-width="0.6" fill-rule="evenodd"><title>{escape(name)}</title></path>'
            )
        parts.append(f'<text x="{left + 20}" y="14" font-size="12">{escape(label)}</text>')
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def _oblique(points: FloatArray) -> FloatArray:
    """An oblique view from the front right and above: x right, z up, y receding."""
    p = np.atleast_2d(points)
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    return np.column_stack([p[:, 0] + 0.5 * c * p[:, 1], p[:, 2] + 0.5 * s * p[:, 1]])


def _circle(point: FloatArray, axis: FloatArray, radius: float, n: int = 48) -> FloatArray:
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    t = np.linspace(0, 2 * math.pi, n + 1)
    return np.asarray(point + radius * (np.outer(np.cos(t), u) + np.outer(np.sin(t), v)))


def contacts_svg(configuration: ContactConfiguration, title: str, size: int = 320) -> str:
    """The contacts in an oblique view: face polygons filled, cylinders as their two end
    circles and the lines between, points as dots, each with its environment normal as
    an arrow; the reference point as a cross."""
    shapes: list[tuple[str, FloatArray, str]] = []  # (kind, points, label)
    arrows: list[tuple[FloatArray, FloatArray]] = []
    sizes = [1.0]
    for c in configuration.contacts:
        if isinstance(c, FaceContact):
            polygon = np.asarray(c.polygon, dtype=np.float64)
            shapes.append(("face", polygon, c.label or "face"))
            centre = polygon.mean(axis=0)
            arrows.append((centre, np.asarray(c.normal, dtype=np.float64)))
            sizes.append(float(np.ptp(polygon, axis=0).max()))
        elif isinstance(c, CylinderContact):
            s = c.cylinder
            axis = np.asarray(s.axis, dtype=np.float64)
            axis /= np.linalg.norm(axis)
            start = np.asarray(s.axis_point, dtype=np.float64)
            for end in (start, start + s.length * axis):
                shapes.append(("circle", _circle(end, axis, s.radius), c.label or "cylinder"))
            sizes.append(max(s.radius * 2, s.length))
        elif isinstance(c, PointContact):
            point = np.asarray(c.point, dtype=np.float64)
            shapes.append(("point", point[None, :], c.label or "point"))
            arrows.append((point, np.asarray(c.normal, dtype=np.float64)))
    reference = np.asarray(configuration.reference_point, dtype=np.float64)
    arrow = 0.25 * max(sizes)
    ends = [reference[None, :]] + [s for _, s, _ in shapes]
    ends += [(p + arrow * n / np.linalg.norm(n))[None, :] for p, n in arrows]
    flat = _oblique(np.vstack(ends))
    low, high = flat.min(axis=0) - arrow * 0.2, flat.max(axis=0) + arrow * 0.2
    scale = (size - 40) / float(max(high - low) or 1.0)

    def xy(points: FloatArray) -> list[tuple[float, float]]:
        q = _oblique(points)
        return [
            (float(20 + (x - low[0]) * scale), float(size - 20 - (y - low[1]) * scale))
            for x, y in q
        ]

    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" '
        f'viewBox="0 0 {size} {size}" role="img" aria-label="{escape(title)}">',
        f"<title>{escape(title)}</title>",
        f'<rect width="{size}" height="{size}" fill="#ffffff"/>',
        '<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="6" '
        'markerHeight="6" orient="auto"><path d="M 0 0 L 10 5 L 0 10 z" fill="#c0392b"/>'
        "</marker></defs>",
    ]
    if not shapes:
        parts.append(
            f'<text x="{size / 2}" y="{size / 2}" text-anchor="middle" font-size="13">'
            "no contact: a free object</text>"
        )
    for kind, points, label in shapes:
        tip = f"<title>{escape(label)}</title>"
        if kind == "point":
            ((x, y),) = xy(points)
            parts.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="3.5" fill="#2c3e50">{tip}</circle>')
            continue
        coords = " ".join(f"{x:.1f},{y:.1f}" for x, y in xy(points))
        fill = "#5d8aa8" if kind == "face" else "none"
        parts.append(
            f'<polygon points="{coords}" fill="{fill}" fill-opacity="0.55" stroke="#2c3e50" '
            f'stroke-width="1">{tip}</polygon>'
        )
    for index in range(0, len([s for s in shapes if s[0] == "circle"]), 2):
        circles = [s for s in shapes if s[0] == "circle"][index : index + 2]
        for k in (0, len(circles[0][1]) // 2):
            (x0, y0), (x1, y1) = xy(np.vstack([circles[0][1][k], circles[1][1][k]]))
            parts.append(
                f'<line x1="{x0:.1f}" y1="{y0:.1f}" x2="{x1:.1f}" y2="{y1:.1f}" '
                'stroke="#2c3e50" stroke-width="1"/>'
            )
    for point, normal in arrows:
        (x0, y0), (x1, y1) = xy(np.vstack([point, point + arrow * normal / np.linalg.norm(normal)]))
        parts.append(
            f'<line x1="{x0:.1f}" y1="{y0:.1f}" x2="{x1:.1f}" y2="{y1:.1f}" stroke="#c0392b" '
            'stroke-width="1.5" marker-end="url(#arrow)"/>'
        )
    ((rx, ry),) = xy(reference[None, :])
    parts.append(
        f'<path d="M {rx - 5:.1f} {ry:.1f} H {rx + 5:.1f} M {rx:.1f} {ry - 5:.1f} V {ry + 5:.1f}" '
        'stroke="#27ae60" stroke-width="2"><title>reference point</title></path>'
    )
    parts.append("</svg>")
    return "\n".join(parts) + "\n"
