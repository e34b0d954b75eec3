"""Planning a sensing strategy for one instantiated task model (the paper's section 4.4).

``plan`` runs the three steps — instantiation, candidate generation, selection —
through a matching template, or from scratch when none matches (or when asked),
and returns a :class:`Strategy` that says what was tried: the matched template
and why the others did not match, the DOFs and features, every candidate with
its verdict, and the chosen pose with its predicted success probability.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from apo_kb.diagnostics import did_you_mean
from apo_kb.instance import Instance, PlanningError, resolve_instance
from apo_kb.kb import KnowledgeBase
from apo_kb.models.sensor import DepthCamera, Noise, Sensor
from apo_kb.planning.candidates import Candidate, candidates
from apo_kb.planning.evaluation import EVALUATORS, Context, observe_basis, predict
from apo_kb.planning.instantiate import Feasible, bind_templates
from apo_kb.planning.scratch import scratch_feasible, select
from apo_kb.primitives import face_tolerances, feature_reaches
from apo_kb.primitives.level_rule import face_outlier_mm
from apo_kb.sensor_geometry.features import PlannedFeature, displacement_reach, object_errors
from apo_kb.sensor_geometry.scene import SceneGeometry, SceneGeometryError, scene_geometry
from apo_kb.tolerance import TOL

__all__ = ["ANY_SENSOR", "Strategy", "context", "middle_noise", "plan", "theta_intervals"]

ANY_SENSOR = "any"
"""The ``sensor`` that plans with every sensor of the catalogue and keeps the best."""

FeaturesFrom = Literal["template", "scratch"]


@dataclass
class Strategy:
    """A planned sensing strategy, or the record of a failed attempt."""

    instance: Instance
    """The task instance planned."""

    features_from: FeaturesFrom
    """Where the features came from: a ``template`` (a sensing task model) or ``scratch``
    (the final contacts)."""

    template: str | None
    """The matched sensing task model, if any."""

    reasons: list[str]
    """Why the template matched (or why planning went from scratch)."""

    features: list[PlannedFeature]
    """The feature set."""

    feasible: Feasible
    """The feasible position set used."""

    evaluator: str
    """The evaluation function."""

    candidates: list[Candidate] = field(default_factory=list)
    """Every candidate, feasible ones ranked best first, then the rejected."""

    lever_mm: float | None = None
    """Lever of the rotation, when observed."""

    warnings: list[str] = field(default_factory=list)
    """Caveats (e.g. a mesh that is not watertight)."""

    geometry: SceneGeometry | None = None
    """The scene geometry the candidates were checked against."""

    score: float | None = None
    """The evaluation function's value of the chosen candidate (None: none is feasible)."""

    compared: list[tuple[str, float | None]] = field(default_factory=list)
    """Every matching template that was planned, with its chosen candidate's predicted
    success (None: no feasible candidate); the strategy is the best of them."""

    sensors_compared: list[tuple[str, float | None, float | None]] = field(default_factory=list)
    """With several sensors: each one planned, with its best predicted success (None: no
    feasible candidate, or it could not be planned) and its acquisition time; the strategy
    is the best of them."""

    sensor_model: Sensor | None = None
    """The sensor planned with."""

    def acquisition_s(self) -> float | None:
        """Time to take the chosen pose's measurement: a depth camera's image; None for a
        laser, whose scan time the catalogue does not give."""
        model = self.sensor_model
        return model.acquisition_s if isinstance(model, DepthCamera) else None

    @property
    def chosen(self) -> Candidate | None:
        """The best feasible candidate (None when none is feasible)."""
        return self.candidates[0] if self.candidates and self.candidates[0].feasible else None

    def to_dict(self) -> dict[str, Any]:
        """The strategy as JSON/YAML-ready data."""
        op = self.instance

        def cand(c: Candidate) -> dict[str, Any]:
            out: dict[str, Any] = {
                "theta_deg": round(c.pose.theta_deg, 3),
                "elevation_deg": round(c.pose.elevation_deg, 3),
            }
            if c.feasible:
                out["probability"] = round(c.probability or 0.0, 6)
                out["sigma"] = {k: round(v, 6) for k, v in c.sigma.items()}
            else:
                out["rejected"] = c.rejected
            return out

        chosen = self.chosen
        return {
            "instance": op.id,
            "task_model": op.task.id,
            "group": op.group,
            "sensor": op.sensor,
            "sensor_type": None if self.sensor_model is None else self.sensor_model.type,
            "acquisition_s": self.acquisition_s(),
            "features_from": self.features_from,
            "template": self.template,
            "reasons": self.reasons,
            "templates_rejected": [{"template": t, "reason": r} for t, r in op.rejected],
            "templates_compared": [
                {"template": t, "probability": None if p is None else round(p, 6)}
                for t, p in self.compared
            ],
            "sensors_compared": [
                {
                    "sensor": s,
                    "probability": None if p is None else round(p, 6),
                    "acquisition_s": a,
                }
                for s, p, a in self.sensors_compared
            ],
            "observe": {
                "translation": [
                    [round(float(x), 9) + 0.0 for x in row] for row in op.need.observe_translation
                ],
                "rotation": op.need.observe_rotation,
            },
            "features": [
                {
                    "id": f.id,
                    "on": f.slot,
                    "kind": f.kind,
                    "primitive": f.primitive,
                    "centre_mm": [round(float(x), 6) for x in f.centre],
                    "measures": [[round(float(x), 9) + 0.0 for x in row] for row in f.directions],
                    "fixes_rotation": f.fixes_rotation,
                }
                for f in self.features
            ],
            "feasible_positions": {
                "theta_deg": list(self.feasible.theta_deg),
                "standoff_mm": list(self.feasible.standoff_mm),
                "elevation_deg": list(self.feasible.elevation_deg),
                "scan_length_mm": self.feasible.scan_length_mm,
            },
            "evaluator": self.evaluator,
            "warnings": self.warnings,
            "chosen": None
            if chosen is None
            else {
                **cand(chosen),
                "standoff_mm": chosen.pose.standoff_mm,
                "laser_origin_mm": [round(float(x), 3) for x in chosen.pose.origin],
                "view": [round(float(x), 6) + 0.0 for x in chosen.pose.view],
                "scan_positions_mm": [[round(float(x), 3) for x in p] for p in chosen.pose.scan],
            },
            "runners_up": [cand(c) for c in self.candidates[1:4] if c.feasible],
            "feasible_theta_deg": [
                round(c.pose.theta_deg, 3) for c in self.candidates if c.feasible
            ],
            "rejected": [cand(c) for c in self.candidates if not c.feasible],
        }


