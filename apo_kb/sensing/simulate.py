"""Simulated execution: Monte Carlo trials of the observe–adjust–insert loop (section 6.1).

A trial draws the truth: the environment object displaced by its localisation error
(``object_position_sigma_mm`` per horizontal axis, ``object_rotation_sigma_deg`` about
the vertical) and the manipulated object by the robot's positioning error
(``robot_position_sigma_mm`` per axis).  The peg waits just before the hole; the range
finder scans from the candidate pose (:mod:`apo_kb.sensing.lrf`, rays against the
displaced meshes, with noise); each feature is fitted (:mod:`apo_kb.sensing.fitting`) to
the edge points matched to the predicted scan's; the fits update each object's prior
(:func:`apo_kb.planning.evaluation.fuse`, with the prediction's priors) to its displacement
in the DOFs to observe, with the measurement rows of
:func:`apo_kb.planning.evaluation.measurement_rows`.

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
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray

from apo_kb.contact.subspace import complement_basis
from apo_kb.kb import KnowledgeBase
from apo_kb.models.sensor import Noise
from apo_kb.planning.candidates import Candidate
from apo_kb.planning.evaluation import (
    fuse,
    measurement_rows,
    observe_basis,
    priors,
    success_probability,
)
from apo_kb.planning.instantiate import PlanningError
from apo_kb.planning.strategy import Strategy, plan
from apo_kb.sensing.fitting import (
    CircleFit,
    EdgeEvents,
    FittingError,
    edge_events,
    fit_circle,
    fit_line,
    fit_plane,
)
from apo_kb.sensing.lrf import ScanLine, SimulatedLRF
from apo_kb.sensor_geometry.features import (
    PlannedFeature,
    displacement_reach,
    face_patch,
    feature_reaches,
    patch_margin,
    search_window,
)
from apo_kb.sensor_geometry.scene import pose_matrix
from apo_kb.tolerance import TOL

__all__ = [
    "CandidateOutcome",
    "Simulation",
    "edge_distance",
    "expected_events",
    "prediction_plot",
    "simulate",
    "wilson_interval",
]

FloatArray = NDArray[np.float64]

EDGE_STEP_MM = 0.25
"""Height step along a laser line that counts as an edge."""

OUTLIER_SIGMAS = 3.0
"""A face's point this many noise deviations off the median level is not the face's."""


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


class _Trial:
    """The truth of one trial and the machinery to observe it."""

    def __init__(
        self, s: Strategy, lrf: SimulatedLRF, rng: np.random.Generator, ray_phase: bool = True
    ) -> None:
        op = s.operation
        u = op.instance.uncertainty
        self.s, self.lrf, self.rng = s, lrf, rng
        self.q = observe_basis(op.need.observe_translation)
        self.rotation = op.need.observe_rotation
        self.lever = s.lever_mm or 1.0
        self.env_slot, self.manip_slot = op.environment, op.manipulated
        self.sigma_robot = u.robot_position_sigma_mm
        self.t_env = np.array([*rng.normal(0, u.object_position_sigma_mm, 2), 0.0])
        self.r_env = (
            rng.normal(0, math.radians(u.object_rotation_sigma_deg)) if self.rotation else 0.0
        )
        self.t_manip = rng.normal(0, self.sigma_robot, 3)
        self.r_manip = rng.normal(0, self.sigma_robot / self.lever) if self.rotation else 0.0
        self.env_prior, self.robot_prior = priors(u, self.q, self.rotation, s.lever_mm)
        # what is believed about each object's displacement in the observed DOFs (mean,
        # covariance): the priors at first; each scan updates them with its own measurements
        # only (the prior enters once), and each move shifts the manipulated object's by the
        # command (the robot knows its commands, not their errors) and widens it by its error
        zero = np.zeros(len(self.robot_prior))
        self.beliefs: dict[str, tuple[FloatArray, FloatArray]] = {
            self.env_slot: (zero, self.env_prior),
            self.manip_slot: (zero, self.robot_prior),
        }
        # how far a feature may be from where it is expected: three deviations of the
        # position errors (and of the rotation's, at the farthest feature), plus a margin
        errors = (
            s.features,
            u.object_position_sigma_mm,
            self.sigma_robot,
            u.object_rotation_sigma_deg,
            self.rotation,
        )
        self.window = search_window(displacement_reach(*errors))
        # a small face's points are taken as far from its boundary as its object's errors
        # and the sensor's may move them
        own = feature_reaches(s.features, self.manip_slot, u, self.rotation, s.lever_mm)
        self.margins = {k: patch_margin(v, lrf.sensor.noise) for k, v in own.items()}
        self.outlier_mm = OUTLIER_SIGMAS * _point_sigma(lrf.sensor.noise, 0.0)
        # where the rays fall along the slit, as a fraction of their spacing: the sensor's
        # arm does not place the rays to a fraction of their spacing, so each scan draws it
        # (the first here; the loop draws it again before each further scan)
        self.ray_phase = ray_phase
        self.phase = self.draw_phase()

    def draw_phase(self) -> float:
        """Where the rays fall along the slit, as a fraction of their spacing."""
        return float(self.rng.uniform(-0.5, 0.5)) if self.ray_phase else 0.0

    def _offsets(self) -> dict[str, FloatArray]:
        return {
            ENVIRONMENT: pose_matrix(list(self.t_env), [0.0, 0.0, math.degrees(self.r_env)]),
            MANIPULATED: pose_matrix(list(self.t_manip), [0.0, 0.0, math.degrees(self.r_manip)]),
        }

    def true_error(self) -> FloatArray:
        """Relative error in the observed DOFs (environment minus manipulated), then rotation."""
        t = self.q @ (self.t_env - self.t_manip)
        return np.array([*t, self.r_env - self.r_manip]) if self.rotation else t

    def within(self, error: FloatArray) -> bool:
        c = self.s.operation.instance.clearance_mm
        k = len(self.q)
        ok = bool(np.all(np.abs(error[:k]) <= c))
        return ok and (not self.rotation or abs(float(error[k])) <= c / self.lever)

    def observe(self, c: Candidate, expected: Expected) -> Observation:
        """Update the beliefs with one scan; return the estimated relative error, its
        covariance, and the covariance one more such scan after correcting would leave.

        On the first scan (the priors as beliefs) this is what the prediction computes for
        the pose, before the correcting motion.

        Raises:
            FittingError: a feature could not be fitted (its reason is the message).
        """
        p = c.pose
        shift = self.phase * p.ray_spacing_mm * p.slit
        p = replace(p, origin=p.origin + shift, camera=p.camera + shift, scan=p.scan + shift)
        lines = self.lrf.scan(p, self.rng, self._offsets())
        edges = _match(edge_events(lines, EDGE_STEP_MM), expected, self.window)
        edge_outlier_mm = OUTLIER_SIGMAS * _point_sigma(self.lrf.sensor.noise, p.ray_spacing_mm)
        forecast = np.zeros_like(self.robot_prior)
        for slot in sorted({f.slot for f in self.s.features}):
            parts = [
                _measure(
                    f,
                    lines,
                    edges.get(f.id, np.zeros((0, 3))),
                    (self.window, self.margins[f.id]),
                    self.q,
                    self.rotation,
                    self.outlier_mm,
                    edge_outlier_mm,
                )
                for f in self.s.features
                if f.slot == slot
            ]
            rows = np.concatenate([r for r, _, _ in parts])
            values = np.concatenate([v for _, v, _ in parts])
            noise = _block_diagonal([n for _, _, n in parts])
            # what the features do not fix stays at the belief's mean (at first the prior's:
            # no displacement), as in the prediction, which uses the same priors and update
            mean, belief = self.beliefs[slot]
            gain, posterior = fuse(belief, rows, noise)
            self.beliefs[slot] = (mean + gain @ (values - rows @ mean), posterior)
            widened = posterior + (self.robot_prior if slot == self.manip_slot else 0.0)
            forecast = forecast + fuse(widened, rows, noise)[1]
        # an object no feature observes keeps its belief (the peg's widened by the move)
        observed = {f.slot for f in self.s.features}
        for slot, widening in ((self.env_slot, 0.0), (self.manip_slot, self.robot_prior)):
            if slot not in observed:
                forecast = forecast + self.beliefs[slot][1] + widening
        (env, env_cov), (manip, manip_cov) = (
            self.beliefs[self.env_slot],
            self.beliefs[self.manip_slot],
        )
        return np.asarray(env - manip), env_cov + manip_cov, forecast

    def move(self, correction: FloatArray) -> None:
        """The robot moves the peg by ``correction`` (in the observed DOFs), with its error."""
        k = len(self.q)
        mean, belief = self.beliefs[self.manip_slot]
        self.beliefs[self.manip_slot] = (mean + correction, belief + self.robot_prior)
        self.t_manip = (
            self.t_manip + self.q.T @ correction[:k] + self.rng.normal(0, self.sigma_robot, 3)
        )
        if self.rotation:
            self.r_manip += float(correction[k]) + self.rng.normal(0, self.sigma_robot / self.lever)


def _point_sigma(noise: Noise, spacing_mm: float) -> float:
    """A measured point's deviation in any direction, at most: the noise, and for an edge
    point where the edge falls between two rays ``spacing_mm`` apart (0 for a face)."""
    return math.sqrt(noise.sigma_range_mm**2 + noise.sigma_lateral_mm**2 + spacing_mm**2 / 12)


def edge_distance(f: PlannedFeature, points: FloatArray) -> FloatArray:
    """Distance of edge points from a feature's nominal edge (inf for non-edge features)."""
    height = np.abs(points[:, 2] - f.centre[2])
    if f.kind == "straight_edge" and f.direction is not None:
        u = f.direction[:2] / np.linalg.norm(f.direction[:2])
        rel = points[:, :2] - f.centre[:2]
        across = np.abs(rel @ np.array([-u[1], u[0]]))
        beyond = np.maximum(np.abs(rel @ u) - f.size / 2, 0.0)
        return np.asarray(np.hypot(np.hypot(across, beyond), height))
    if f.kind == "circular_edge":
        radial = np.abs(np.linalg.norm(points[:, :2] - f.centre[:2], axis=1) - f.size)
        return np.asarray(np.hypot(radial, height))
    return np.full(len(points), np.inf)


