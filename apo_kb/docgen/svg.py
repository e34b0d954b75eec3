"""SVG figures for the HTML catalogue: Gaussian-sphere regions and transition graphs.

Every figure is computed from the engine's results and written with fixed
precision and fixed random seeds, so the same catalogue gives the same bytes.
"""

from __future__ import annotations

from collections.abc import Mapping
from xml.sax.saxutils import escape

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact import TranslationAnalysis
from apo_kb.report.text import sextuplet
from apo_kb.tolerance import TOL
from apo_kb.transitions.graph import TransitionTable
from apo_kb.transitions.groups import GroupKey

__all__ = ["graph_svg", "sphere_svg"]

FloatArray = NDArray[np.float64]

# A fixed view: rotate the sphere so that x points right-down, y right-up, z up.
_YAW, _PITCH = np.radians(-35.0), np.radians(20.0)
_VIEW = np.array(
    [[np.cos(_YAW), -np.sin(_YAW), 0.0], [np.sin(_YAW), np.cos(_YAW), 0.0], [0.0, 0.0, 1.0]]
)
_VIEW = (
    np.array(
        [[1.0, 0, 0], [0, np.cos(_PITCH), -np.sin(_PITCH)], [0, np.sin(_PITCH), np.cos(_PITCH)]]
    )
    @ _VIEW
)


def _project(v: FloatArray, centre: float, radius: float) -> tuple[FloatArray, FloatArray]:
    """Orthographic projection: screen x, y and depth (> 0 in front)."""
    r = v @ _VIEW.T
    xy = np.stack([centre + radius * r[:, 0], centre - radius * r[:, 2]], axis=1)
    return xy, -r[:, 1]


def _region_points(t: TranslationAnalysis, count: int = 1500) -> FloatArray:
    """Unit directions sampling the admissible region ``(L ⊕ cone(generators)) ∩ S²``."""
    dim_l = t.triplet[0]
    gens = t.generators
    if dim_l == 0 and len(gens) == 0:
        return np.zeros((0, 3))
    rng = np.random.default_rng(0)
    v = np.zeros((count, 3))
    if dim_l:
        v += rng.normal(size=(count, dim_l)) @ t.maintaining
    if len(gens):
        v += rng.exponential(size=(count, len(gens))) ** 2 @ gens
    norms = np.linalg.norm(v, axis=1)
    keep = norms > TOL.length  # a zero combination has no direction
    unit: FloatArray = v[keep] / norms[keep, None]
    return unit


