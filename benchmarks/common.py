"""What several benchmarks share: the median time of a few runs, and log-log line plots as
SVG for the scaling curves (no plotting library: the figures are a few polylines)."""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable


def median_seconds(function: Callable[[], object], repeat: int = 3) -> float:
    """The median wall time of ``repeat`` calls of ``function``."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd")
"""One colour per series, in order."""


def loglog_svg(
    title: str,
    x_label: str,
    y_label: str,
    series: dict[str, list[tuple[float, float]]],
    size: int = 420,
) -> str:
    """A log-log line plot of each series (``y_label`` against ``x_label``); each point
    carries its values as a tooltip."""
    pad = 56
    xs = [x for points in series.values() for x, _ in points]
    ys = [y for points in series.values() for _, y in points]
    lx, hx = math.floor(math.log10(min(xs))), math.ceil(math.log10(max(xs)))
    ly, hy = math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys)))
    hx, hy = max(hx, lx + 1), max(hy, ly + 1)
    span = size - 2 * pad

    def px(v: float) -> float:
        return pad + (math.log10(v) - lx) / (hx - lx) * span

    def py(v: float) -> float:
        return size - pad - (math.log10(v) - ly) / (hy - ly) * span

    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" '
        f'viewBox="0 0 {size} {size}" role="img" aria-label="{title}">',
        f"<title>{title}</title>",
        f'<rect width="{size}" height="{size}" fill="#ffffff"/>',
        f'<rect x="{pad}" y="{pad}" width="{span}" height="{span}" fill="none" stroke="#7f8c8d"/>',
        f'<text x="{size / 2}" y="{size - 14}" font-size="12" text-anchor="middle">'
        f"{x_label}</text>",
        f'<text x="14" y="{size / 2}" font-size="12" text-anchor="middle" '
        f'transform="rotate(-90 14 {size / 2})">{y_label}</text>',
        f'<text x="{size / 2}" y="24" font-size="13" text-anchor="middle">{title}</text>',
    ]
    for e in range(lx, hx + 1):
        parts.append(
            f'<text x="{px(10.0**e):.1f}" y="{size - pad + 16}" font-size="10" '
            f'text-anchor="middle">{10.0**e:g}</text>'
        )
    for e in range(ly, hy + 1):
        parts.append(
            f'<text x="{pad - 6}" y="{py(10.0**e) + 3:.1f}" font-size="10" '
            f'text-anchor="end">{10.0**e:g}</text>'
        )
    for i, (name, points) in enumerate(series.items()):
        colour = COLOURS[i % len(COLOURS)]
        line = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in points)
        parts.append(f'<polyline points="{line}" fill="none" stroke="{colour}"/>')
        for x, y in points:
            parts.append(
                f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{colour}">'
                f"<title>{name}: {x:g}, {y:.4g}</title></circle>"
            )
        parts.append(
            f'<text x="{pad + 8}" y="{pad + 16 + 14 * i}" font-size="11" fill="{colour}">'
            f"{name}</text>"
        )
    parts.append("</svg>")
    return "\n".join(parts) + "\n"