ENVIRONMENT, MANIPULATED, FIXED = "environment", "manipulated", "fixed"
"""The rigid bodies of a trial: the objects bound to environment slots move together by
the localisation error, those bound to the manipulated slot by the robot's; the rest of the
scene stays."""


def rigid_bodies(s: Strategy) -> dict[str, trimesh.Trimesh]:
    """The scene's meshes concatenated into the trial's rigid bodies."""
    assert s.geometry is not None
    op = s.operation
    body = {
        name: MANIPULATED if b.slot == op.manipulated else ENVIRONMENT
        for b in op.instance.bindings
        for name in (b.object, *b.carries)
    }
    parts: dict[str, list[trimesh.Trimesh]] = {}
    for name, mesh in s.geometry.meshes.items():
        parts.setdefault(body.get(name, FIXED), []).append(mesh)
    out = {}
    for name, meshes in parts.items():
        joined = trimesh.util.concatenate(meshes)
        assert isinstance(joined, trimesh.Trimesh)
        out[name] = joined
    return out


EXPECTED_MM = 0.3
"""A nominal edge event belongs to a feature when it lies this close to the feature."""


Expected = dict[str, list[tuple[int, int, FloatArray]]]
"""Feature id → its edge events in the predicted scan, as (laser line, side, point)."""


