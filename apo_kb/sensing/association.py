"""Which edge events of a scan are a feature's: model-based prediction of the events from a
noise-free scan of the nominal scene, and matching of the observed ones to them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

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
from apo_kb.sensor_geometry.samples import Samples

__all__ = [
    "EXPECTED_MM",
    "EXPECTED_PHASES",
    "Events",
    "Expected",
    "expected_events",
    "face_tolerances",
    "feature_events",
    "match_events",
]

FloatArray = NDArray[np.float64]

EXPECTED_MM = 0.3
"""A nominal edge event belongs to a feature when it lies this close to the feature."""


Events = dict[str, list[tuple[int, int, FloatArray]]]
"""Feature id → edge events, as (laser line, side, point)."""


@dataclass(frozen=True)
class Expected:
    """What the predicted scans show on each edge feature's face (:func:`expected_events`)."""

    own: Events
    """Feature id → its edge events in the predicted scan, one per passing sample."""

    foreign: Events
    """Feature id → the other events of its face in the predicted scans, on the laser
    lines of its passing samples: those farther than ``EXPECTED_MM`` plus one ray
    spacing from every passing sample on the line (another edge of the face, the far
    boundary of another object's shadow on it).  An observed event nearer to one of
    these than to the feature's expected event is not taken for it
    (:func:`match_events`)."""

    def moved(self, ids: set[str], r: FloatArray, t: FloatArray) -> Expected:
        """The events of the features ``ids`` moved by the rotation ``r`` and the
        translation ``t`` (the other features' as they are)."""

        def move(events: Events) -> Events:
            return {
                fid: [(line, side, r @ point + t) for line, side, point in found]
                if fid in ids
                else found
                for fid, found in events.items()
            }

        return Expected(move(self.own), move(self.foreign))

    @cached_property
    def rivals(self) -> dict[str, dict[tuple[int, int], FloatArray]]:
        """:attr:`foreign` by feature, then by (laser line, side): the events' points."""
        out: dict[str, dict[tuple[int, int], FloatArray]] = {}
        for fid, found in self.foreign.items():
            groups: dict[tuple[int, int], list[FloatArray]] = {}
            for line, side, point in found:
                groups.setdefault((line, side), []).append(point)
            out[fid] = {key: np.array(points) for key, points in groups.items()}
        return out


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


