"""Simulated execution: Monte Carlo trials of the observe–adjust–insert loop (section 6.1).

A trial draws the truth: the environment object displaced by its localisation error
(``object_position_sigma_mm`` per horizontal axis, ``object_rotation_sigma_deg`` about
the vertical) and the manipulated object by the robot's positioning error
(``robot_position_sigma_mm`` per axis).  The peg waits just before the hole; the range
finder scans from the candidate pose (:mod:`apo_kb.sensing.lrf`, rays against the
displaced meshes, with noise); each feature is fitted by its kind
(:meth:`apo_kb.primitives.base.Primitive.measure`) to the edge points matched to the
predicted scan's (:mod:`apo_kb.sensing.events`, :mod:`apo_kb.sensing.association`) or
to the points on its face; the fits update each object's prior
(:func:`apo_kb.planning.evaluation.fuse`, with the prediction's priors) to its displacement
in the DOFs to observe, with the measurement rows of
:meth:`apo_kb.primitives.base.Primitive.rows`.

Two procedures are run on the same truths, from the same first observation:

* **single shot** — observe once, move the peg by the estimated relative error (the
  robot adds its error), insert.  This is what the predicted probability models.
* **loop** (section 6.1) — observe; fuse the estimate with the earlier ones (each scan's
  estimate taken as an independent measurement with its own covariance; each move of the
  peg adds the robot's error); then either correct by the fused estimate and insert, or
  move by it and observe again (the arm scans anew, so the rays fall elsewhere).  It
  observes again only when the predicted success after one more scan like the last
  (:func:`~apo_kb.planning.evaluation.success_probability` of the fused covariance plus
  the correcting motion's) is higher than inserting now, and at most ``max_observations``
  times; it always inserts with its best estimate.  After one observation it does exactly
  what the single shot does (the same correction, the same outcome), so with
  ``max_observations`` 1 the two are identical trial by trial.  The paper's loop
  inserts when the estimated maximum error is within the clearance and otherwise
  adjusts and re-observes; inserting *without* correcting by an estimate inside the
  clearance (what this simulator did before) succeeds less often than one look.

Insertion succeeds when the true relative error is within the clearance in every
observed DOF (and the rotation, when observed).  A feature that cannot be fitted ends
the trial with its reason, counted in the report.

This module is the driver; the jobs are in their own modules: running one trial and
sharing many among worker processes (:mod:`~apo_kb.sensing.trials`), the trial's truth,
bodies and beliefs (:mod:`~apo_kb.sensing.trial`), which edge events are a feature's
(:mod:`~apo_kb.sensing.association`), and the report (:mod:`~apo_kb.sensing.outcome`);
each kind of feature fits itself (:meth:`~apo_kb.primitives.base.Primitive.measure`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import trimesh

from apo_kb.instance import PlanningError
from apo_kb.kb import KnowledgeBase
from apo_kb.models.sensor import DepthCamera, Sensor
from apo_kb.planning.evaluation import fit_errors
from apo_kb.planning.strategy import Strategy, context, middle_noise, plan
from apo_kb.sensing.association import expected_events, face_tolerances
from apo_kb.sensing.bodies import SimulatedSensor
from apo_kb.sensing.depth_camera import SimulatedCamera
from apo_kb.sensing.lrf import SimulatedLRF
from apo_kb.sensing.outcome import CandidateOutcome, Simulation
from apo_kb.sensing.trial import rigid_bodies
from apo_kb.sensing.trials import Work, run_trials
from apo_kb.sensor_geometry.scene import RayEngine, default_ray_engine

if TYPE_CHECKING:
    from apo_kb.cluster import Dask

__all__ = ["simulate", "simulated_sensor"]


def simulated_sensor(
    sensor: Sensor, meshes: Mapping[str, trimesh.Trimesh], engine: RayEngine | None = None
) -> SimulatedSensor:
    """The simulated sensor of ``sensor``'s type over ``meshes`` (by rigid body)."""
    chosen = engine or default_ray_engine()
    if isinstance(sensor, DepthCamera):
        return SimulatedCamera(sensor, meshes, chosen)
    return SimulatedLRF(sensor, meshes, chosen)


def simulate(
    kb: KnowledgeBase,
    strategy: Strategy | str,
    *,
    trials: int,
    seed: int,
    max_observations: int = 3,
    candidates: int = 3,
    progress: Callable[[int, int], None] | None = None,
    engine: str | None = None,
    ray_phase: bool = True,
    jobs: int = 1,
    first_trial: int = 0,
    dask: Dask | None = None,
) -> Simulation:
    """Run ``trials`` trials on the strategy's chosen candidate and up to ``candidates - 1``
    runners-up (``engine``: ``embree`` or ``trimesh``; default the fastest installed;
    ``ray_phase``: each scan shifts the rays along the slit by a random fraction of their
    spacing).  ``strategy`` is a planned strategy (from a template or from scratch), or an
    instance id to plan with its defaults first.

    Trial ``k`` of candidate ``i`` draws from its own generator, seeded by
    ``(seed, i, k)``, and the trials are numbered from ``first_trial``: the same seed gives
    the same result, and runs of trials ``0..n-1`` and ``n..2n-1`` together give what one
    run of ``2n`` does.  ``jobs`` worker processes share the trials, or the workers of
    the Dask cluster ``dask`` (:mod:`~apo_kb.sensing.trials`); the result does not depend
    on where they run.

    Raises:
        PlanningError: the task instance cannot be planned, or the strategy was not planned
            against scene geometry.
    """
    s = plan(kb, strategy) if isinstance(strategy, str) else strategy
    if s.geometry is None:
        raise PlanningError(f"{s.instance.id}: the strategy has no scene geometry")
    sensor = kb.sensors[s.instance.sensor].value
    simulated = simulated_sensor(sensor, rigid_bodies(s), engine or s.geometry.engine)
    feasible = [c for c in s.candidates if c.feasible][:candidates]
    tolerances = face_tolerances(s, middle_noise(s, sensor))
    outcomes = []
    total, done = trials * len(feasible), 0
    numbers = range(first_trial, first_trial + trials)
    evaluation = context(s, sensor)
    for index, c in enumerate(feasible):
        outcome = CandidateOutcome(c.pose.theta_deg, c.pose.elevation_deg, c.probability or 0.0)
        expected = expected_events(simulated, c, s.features, tolerances)
        errors, between = fit_errors(c, evaluation)
        work = Work(
            s,
            simulated,
            c,
            expected,
            seed,
            index,
            max_observations,
            ray_phase,
            tolerances,
            errors,
            between,
        )
        for result in run_trials(work, numbers, jobs, dask):
            outcome.add(result)
            done += 1
            if progress:
                progress(done, total)
        outcomes.append(outcome)
    return Simulation(s, outcomes, seed)