def expected_events(lrf: SimulatedLRF, c: Candidate, features: list[PlannedFeature]) -> Expected:
    """Model-based prediction: the edge events of each feature in a noise-free scan of the
    nominal scene from the same pose, where the plan counts the feature's points.

    An event counts for a feature when it lies within ``EXPECTED_MM`` of the feature and
    within ``EXPECTED_MM`` plus one ray spacing of one of the candidate's passing samples
    on the same laser line.  Without the second condition the boundary of another object's
    shadow that falls near the edge, where the plan sees no edge, was taken for it (on a
    peg over its hole, such events lay 0.25 mm off the rim on average)."""
    events = edge_events(lrf.scan(c.pose), EDGE_STEP_MM)
    out = {}
    for f in features:
        if f.kind in ("straight_edge", "circular_edge") and len(events.points):
            near = edge_distance(f, events.points) <= EXPECTED_MM
            near &= _planned(events, c, f.id)
            out[f.id] = [
                (int(events.line[i]), int(events.side[i]), events.points[i])
                for i in np.flatnonzero(near)
            ]
    return out


def _planned(events: EdgeEvents, c: Candidate, feature_id: str) -> NDArray[np.bool_]:
    """Which events lie beside one of the candidate's passing samples of the feature, on
    the same laser line."""
    s = c.passing.get(feature_id)
    if s is None or not len(s.points):
        return np.zeros(len(events.points), dtype=bool)
    p = c.pose
    line = np.argmin(np.linalg.norm(s.origins[:, None, :] - p.scan[None, :, :], axis=2), axis=1)
    same = events.line[:, None] == line[None, :]
    distance = np.linalg.norm(events.points[:, None, :] - s.points[None, :, :], axis=2)
    return np.asarray((same & (distance <= EXPECTED_MM + p.ray_spacing_mm)).any(axis=1))