def plan(
    kb: KnowledgeBase,
    instance_id: str,
    *,
    scratch: bool = False,
    evaluator: str = "success-probability",
    geometry: SceneGeometry | None = None,
    dimensions: dict[str, float] | None = None,
    sensor: str | None = None,
) -> Strategy:
    """Plan the sensing strategy of one instance.

    ``dimensions`` overrides some of the instance's dimensions (for sweeps); ``sensor``
    plans with that sensor of the catalogue instead of the instance's, or, ``"any"``, with
    every sensor of the catalogue.  With several sensors (``"any"``, or an instance that
    lists the ``sensors`` of its cell) each is planned and the strategy with the best
    predicted success is returned, the others in its :attr:`Strategy.sensors_compared`.

    Raises:
        PlanningError: the instance cannot be planned (unknown entries, an empty feasible
            set, unreadable scene geometry); the message says why.
    """
    entry = resolve_instance(kb, instance_id).entry
    if sensor == ANY_SENSOR:
        sensors = sorted(kb.sensors)
    elif sensor is not None:
        if sensor not in kb.sensors:
            hint = did_you_mean(sensor, [*kb.sensors, ANY_SENSOR])
            raise PlanningError(f"{instance_id}: no sensor has id {sensor!r}{hint}")
        sensors = [sensor]
    else:
        sensors = entry.sensor_ids()
    if len(sensors) == 1:
        return _plan_with(kb, instance_id, sensors[0], scratch, evaluator, geometry, dimensions)
    planned, errors = [], []
    for sensor_id in sensors:
        try:
            planned.append(
                _plan_with(kb, instance_id, sensor_id, scratch, evaluator, geometry, dimensions)
            )
        except PlanningError as error:
            errors.append((sensor_id, str(error)))
    if not planned:
        raise PlanningError("; ".join(f"with {s}: {e}" for s, e in errors))
    best = max(planned, key=lambda s: (s.chosen is not None, s.score or 0.0))
    best.sensors_compared = [
        (s.instance.sensor, s.chosen.probability if s.chosen else None, s.acquisition_s())
        for s in planned
    ] + [(s, None, None) for s, _ in errors]
    shown = ", ".join(
        f"{s} {'-' if p is None else f'{p:.4f}'}" for s, p, _ in best.sensors_compared
    )
    best.reasons.append(f"best predicted of the sensors ({shown})")
    return best


