"""What the simulated trials of a strategy gave: success counts per candidate pose, their
95 % intervals, the report and its figure."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from apo_kb.planning.strategy import Strategy

__all__ = [
    "CandidateOutcome",
    "Simulation",
    "prediction_plot",
    "unit_axes",
    "wilson_interval",
]


def wilson_interval(successes: int, trials: int, z: float = 1.96) -> tuple[float, float]:
    """The 95 % Wilson score interval of a success rate.

    Example:
        >>> [round(x, 3) for x in wilson_interval(80, 100)]
        [0.711, 0.867]
    """
    if trials == 0:
        return (0.0, 1.0)
    p = successes / trials
    denominator = 1 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    return (max(0.0, centre - half), min(1.0, centre + half))


@dataclass
class CandidateOutcome:
    """What the trials of one candidate pose gave."""

    theta_deg: float
    """The pose's azimuth."""

    elevation_deg: float
    """The pose's elevation."""

    predicted: float
    """Predicted success probability."""

    trials: int = 0
    """Trials run."""

    single_shot: int = 0
    """Single-shot successes."""

    loop: int = 0
    """Loop successes."""

    observations: int = 0
    """Observations made by the loop, summed over its trials."""

    failures: Counter[str] = field(default_factory=Counter)
    """Reasons the trials that failed ended with (the loop's)."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        low, high = wilson_interval(self.single_shot, self.trials)
        l_low, l_high = wilson_interval(self.loop, self.trials)
        return {
            "theta_deg": self.theta_deg,
            "elevation_deg": self.elevation_deg,
            "predicted": round(self.predicted, 6),
            "trials": self.trials,
            "single_shot": {
                "rate": self.single_shot / max(self.trials, 1),
                "ci95": [round(low, 6), round(high, 6)],
            },
            "loop": {
                "rate": self.loop / max(self.trials, 1),
                "ci95": [round(l_low, 6), round(l_high, 6)],
                "mean_observations": self.observations / max(self.trials, 1),
            },
            "failures": dict(sorted(self.failures.items())),
            "agrees": low <= self.predicted <= high,
        }


@dataclass
class Simulation:
    """The simulated execution of one operation's strategy."""

    strategy: Strategy
    """The planned strategy."""

    outcomes: list[CandidateOutcome]
    """Per candidate simulated: the chosen one first, then runners-up."""

    seed: int
    """The seed."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready report."""
        return {
            "operation": self.strategy.operation.instance_id,
            "seed": self.seed,
            "candidates": [o.to_dict() for o in self.outcomes],
        }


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
                f"{sim.strategy.operation.instance_id} theta {o.theta_deg:g}: predicted "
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