def _match(events: EdgeEvents, expected: Expected, reach_mm: float) -> dict[str, FloatArray]:
    """For each expected event, the observed event of the same line nearest to it (within
    ``reach_mm``) and of a compatible kind: where the rays fall decides whether an edge shows
    as a step or a crease, so a crease matches either side of a step, but a step never
    matches a step the other way (the other edge of a narrow slot)."""
    out = {}
    for fid, wanted in expected.items():
        chosen = []
        for line, side, point in wanted:
            same = np.flatnonzero(
                (events.line == line) & ((events.side == side) | (events.side * side == 0))
            )
            if len(same):
                distance = np.linalg.norm(events.points[same] - point, axis=1)
                best = int(np.argmin(distance))
                if distance[best] <= reach_mm:
                    chosen.append(events.points[same[best]])
        out[fid] = np.array(chosen).reshape(-1, 3)
    return out


def _block_diagonal(blocks: list[FloatArray]) -> FloatArray:
    size = sum(len(b) for b in blocks)
    out = np.zeros((size, size))
    start = 0
    for block in blocks:
        out[start : start + len(block), start : start + len(block)] = block
        start += len(block)
    return out


Measured = tuple[FloatArray, FloatArray, FloatArray]
"""Rows, measured values and their noise covariance, of one feature."""


def _centre(circle: CircleFit, f: PlannedFeature, q: FloatArray, rotation: bool) -> Measured:
    """A fitted circle's centre displacement along the feature's measured directions."""
    d = f.directions[:, :2]
    cov = d @ circle.covariance[:2, :2] @ d.T
    values = d @ (circle.centre - f.centre[:2])
    return measurement_rows(f, q, rotation, f.centre), values, cov + np.eye(len(d)) * TOL.round_off


def _inliers(points: FloatArray, residual: FloatArray, limit: float) -> FloatArray | None:
    """The edge points within ``limit`` of a first fit, for a second one (the others are
    another edge's); None when there is nothing to leave out or too little would stay."""
    keep = residual <= limit
    return points[keep] if 3 <= int(keep.sum()) < len(points) else None


