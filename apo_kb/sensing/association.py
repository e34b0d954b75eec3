"""Which edge events of a scan are a feature's: model-based prediction of the events from a
noise-free scan of the nominal scene, and matching of the observed ones to them."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from apo_kb.planning.candidates import Candidate
from apo_kb.primitives import kind_of
from apo_kb.sensing.events import EdgeEvents, edge_events
from apo_kb.sensing.lrf import SimulatedLRF
from apo_kb.sensor_geometry.features import PlannedFeature

__all__ = [
    "EDGE_STEP_MM",
    "EXPECTED_MM",
    "Expected",
    "expected_events",
    "match_events",
    "planned_events",
]

FloatArray = NDArray[np.float64]

EDGE_STEP_MM = 0.25
"""Height step along a laser line that counts as an edge."""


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
        kind = kind_of(f)
        if kind.is_edge and len(events.points):
            near = kind.edge_distance(f, events.points) <= EXPECTED_MM
            near &= planned_events(events, c, f.id)
            out[f.id] = [
                (int(events.line[i]), int(events.side[i]), events.points[i])
                for i in np.flatnonzero(near)
            ]
    return out


def planned_events(events: EdgeEvents, c: Candidate, feature_id: str) -> NDArray[np.bool_]:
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


def match_events(events: EdgeEvents, expected: Expected, reach_mm: float) -> dict[str, FloatArray]:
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