def _plan_with(
    kb: KnowledgeBase,
    instance_id: str,
    sensor: str,
    scratch: bool,
    evaluator: str,
    geometry: SceneGeometry | None,
    dimensions: dict[str, float] | None,
) -> Strategy:
    """:func:`plan` with one sensor."""
    op = resolve_instance(kb, instance_id)
    if dimensions:  # a what-if: the same operation with other dimensions
        merged = {**op.entry.dimensions, **dimensions}
        op.entry = op.entry.model_copy(update={"dimensions": merged})
    op.sensor = sensor
    if not op.need.needs_vision:
        raise PlanningError(f"{instance_id}: the task instance needs no vision (compliant motion)")
    if op.sensor not in kb.sensors or op.entry.scene not in kb.scenes:
        raise PlanningError(f"{instance_id}: its sensor or scene is not in the catalogue")
    matches = [] if scratch else bind_templates(kb, op)
    model = kb.sensors[op.sensor].value
    try:
        geometry = geometry or scene_geometry(kb, op.entry.scene)
    except SceneGeometryError as error:  # a mesh outside the catalogue
        raise PlanningError(str(error)) from error
    if not matches:
        features = select(kb, op)
        why = ["asked to plan from scratch"] if scratch else ["no sensing task model matches"]
        lever = _scratch_lever(features) if op.need.observe_rotation else None
        strategy = Strategy(
            op,
            "scratch",
            None,
            why,
            features,
            scratch_feasible(kb, op, features),
            evaluator,
            lever_mm=lever,
        )
        return _evaluate(strategy, model, geometry)
    planned = [
        _evaluate(
            Strategy(
                op,
                "template",
                m.template_id,
                m.reasons,
                m.features,
                m.feasible,
                evaluator,
                lever_mm=m.rotation_lever_mm,
            ),
            model,
            geometry,
        )
        for m in matches
    ]
    # the best chosen candidate by the evaluation function; ties to the first by id
    best = max(planned, key=lambda s: (s.chosen is not None, s.score or 0.0))
    best.compared = [
        (s.template or "", s.chosen.probability if s.chosen else None) for s in planned
    ]
    if len(planned) > 1:
        shown = ", ".join(f"{t} {'-' if p is None else f'{p:.4f}'}" for t, p in best.compared)
        best.reasons.append(f"best predicted of the matching templates ({shown})")
    return best