def _measure(
    f: PlannedFeature,
    lines: list[ScanLine],
    edges: FloatArray,
    reaches: tuple[float, float],
    q: FloatArray,
    rotation: bool,
    outlier_mm: float,
    edge_outlier_mm: float,
) -> Measured:
    """Rows, measured values and noise of one feature, from its fit to the scan
    (``reaches``: the search window and a small face's
    :func:`~apo_kb.sensor_geometry.features.patch_margin`; a face's points farther
    than ``outlier_mm`` from their median level are left out; an edge's farther than
    ``edge_outlier_mm`` from its first fit are left out of a second one; an edge's points
    are those matched to :func:`expected_events`, which lie on its planned samples, so a
    straight edge's on its :func:`~apo_kb.sensor_geometry.features.edge_span`)."""
    c = f.centre
    window, margin = reaches
    if f.kind == "straight_edge":
        assert f.direction is not None
        chosen = edges[edge_distance(f, edges) <= window]
        line = fit_line(chosen)
        kept = _inliers(chosen, np.abs((chosen[:, :2] - line.point) @ line.normal), edge_outlier_mm)
        line = line if kept is None else fit_line(kept)
        d = line.direction if line.direction @ f.direction[:2] >= 0 else -line.direction
        at = np.array([*line.point, c[2]])  # the fit's centroid: offset and angle independent
        values = [float(m[:2] @ (line.point - c[:2])) for m in f.directions]
        variances = [line.sigma_offset**2] * len(f.directions)
        rows = measurement_rows(f, q, rotation, at)
        if len(rows) > len(values):
            nominal = f.direction[:2] / np.linalg.norm(f.direction[:2])
            values.append(math.atan2(nominal[0] * d[1] - nominal[1] * d[0], float(nominal @ d)))
            variances.append(line.sigma_angle**2)
        return rows, np.array(values), np.diag(np.maximum(variances, TOL.round_off))
    if f.kind == "circular_edge":
        chosen = edges[edge_distance(f, edges) <= window]
        circle = fit_circle(chosen, f.size, c)
        radial = np.linalg.norm(chosen[:, :2] - circle.centre, axis=1)
        kept = _inliers(chosen, np.abs(radial - f.size), edge_outlier_mm)
        return _centre(circle if kept is None else fit_circle(kept, f.size, c), f, q, rotation)
    points = np.concatenate([line.points[line.valid] for line in lines]).reshape(-1, 3)
    assert f.normal is not None
    if f.kind == "planar_face":
        n = f.normal
        rel = points - c
        # the patch, shrunk by the window so that no neighbouring surface of a displaced
        # object falls in it
        half = face_patch(f.size, window, margin) / 2
        in_plane = np.abs(rel @ complement_basis(2, n[None, :]).T).max(axis=1)
        chosen = points[(np.abs(rel @ n) <= window) & (in_plane <= half)]
        # without the points off the face's level (a neighbouring face's): the median is
        # the face's as long as most points are on it
        level = (chosen - c) @ n
        chosen = chosen[np.abs(level - np.median(level)) <= outlier_mm] if len(level) else chosen
        plane = fit_plane(chosen)
        at = chosen.mean(axis=0)  # on the fitted plane: its displacement along the normal
        return (
            measurement_rows(f, q, rotation, at),
            np.array([float(f.directions[0] @ (at - c))]),  # the row's direction, not n's sign
            np.array([[max(plane.sigma_offset**2, TOL.round_off)]]),
        )
    radial = np.linalg.norm(points[:, :2] - c[:2], axis=1)
    chosen = points[
        (np.abs(radial - f.size) <= window) & (np.abs(points[:, 2] - c[2]) <= 0.8 * f.size)
    ]
    return _centre(fit_circle(chosen, f.size, c), f, q, rotation)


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
) -> Simulation:
    """Run ``trials`` trials on the strategy's chosen candidate and up to ``candidates - 1``
    runners-up (``engine``: ``embree`` or ``trimesh``; default the fastest installed;
    ``ray_phase``: each scan shifts the rays along the slit by a random fraction of their
    spacing).  ``strategy`` is a planned strategy (from a template or from scratch), or an
    instance id to plan with its defaults first.

    Raises:
        PlanningError: the operation cannot be planned, or the strategy was not planned
            against scene geometry.
    """
    s = plan(kb, strategy) if isinstance(strategy, str) else strategy
    if s.geometry is None:
        raise PlanningError(f"{s.operation.instance_id}: the strategy has no scene geometry")
    sensor = kb.sensors[s.operation.instance.sensor].value
    lrf = SimulatedLRF(sensor, rigid_bodies(s), engine or s.geometry.engine)
    feasible = [c for c in s.candidates if c.feasible][:candidates]
    outcomes = []
    total, done = trials * len(feasible), 0
    for index, c in enumerate(feasible):
        outcome = CandidateOutcome(c.pose.theta_deg, c.pose.elevation_deg, c.probability or 0.0)
        expected = expected_events(lrf, c, s.features)
        for trial in range(trials):
            rng = np.random.default_rng([seed, index, trial])
            _run(_Trial(s, lrf, rng, ray_phase), c, expected, outcome, max_observations)
            done += 1
            if progress:
                progress(done, total)
        outcomes.append(outcome)
    return Simulation(s, outcomes, seed)