EXPECTED_PHASES = (-0.375, -0.125, 0.125, 0.375)
"""Where else the rays of the predicted scan are made to fall (fractions of their
spacing along the slit), for a crossing whose event at the nominal phase is not near its
feature (:func:`expected_events`)."""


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
    (:func:`_nearest_events`: a sample counts one crossing of its line with the edge, so
    it claims one event).

    Where the rays of a scan fall along the slit is random, and whether a line's event is
    a misread (the face's tolerance taking a point beyond the edge for the face's) depends
    on it.  A sample whose event in the nominal scan is not near the feature takes the one
    nearest to it in scans whose rays fall at :data:`EXPECTED_PHASES` instead.  (Until
    2026-12-18 such a sample had no event, so no trial used its crossing: on the camera's
    rectangular hole of the calibration study, seed 1's operation 25, the nominal scan
    misread the two crossings of the hole's edge nearest its corner by a step, 0.52 and
    0.40 mm off the edge, and the trials fitted the edge from 13 of the plan's 15 points.)

    The other events of the face in all these scans, on the lines of the feature's
    passing samples and away from them, are its foreign events (:attr:`Expected.foreign`):
    the matching passes over an observed event that lies nearer to one of them."""
    poses = [c.pose, *(c.pose.phased(phase) for phase in EXPECTED_PHASES)]
    scans = [feature_events(sensor.scan(p), features, tolerances) for p in poses]
    own, foreign = {}, {}
    for f in features:
        events = scans[0].get(f.id)
        if events is None:
            continue
        near = kind_of(f).edge_distance(f, events.points) <= EXPECTED_MM
        chosen, _ = _nearest_events(events, near, c, f.id)
        found = [
            (int(events.line[i]), int(events.side[i]), events.points[i])
            for i in sorted({int(i) for i in chosen if i >= 0})
        ]
        missing = np.flatnonzero(chosen < 0)
        if len(missing):
            found += _elsewhere(scans[1:], f, c, missing)
        own[f.id] = found
        foreign[f.id] = [e for scan in scans for e in _foreign(scan[f.id], c, f.id)]
    return Expected(own, foreign)


def _foreign(
    events: EdgeEvents, c: Candidate, feature_id: str
) -> list[tuple[int, int, FloatArray]]:
    """The events on the laser lines of the feature's passing samples that lie farther
    than ``EXPECTED_MM`` plus one ray spacing from every passing sample on their line
    (:attr:`Expected.foreign`)."""
    s = c.passing.get(feature_id)
    if s is None or not len(s.points) or not len(events.points):
        return []
    same, distance = _to_samples(events, s)
    far = np.where(same, distance > _beside_mm(c), True).all(axis=1)
    mine = far & same.any(axis=1)
    return [
        (int(events.line[i]), int(events.side[i]), events.points[i]) for i in np.flatnonzero(mine)
    ]


def _elsewhere(
    scans: list[dict[str, EdgeEvents]], f: PlannedFeature, c: Candidate, missing: NDArray[np.intp]
) -> list[tuple[int, int, FloatArray]]:
    """For the samples ``missing``, the event nearest to each in the other phases' scans."""
    best: dict[int, tuple[float, int, int]] = {}  # sample → (distance, scan, event)
    for k, scan in enumerate(scans):
        events = scan.get(f.id)
        if events is None:
            continue
        near = kind_of(f).edge_distance(f, events.points) <= EXPECTED_MM
        chosen, distance = _nearest_events(events, near, c, f.id)
        for sample in missing.tolist():
            if chosen[sample] >= 0 and distance[sample] < best.get(sample, (np.inf, 0, 0))[0]:
                best[sample] = (float(distance[sample]), k, int(chosen[sample]))
    found = []
    for k, i in sorted({(k, i) for _, k, i in best.values()}):
        events = scans[k][f.id]
        found.append((int(events.line[i]), int(events.side[i]), events.points[i]))
    return found


def _nearest_events(
    events: EdgeEvents, near: NDArray[np.bool_], c: Candidate, feature_id: str
) -> tuple[NDArray[np.intp], FloatArray]:
    """Per passing sample of the feature: among the events ``near`` the feature on its
    laser line, the nearest to it within ``EXPECTED_MM`` plus one ray spacing (-1: none),
    and its distance."""
    s = c.passing.get(feature_id)
    if s is None or not len(s.points):
        return np.zeros(0, np.intp), np.zeros(0)
    if not len(events.points):
        return np.full(len(s.points), -1, np.intp), np.full(len(s.points), np.inf)
    same, distance = _to_samples(events, s)
    distance = np.where(same & near[:, None], distance, np.inf)
    nearest = np.argmin(distance, axis=0)
    gap = distance[nearest, np.arange(len(s.points))]
    within = gap <= _beside_mm(c)
    return np.where(within, nearest, -1).astype(np.intp), np.where(within, gap, np.inf)


def _to_samples(events: EdgeEvents, s: Samples) -> tuple[NDArray[np.bool_], FloatArray]:
    """Per event and passing sample (event rows, sample columns): whether they lie on the
    same laser line, and how far apart they are."""
    same = events.line[:, None] == s.line.ravel()[None, :]
    return same, np.linalg.norm(events.points[:, None, :] - s.points[None, :, :], axis=2)


def _beside_mm(c: Candidate) -> float:
    """How far from a passing sample an event of its line may lie and still be the
    sample's crossing: ``EXPECTED_MM`` plus one ray spacing (a misread by a step)."""
    return EXPECTED_MM + c.pose.ray_spacing_mm


def match_events(
    observed: dict[str, EdgeEvents], expected: Expected, reach_mm: float
) -> dict[str, FloatArray]:
    """For each expected event, the observed event of the same feature and line nearest to
    it (within ``reach_mm``) on the same side of its face: an event where the face ends
    never matches one where it begins (the other edge of a narrow slot).  An observed
    event nearer to one of the face's foreign events on that line and side
    (:attr:`Expected.foreign`) than to the expected one is that event, not the feature's,
    and is passed over: where a trial's scan has no point of the face next to the edge,
    the nearest event within reach may be the far boundary of another object's shadow
    (on a generated gear pair's fixed flank, seen under the upper gear, 1.0 to 1.1 mm
    across the flank; the plan counts such a sample as lost, ``Candidate.detected``)."""
    out = {}
    for fid, wanted in expected.own.items():
        events = observed[fid]
        others = expected.rivals.get(fid, {})
        chosen = []
        for line, side, point in wanted:
            same = np.flatnonzero((events.line == line) & (events.side == side))
            if not len(same):
                continue
            distance = np.linalg.norm(events.points[same] - point, axis=1)
            rivals = others.get((line, side))
            if rivals is not None:
                nearest = np.linalg.norm(
                    events.points[same][:, None, :] - rivals[None, :, :], axis=2
                ).min(axis=1)
                distance = np.where(distance <= nearest, distance, np.inf)
            best = int(np.argmin(distance))
            if distance[best] <= reach_mm:
                chosen.append(events.points[same[best]])
        out[fid] = np.array(chosen).reshape(-1, 3)
    return out
