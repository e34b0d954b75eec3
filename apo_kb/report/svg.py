"""Figures of the results as SVG: a strategy's candidates seen from above, and observed
against predicted success of simulated candidates (issue 11, step 3).  Pure functions
of the results; the CLI writes them, the docs site embeds them.
"""

from __future__ import annotations

from collections.abc import Callable
from xml.sax.saxutils import escape

import numpy as np

from apo_kb.planning.strategy import Strategy
from apo_kb.report.geometry_svg import silhouette, silhouette_path
from apo_kb.sensing.outcome import Simulation, wilson_interval

__all__ = ["prediction_plot", "strategy_svg", "unit_axes"]


def strategy_svg(strategy: Strategy, size: int = 480) -> str:
    """The scene from above (each object's silhouette), candidates coloured by outcome,
    the chosen one marked."""
    assert strategy.geometry is not None, "a planned strategy has its geometry"
    meshes = strategy.geometry.meshes
    bounds = np.array([m.bounds for m in meshes.values()])
    poses = [c.pose.origin for c in strategy.candidates]
    xy = (
        np.concatenate([bounds[:, :, :2].reshape(-1, 2), np.array(poses)[:, :2]])
        if poses
        else bounds[:, :, :2].reshape(-1, 2)
    )
    low, high = xy.min(axis=0) - 20, xy.max(axis=0) + 20
    scale = (size - 40) / float(max(high - low))

    def sx(x: float) -> float:
        return float(20 + (x - low[0]) * scale)

    def sy(y: float) -> float:
        return float(size - 20 - (y - low[1]) * scale)

    title = f"{strategy.instance.id}: sensor candidates seen from above"
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" '
        f'viewBox="0 0 {size} {size}" role="img" aria-label="{escape(title)}">',
        f"<title>{escape(title)}</title>",
        f'<rect width="{size}" height="{size}" fill="#ffffff"/>',
    ]
    for name, mesh in sorted(meshes.items(), key=lambda kv: kv[1].bounds[1][2]):
        outline = silhouette_path(silhouette(mesh, (0, 1)), sx, sy)
        parts.append(
            f'<path d="{outline}" fill="#dfe6ec" stroke="#7f8c8d" fill-opacity="0.6" '
            f'fill-rule="evenodd"><title>{escape(name)}</title></path>'
        )
    for f in strategy.features:
        parts.append(
            f'<circle cx="{sx(f.centre[0]):.1f}" cy="{sy(f.centre[1]):.1f}" r="3" '
            f'fill="#8e44ad"><title>feature {escape(f.id)}</title></circle>'
        )
    chosen = strategy.chosen
    for c in sorted(strategy.candidates, key=lambda c: c.pose.theta_deg):
        x, y = c.pose.origin[:2]
        colour = "#27ae60" if c.feasible else "#c0392b"
        tip = f"theta {c.pose.theta_deg:g}: " + (
            f"P = {c.probability:.4f}" if c.feasible else c.rejected
        )
        parts.append(
            f'<circle cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="4" fill="{colour}">'
            f"<title>{escape(tip)}</title></circle>"
        )
    if chosen is not None:
        x, y = chosen.pose.origin[:2]
        tx, ty = (chosen.pose.origin + chosen.pose.standoff_mm * chosen.pose.view)[:2]
        parts.append(
            f'<line x1="{sx(x):.1f}" y1="{sy(y):.1f}" x2="{sx(tx):.1f}" y2="{sy(ty):.1f}" '
            'stroke="#2c3e50" stroke-width="1.5" stroke-dasharray="4 3"/>'
        )
        parts.append(
            f'<circle cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="8" fill="none" '
            'stroke="#2c3e50" stroke-width="2"><title>chosen</title></circle>'
        )
    legend = [("#27ae60", "feasible"), ("#c0392b", "rejected"), ("#8e44ad", "feature")]
    for i, (colour, label) in enumerate(legend):
        parts.append(
            f'<circle cx="{30 + i * 90}" cy="16" r="5" fill="{colour}"/>'
            f'<text x="{40 + i * 90}" y="20" font-size="12">{label}</text>'
        )
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def unit_axes(
    size: int, pad: int, names: tuple[str, str], x_label: str, y_label: str
) -> tuple[list[str], Callable[[float], float], Callable[[float], float]]:
    """The frame of an SVG plot of one rate against another, both 0-1: the opening
    elements (the frame, the diagonal where the two agree, the axis labels and ticks)
    and the maps from a rate to the x and y coordinates.  ``names``: the figure's
    accessible name and its title."""
    label, title = names
    span = size - 2 * pad

    def x(v: float) -> float:
        return pad + v * span

    def y(v: float) -> float:
        return size - pad - v * span

    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" '
        f'viewBox="0 0 {size} {size}" role="img" aria-label="{label}">',
        f"<title>{title}</title>",
        f'<rect width="{size}" height="{size}" fill="#ffffff"/>',
        f'<rect x="{pad}" y="{pad}" width="{span}" height="{span}" fill="none" stroke="#7f8c8d"/>',
        f'<line x1="{x(0)}" y1="{y(0)}" x2="{x(1)}" y2="{y(1)}" stroke="#bdc3c7" '
        'stroke-dasharray="4 3"/>',
        f'<text x="{size / 2}" y="{size - 12}" font-size="12" '
        f'text-anchor="middle">{x_label}</text>',
        f'<text x="14" y="{size / 2}" font-size="12" text-anchor="middle" '
        f'transform="rotate(-90 14 {size / 2})">{y_label}</text>',
    ]
    for tick in (0.0, 0.5, 1.0):
        parts.append(
            f'<text x="{x(tick):.1f}" y="{size - pad + 16}" font-size="10" '
            f'text-anchor="middle">{tick:g}</text>'
        )
        parts.append(
            f'<text x="{pad - 8}" y="{y(tick) + 3:.1f}" font-size="10" '
            f'text-anchor="end">{tick:g}</text>'
        )
    return parts, x, y


def prediction_plot(simulations: list[Simulation], size: int = 420) -> str:
    """SVG: observed single-shot success (with its 95 % interval) against predicted, one point
    per simulated candidate, and the diagonal where they agree."""
    names = (
        "predicted against observed success",
        "Predicted against observed success (single shot, 95 % Wilson intervals)",
    )
    parts, x, y = unit_axes(size, 50, names, "predicted", "observed")
    for sim in simulations:
        for o in sim.outcomes:
            rate = o.single_shot / max(o.trials, 1)
            low, high = wilson_interval(o.single_shot, o.trials)
            colour = "#27ae60" if low <= o.predicted <= high else "#c0392b"
            tip = (
                f"{sim.strategy.instance.id} theta {o.theta_deg:g}: predicted "
                f"{o.predicted:.3f}, observed {rate:.3f} [{low:.3f}, {high:.3f}]"
            )
            parts.append(
                f'<line x1="{x(o.predicted):.1f}" y1="{y(low):.1f}" '
                f'x2="{x(o.predicted):.1f}" y2="{y(high):.1f}" stroke="{colour}"/>'
            )
            parts.append(
                f'<circle cx="{x(o.predicted):.1f}" cy="{y(rate):.1f}" r="4" '
                f'fill="{colour}"><title>{tip}</title></circle>'
            )
    parts.append("</svg>")
    return "\n".join(parts) + "\n"