Observation = tuple[FloatArray, FloatArray, FloatArray]
"""An observation's estimated relative error, its covariance, and the covariance that one
more such scan, after correcting by the estimate, is forecast to leave."""


def _attempt(t: _Trial, c: Candidate, expected: Expected) -> Observation | FittingError:
    """One observation, or why a feature could not be fitted."""
    try:
        return t.observe(c, expected)
    except FittingError as error:
        return error


def _run(
    t: _Trial,
    c: Candidate,
    expected: Expected,
    outcome: CandidateOutcome,
    limit: int,
) -> None:
    outcome.trials += 1
    # both procedures start from the same first observation of the same truth
    seen = _attempt(t, c, expected)
    single = False
    if not isinstance(seen, FittingError):  # single shot: correct by it, insert
        state = (t.t_manip.copy(), t.r_manip, dict(t.beliefs))
        t.move(seen[0])
        single = t.within(t.true_error())
        outcome.single_shot += single
        t.t_manip, t.r_manip, t.beliefs = state
    k = len(t.q)
    lever = t.s.lever_mm
    clearance = t.s.operation.instance.clearance_mm

    def success(covariance: FloatArray) -> float:  # of correcting by the estimate, inserting
        return success_probability(covariance + t.robot_prior, k, clearance, lever)

    for count in range(1, limit + 1):
        if count > 1:
            seen = _attempt(t, c, expected)
        if isinstance(seen, FittingError) and count == 1:
            outcome.observations += count
            outcome.failures[f"fit failed: {seen}"] += 1
            return
        if isinstance(seen, FittingError):
            # a later scan that cannot be fitted adds nothing: insert where the earlier
            # estimates have put the object (before, the trial was counted as failed,
            # so the loop did worse than one look where fits fail at random)
            outcome.observations += count
            if t.within(t.true_error()):
                outcome.loop += 1
            else:
                outcome.failures["inserted outside the clearance"] += 1
            return
        estimate, covariance, forecast = seen
        # observe again only when one more scan like this one is predicted to help
        if count == limit or success(forecast) <= success(covariance):
            outcome.observations += count
            if count == 1:  # the single shot's own action: its outcome
                inserted = single
            else:  # correct by the best estimate, insert
                t.move(estimate)
                inserted = t.within(t.true_error())
            if inserted:
                outcome.loop += 1
            else:
                outcome.failures["inserted outside the clearance"] += 1
            return
        t.move(estimate)
        t.phase = t.draw_phase()  # the arm scans anew


def prediction_plot(simulations: list[Simulation], size: int = 420) -> str:
    """SVG: observed single-shot success (with its 95 % interval) against predicted, one point
    per simulated candidate, and the diagonal where they agree."""
    pad = 50
    span = size - 2 * pad

    def x(v: float) -> float:
        return pad + v * span

    def y(v: float) -> float:
        return size - pad - v * span

    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" '
        f'viewBox="0 0 {size} {size}" role="img" aria-label="predicted against observed success">',
        "<title>Predicted against observed success (single shot, 95 % Wilson intervals)</title>",
        f'<rect width="{size}" height="{size}" fill="#ffffff"/>',
        f'<rect x="{pad}" y="{pad}" width="{span}" height="{span}" fill="none" stroke="#7f8c8d"/>',
        f'<line x1="{x(0)}" y1="{y(0)}" x2="{x(1)}" y2="{y(1)}" stroke="#bdc3c7" '
        'stroke-dasharray="4 3"/>',
        f'<text x="{size / 2}" y="{size - 12}" font-size="12" '
        'text-anchor="middle">predicted</text>',
        f'<text x="14" y="{size / 2}" font-size="12" text-anchor="middle" '
        f'transform="rotate(-90 14 {size / 2})">observed</text>',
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