def _evaluate(strategy: Strategy, sensor: Sensor, geometry: SceneGeometry) -> Strategy:
    """Generate the strategy's candidates, check them on the geometry, predict and rank them.

    Raises:
        PlanningError: unreadable scene geometry.
    """
    op, evaluator = strategy.instance, strategy.evaluator
    strategy.geometry = geometry
    strategy.sensor_model = sensor
    u = op.entry.uncertainty
    reach = displacement_reach(strategy.features, u, op.need.observe_rotation)
    try:
        bodies = {b.slot: {b.object, *b.carries} for b in op.entry.bindings}
        own = feature_reaches(
            strategy.features, op.manipulated, u, op.need.observe_rotation, strategy.lever_mm
        )
        env_errors, robot_errors = (
            object_errors(manipulated, u, op.need.observe_rotation, strategy.lever_mm)
            for manipulated in (False, True)
        )
        found = candidates(
            strategy.features,
            strategy.feasible,
            sensor,
            geometry,
            reach,
            bodies,
            own,
            (env_errors, robot_errors),
            face_tolerances(
                strategy.features,
                op.manipulated,
                u,
                op.need.observe_rotation,
                strategy.lever_mm,
                middle_noise(strategy, sensor),
            ),
            manipulated=op.manipulated,
        )
        strategy.warnings = geometry.warnings
    except SceneGeometryError as error:
        raise PlanningError(str(error)) from error
    ctx = context(strategy, sensor)
    score = EVALUATORS[evaluator]
    scores: dict[int, float] = {}
    for c in found:
        if c.feasible:
            p = predict(c, ctx)
            c.probability = p.probability
            names = [f"translation {i + 1}" for i in range(len(p.sigma_mm))]
            c.sigma = dict(zip(names, p.sigma_mm, strict=True))
            if p.sigma_rotation_deg is not None:
                c.sigma["rotation_deg"] = p.sigma_rotation_deg
            scores[id(c)] = score(c, ctx, p)
    # scores within round-off of each other are a tie, broken by the pose (mirror-image
    # poses score the same up to the order of floating-point sums)
    digits = round(-math.log10(TOL.round_off))
    found.sort(
        key=lambda c: (
            not c.feasible,
            -round(scores.get(id(c), 0.0), digits),
            c.pose.theta_deg,
            c.pose.elevation_deg,
        )
    )
    strategy.candidates = found
    strategy.score = scores.get(id(found[0])) if found and found[0].feasible else None
    return strategy


def context(strategy: Strategy, sensor: Sensor) -> Context:
    """What the evaluation of ``strategy``'s candidates with ``sensor`` needs besides each
    candidate (the planner's and the simulated loop's)."""
    op = strategy.instance
    return Context(
        strategy.features,
        sensor,
        observe_basis(op.need.observe_translation),
        op.need.observe_rotation,
        strategy.lever_mm,
        op.entry.clearance_mm,
        op.entry.uncertainty,
        op.manipulated,
        face_outlier_mm(middle_noise(strategy, sensor)),
    )


def middle_noise(strategy: Strategy, sensor: Sensor) -> Noise:
    """The sensor's noise at the middle of the strategy's standoff range, where the
    simulated trial sets its limits (the faces' tolerances, their patches' margins and the
    median-level rule's limit) and the prediction takes the rule's."""
    return sensor.noise_at(0.5 * sum(strategy.feasible.standoff_mm))


def theta_intervals(strategy: Strategy, step: float) -> list[tuple[float, float]]:
    """The feasible azimuths of a strategy as closed intervals (candidates ``step`` apart)."""
    values = sorted({round(c.pose.theta_deg, 6) for c in strategy.candidates if c.feasible})
    intervals: list[tuple[float, float]] = []
    for v in values:
        if intervals and v - intervals[-1][1] <= step + TOL.round_off:
            intervals[-1] = (intervals[-1][0], v)
        else:
            intervals.append((v, v))
    return intervals


def _scratch_lever(features: list[PlannedFeature]) -> float:
    """Lever of the rotation without a template: the farthest feature from the axis."""
    return max(
        (float(np.hypot(f.centre[0], f.centre[1])) + f.size / 2 for f in features), default=1.0
    )