def sphere_svg(t: TranslationAnalysis, title: str, size: int = 220) -> str:
    """The admissible region of a translational state on the Gaussian sphere, with its normals."""
    c, r = size / 2, size / 2 - 18
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" '
        f'viewBox="0 0 {size} {size}" role="img" aria-label="{escape(title)}">',
        f"<title>{escape(title)}</title>",
        f'<circle cx="{c}" cy="{c}" r="{r}" fill="#f4f6f8" stroke="#6b7785" stroke-width="1"/>',
    ]
    equator = np.array([[np.cos(a), np.sin(a), 0.0] for a in np.linspace(0, 2 * np.pi, 73)])
    xy, depth = _project(equator, c, r)
    for (x0, y0), (x1, y1), d in zip(xy[:-1], xy[1:], depth[:-1], strict=True):
        dash = "" if d >= 0 else ' stroke-dasharray="2 3"'
        parts.append(
            f'<line x1="{x0:.1f}" y1="{y0:.1f}" x2="{x1:.1f}" y2="{y1:.1f}" '
            f'stroke="#b8c0c8"{dash}/>'
        )
    normals: FloatArray = (
        np.unique(np.round(t.unit_normals, 6), axis=0) if len(t.unit_normals) else np.zeros((0, 3))
    )
    for n in normals:
        (x, y), d = (v[0] for v in _project(np.array([n]), c, r))
        parts.append(
            f'<line x1="{c}" y1="{c}" x2="{x:.1f}" y2="{y:.1f}" stroke="#c0392b" '
            f'stroke-width="1.5" opacity="{1.0 if d >= 0 else 0.5}"/>'
        )
        parts.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="3" fill="#c0392b"/>')
    points = _region_points(t)
    if len(points):
        xy, depth = _project(points, c, r)
        dots = np.unique(np.round(np.column_stack([xy, depth >= 0]), 1), axis=0)
        isolated = t.triplet[0] + t.triplet[1] <= 1  # the region is one or two points
        radius = 4.5 if isolated else 1.6
        for x, y, front in sorted(dots.tolist(), key=lambda d: (d[2], d[1], d[0])):
            colour = "#1f77b4" if front else "#9cc3e6"
            parts.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{radius}" fill="{colour}"/>')
    for label, axis in (("x", [1.0, 0, 0]), ("y", [0, 1.0, 0]), ("z", [0, 0, 1.0])):
        (x, y), _ = (v[0] for v in _project(np.array([axis]) * 1.12, c, r))
        parts.append(
            f'<text x="{x:.1f}" y="{y:.1f}" font-size="11" fill="#333" '
            f'text-anchor="middle">{label}</text>'
        )
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def graph_svg(table: TransitionTable, letters: Mapping[GroupKey, str]) -> str:
    """The transition graph: states in columns by maintaining DOFs, vision transitions in red."""
    states = table.enumeration.state_keys
    columns: dict[int, list[tuple[int, ...]]] = {}
    for s in states:
        columns.setdefault(s[0], []).append(s)
    col_w, row_h, box_w, box_h = 230, 46, 150, 26
    height = max(len(v) for v in columns.values()) * row_h + 60
    width = len(columns) * col_w + 40
    pos: dict[tuple[int, ...], tuple[float, float]] = {}
    for ci, m in enumerate(sorted(columns, reverse=True)):
        for ri, s in enumerate(sorted(columns[m], reverse=True)):
            pos[s] = (30 + ci * col_w + box_w / 2, 40 + ri * row_h + box_h / 2)
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}" role="img" aria-label="transition graph">',
        "<title>Transition graph: vision-needing transitions in red</title>",
        '<defs><marker id="arrow" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="7" '
        'markerHeight="7" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" '
        'fill="#7f8c8d"/></marker><marker id="arrow-v" viewBox="0 0 10 10" refX="10" refY="5" '
        'markerWidth="7" markerHeight="7" orient="auto-start-reverse"><path '
        'd="M0,0 L10,5 L0,10 z" fill="#c0392b"/></marker></defs>',
    ]
    for ci, m in enumerate(sorted(columns, reverse=True)):
        parts.append(
            f'<text x="{30 + ci * col_w + box_w / 2:.1f}" y="18" font-size="12" '
            f'text-anchor="middle" fill="#555">{m} maintaining</text>'
        )
    drawn: set[tuple[tuple[int, ...], tuple[int, ...], bool]] = set()
    for case in sorted(table.cases, key=lambda c: (c.needs_vision, c.initial, c.final)):
        key = (case.initial, case.final, case.needs_vision)
        if key in drawn:
            continue
        drawn.add(key)
        (x0, y0), (x1, y1) = pos[case.initial], pos[case.final]
        bend = 40 if x0 == x1 else 0
        sx, ex = (x0 + box_w / 2, x1 - box_w / 2) if x1 > x0 else (x0 + box_w / 2, x1 + box_w / 2)
        colour, marker, w = (
            ("#c0392b", "arrow-v", 2.0) if case.needs_vision else ("#95a5a6", "arrow", 1.0)
        )
        mx, my = (sx + ex) / 2 + bend, (y0 + y1) / 2
        group = letters.get(case.group, "") if case.group is not None else ""
        tip = f"{sextuplet(case.initial)} -> {sextuplet(case.final)}"
        tip += f": vision, group {group}" if case.needs_vision else ": no vision"
        parts.append(
            f'<path d="M{sx:.1f},{y0:.1f} Q{mx:.1f},{my:.1f} {ex:.1f},{y1:.1f}" '
            f'fill="none" stroke="{colour}" stroke-width="{w}" '
            f'marker-end="url(#{marker})"><title>{escape(tip)}</title></path>'
        )
    for s, (x, y) in sorted(pos.items(), reverse=True):
        parts.append(
            f'<rect x="{x - box_w / 2:.1f}" y="{y - box_h / 2:.1f}" width="{box_w}" '
            f'height="{box_h}" rx="5" fill="#ffffff" stroke="#34495e"/>'
        )
        parts.append(
            f'<text x="{x:.1f}" y="{y + 4:.1f}" font-size="12" text-anchor="middle" '
            f'font-family="monospace">{sextuplet(s)}</text>'
        )
    parts.append("</svg>")
    return "\n".join(parts) + "\n"
