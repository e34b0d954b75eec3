"""Running trials: one trial's single shot and loop (:func:`run_trial`), and many trials
in worker processes (:func:`run_trials`) with the same results as in one.

Each trial draws from its own generator, seeded by ``(seed, candidate index, trial
number)``, so a trial's outcome does not depend on which process runs it or on what
ran before it.  :func:`run_trials` gives the results in trial order, whatever the number
of workers.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from apo_kb.cluster import Dask

from apo_kb.parallel import shared_map
from apo_kb.planning.candidates import Candidate
from apo_kb.planning.insertion import success_probability
from apo_kb.planning.strategy import Strategy
from apo_kb.primitives.fits import FittingError
from apo_kb.sensing.association import Expected
from apo_kb.sensing.bodies import SimulatedSensor
from apo_kb.sensing.outcome import TrialResult
from apo_kb.sensing.trial import Expectation, Observation, Trial

__all__ = ["Work", "run_trial", "run_trials"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Work:
    """What every trial of one candidate pose needs."""

    strategy: Strategy
    """The planned strategy."""

    sensor: SimulatedSensor
    """The simulated sensor, against the trial's rigid bodies."""

    candidate: Candidate
    """The pose simulated."""

    expected: Expected
    """Each feature's edge events in the predicted scan."""

    seed: int
    """The run's seed."""

    index: int
    """The candidate's rank among those simulated (part of each trial's seed)."""

    max_observations: int = 3
    """The loop's most scans."""

    ray_phase: bool = True
    """Each scan shifts the rays along the slit by a random fraction of their spacing."""

    face_tolerances: dict[str, float] = field(default_factory=dict)
    """Edge feature id → how far from its face a point may lie and be the face's
    (:func:`~apo_kb.sensing.association.face_tolerances`, worked out once per run)."""

    fit_errors: dict[str, Expectation] = field(default_factory=dict)
    """Feature id → the mean and covariance of the errors the prediction expects of its fit
    in every scan (:func:`~apo_kb.planning.evaluation.feature_errors`), by which the loop
    decides whether to observe again."""

    fit_between: dict[tuple[str, str], FloatArray] = field(default_factory=dict)
    """Pairs of one object's edges → the covariance of their fits' errors together
    (:func:`~apo_kb.planning.evaluation.between_features`)."""


def run_trials(
    work: Work, numbers: Sequence[int], jobs: int = 1, dask: Dask | None = None
) -> Iterator[TrialResult]:
    """The results of trials ``numbers``, in that order, run in ``jobs`` worker processes
    (:func:`~apo_kb.parallel.forked_map`: they inherit the strategy and the scene's ray
    caster by forking, so only trial numbers and results cross between processes), or on
    the workers of the Dask cluster ``dask`` (:func:`~apo_kb.cluster.dask_map`: the work
    is sent to each worker once)."""
    work.sensor.build()  # in this process: forked workers must not build Embree scenes
    yield from shared_map(partial(run_trial, work), numbers, jobs, dask)


def run_trial(work: Work, number: int) -> TrialResult:
    """Trial ``number``: the single shot and the observe–adjust–insert loop from the same
    first observation of the same truth."""
    rng = np.random.default_rng([work.seed, work.index, number])
    t = Trial(
        work.strategy,
        work.sensor,
        rng,
        work.face_tolerances,
        work.ray_phase,
        work.fit_errors,
        work.fit_between,
    )
    c, expected, limit = work.candidate, work.expected, work.max_observations
    seen = _attempt(t, c, expected)
    single = False
    if not isinstance(seen, FittingError):  # single shot: correct by it, insert
        single = t.inserted_after(seen.estimate)
    k = len(t.q)
    lever = t.s.lever_mm
    clearance = t.s.instance.entry.clearance_mm

    def success(error: Expectation) -> float:  # of correcting by the estimate, inserting
        mean, covariance = error
        covariance = covariance + t.observed(t.robot_prior)
        return success_probability(covariance, k, clearance, lever, -mean)

    def inserted(count: int, ok: bool) -> TrialResult:
        failure = None if ok else "inserted outside the clearance"
        return TrialResult(single, ok, count, failure)

    for count in range(1, limit + 1):
        if count > 1:
            seen = _attempt(t, c, expected)
        if isinstance(seen, FittingError) and count == 1:
            return TrialResult(single, False, count, f"fit failed: {seen}")
        if isinstance(seen, FittingError):
            # a later scan that cannot be fitted adds nothing: insert where the earlier
            # estimates have put the object (before, the trial was counted as failed,
            # so the loop did worse than one look where fits fail at random)
            return inserted(count, t.within(t.true_error()))
        estimate = seen.estimate
        # observe again only when one more scan like this one is predicted to help: it
        # narrows the estimate's spread, but weighs the fits' misreads more against the
        # prior, which every scan repeats (until 2026-12-18 the loop decided by the
        # covariance the fits claim, without their mean errors)
        if count == limit or success(seen.forecast) <= success(seen.error):
            if count == 1:  # the single shot's own action: its outcome
                return inserted(count, single)
            t.move(estimate)  # correct by the best estimate, insert
            return inserted(count, t.within(t.true_error()))
        t.move(estimate)
        t.phase = t.draw_phase()  # the arm scans anew
    raise AssertionError("the loop ends by its last observation")  # pragma: no cover


def _attempt(t: Trial, c: Candidate, expected: Expected) -> Observation | FittingError:
    """One observation, or why a feature could not be fitted."""
    try:
        return t.observe(c, expected)
    except FittingError as error:
        return error
