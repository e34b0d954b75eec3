"""Which edge events of a scan are a feature's: model-based prediction of the events from a
noise-free scan of the nominal scene, and matching of the observed ones to them."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from apo_kb.models.sensor import Noise
from apo_kb.planning.candidates import Candidate
from apo_kb.planning.strategy import Strategy
from apo_kb.primitives import face_tolerances as edge_face_tolerances
from apo_kb.primitives import kind_of
from apo_kb.sensing.bodies import ScanLine, SimulatedSensor
from apo_kb.sensing.events import EdgeEvents, face_events
from apo_kb.sensor_geometry.features import VERTICAL, PlannedFeature

__all__ = [
    "EXPECTED_MM",
    "Expected",
    "expected_events",
    "face_tolerances",
    "feature_events",
    "match_events",
    "planned_events",
]

FloatArray = NDArray[np.float64]

EXPECTED_MM = 0.3
"""A nominal edge event belongs to a feature when it lies this close to the feature."""


Expected = dict[str, list[tuple[int, int, FloatArray]]]
"""Feature id → its edge events in the predicted scan, as (laser line, side, point)."""


def face_tolerances(s: Strategy, noise: Noise) -> dict[str, float]:
    """Edge feature id → how far from its face's plane a point may lie and still be the
    face's (:func:`apo_kb.primitives.face_tolerances`, for the strategy's operation)."""
    op = s.instance
    return edge_face_tolerances(
        s.features,
        op.manipulated,
        op.entry.uncertainty,
        op.need.observe_rotation,
        s.lever_mm,
        noise,
    )


def feature_events(
    lines: Sequence[ScanLine], features: Sequence[PlannedFeature], tolerances: dict[str, float]
) -> dict[str, EdgeEvents]:
    """Each edge feature's events in a scan: where the lines leave its face
    (:func:`~apo_kb.sensing.events.face_events`)."""
    return {
        f.id: face_events(lines, f.centre, f.normal if f.normal is not None else VERTICAL, tol)
        for f in features
        if (tol := tolerances.get(f.id)) is not None
    }


def expected_events(
    sensor: SimulatedSensor,
    c: Candidate,
    features: list[PlannedFeature],
    tolerances: dict[str, float],
) -> Expected:
    """Model-based prediction: the edge events of each feature in a noise-free scan of the
    nominal scene from the same pose, one for each of the candidate's passing samples of it.

    A feature's events are where the scan's lines leave its face (:func:`feature_events`).
    A passing sample's event is the one on its laser line nearest to it, when that lies
    within ``EXPECTED_MM`` of the feature and within ``EXPECTED_MM`` plus one ray spacing
    of the sample.  Without the second condition the boundary of another object's shadow
    that falls near the edge, where the plan sees no edge, was taken for it (on a peg over
    its hole, such events lay 0.25 mm off the rim on average).  Without the first (every
    such event, not the nearest) a line that left a gear's face at a flank and met it
    again one ray later, near the tooth's tip, gave the flank two points where the plan
    counts one, and the second, 0.2 to 0.5 mm across the flank, turned its line's angle
    (:func:`planned_events`)."""
    by_feature = feature_events(sensor.scan(c.pose), features, tolerances)
    out = {}
    for f in features:
        events = by_feature.get(f.id)
        if events is None:
            continue
        near = kind_of(f).edge_distance(f, events.points) <= EXPECTED_MM
        out[f.id] = [
            (int(events.line[i]), int(events.side[i]), events.points[i])
            for i in planned_events(events, near, c, f.id)
        ]
    return out


def planned_events(
    events: EdgeEvents, near: NDArray[np.bool_], c: Candidate, feature_id: str
) -> list[int]:
    """The events (indices, in order) that the candidate's passing samples of the feature
    count: for each sample, among the events ``near`` the feature on its laser line within
    ``EXPECTED_MM`` plus one ray spacing of it, the nearest.  A sample counts one crossing
    of its line with the edge, so it claims one event."""
    s = c.passing.get(feature_id)
    if s is None or not len(s.points):
        return []
    same = (events.line[:, None] == s.line.ravel()[None, :]) & near[:, None]
    distance = np.linalg.norm(events.points[:, None, :] - s.points[None, :, :], axis=2)
    distance = np.where(same, distance, np.inf)
    nearest = np.argmin(distance, axis=0)
    within = distance[nearest, np.arange(len(s.points))] <= EXPECTED_MM + c.pose.ray_spacing_mm
    return sorted({int(i) for i in nearest[within]})


def match_events(
    observed: dict[str, EdgeEvents], expected: Expected, reach_mm: float
) -> dict[str, FloatArray]:
    """For each expected event, the observed event of the same feature and line nearest to
    it (within ``reach_mm``) on the same side of its face: an event where the face ends
    never matches one where it begins (the other edge of a narrow slot)."""
    out = {}
    for fid, wanted in expected.items():
        events = observed[fid]
        chosen = []
        for line, side, point in wanted:
            same = np.flatnonzero((events.line == line) & (events.side == side))
            if len(same):
                distance = np.linalg.norm(events.points[same] - point, axis=1)
                best = int(np.argmin(distance))
                if distance[best] <= reach_mm:
                    chosen.append(events.points[same[best]])
        out[fid] = np.array(chosen).reshape(-1, 3)
    return out
