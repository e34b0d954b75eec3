"""What the simulated trials of a strategy gave: success counts per candidate pose, their
95 % intervals and the report (its figure is :func:`apo_kb.report.svg.prediction_plot`)."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from apo_kb.planning.strategy import Strategy

__all__ = [
    "CandidateOutcome",
    "Simulation",
    "TrialResult",
    "paired_worse_p",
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


def paired_worse_p(lost: int, won: int) -> float:
    """One-sided exact McNemar test that a procedure is worse than another run on the same
    trials: the chance of at least ``lost`` trials it lost (the other succeeded, it failed)
    among the ``lost + won`` where the two differ, were each as likely either way.

    Example:
        >>> round(paired_worse_p(8, 1), 4), paired_worse_p(0, 0)
        (0.0195, 1.0)
    """
    n = lost + won
    return sum(math.comb(n, k) for k in range(lost, n + 1)) / 2**n if n else 1.0


@dataclass(frozen=True)
class TrialResult:
    """What one trial gave."""

    single_shot: bool
    """The single shot inserted within the clearance."""

    loop: bool
    """The loop inserted within the clearance."""

    observations: int
    """Scans the loop made."""

    failure: str | None
    """Why the loop's trial failed (None when it succeeded)."""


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

    loop_lost: int = 0
    """Trials where the single shot succeeded and the loop failed."""

    loop_won: int = 0
    """Trials where the loop succeeded and the single shot failed."""

    observations: int = 0
    """Observations made by the loop, summed over its trials."""

    failures: Counter[str] = field(default_factory=Counter)
    """Reasons the trials that failed ended with (the loop's)."""

    def add(self, result: TrialResult) -> None:
        """Count one trial's result."""
        self.trials += 1
        self.single_shot += result.single_shot
        self.loop += result.loop
        self.loop_lost += result.single_shot and not result.loop
        self.loop_won += result.loop and not result.single_shot
        self.observations += result.observations
        if result.failure is not None:
            self.failures[result.failure] += 1

    @property
    def single_shot_rate(self) -> float:
        """The single shot's success rate."""
        return self.single_shot / max(self.trials, 1)

    @property
    def single_shot_ci95(self) -> tuple[float, float]:
        """The single shot's 95 % interval (Wilson)."""
        return wilson_interval(self.single_shot, self.trials)

    @property
    def loop_rate(self) -> float:
        """The loop's success rate."""
        return self.loop / max(self.trials, 1)

    @property
    def loop_worse_p(self) -> float:
        """How likely the loop's losses to the single shot on the same trials would be were
        it no worse (:func:`paired_worse_p`): small when the loop is worse."""
        return paired_worse_p(self.loop_lost, self.loop_won)

    @property
    def mean_observations(self) -> float:
        """Observations the loop made per trial."""
        return self.observations / max(self.trials, 1)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        low, high = self.single_shot_ci95
        l_low, l_high = wilson_interval(self.loop, self.trials)
        return {
            "theta_deg": self.theta_deg,
            "elevation_deg": self.elevation_deg,
            "predicted": round(self.predicted, 6),
            "trials": self.trials,
            "single_shot": {
                "rate": self.single_shot_rate,
                "ci95": [round(low, 6), round(high, 6)],
            },
            "loop": {
                "rate": self.loop_rate,
                "ci95": [round(l_low, 6), round(l_high, 6)],
                "mean_observations": self.mean_observations,
                "lost": self.loop_lost,
                "won": self.loop_won,
                "worse_p": round(self.loop_worse_p, 6),
            },
            "failures": dict(sorted(self.failures.items())),
            "agrees": low <= self.predicted <= high,
        }


@dataclass
class Simulation:
    """The simulated execution of one task instance's strategy."""

    strategy: Strategy
    """The planned strategy."""

    outcomes: list[CandidateOutcome]
    """Per candidate simulated: the chosen one first, then runners-up."""

    seed: int
    """The seed."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready report."""
        return {
            "instance": self.strategy.instance.id,
            "seed": self.seed,
            "candidates": [o.to_dict() for o in self.outcomes],
        }
