"""One simulated trial: the truth (the objects' errors), the scene's rigid bodies displaced
by it, the beliefs about each object, and one observation that updates them."""

from __future__ import annotations

import itertools
import math
from typing import NamedTuple

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.linalg import block_diag

from apo_kb.planning.candidates import Candidate
from apo_kb.planning.evaluation import (
    fuse,
    observe_basis,
    observed_indices,
    priors,
    state_basis,
)
from apo_kb.planning.strategy import Strategy, middle_noise
from apo_kb.primitives import feature_reaches, kind_of
from apo_kb.primitives.base import Seen
from apo_kb.primitives.level_rule import edge_outlier_mm, face_outlier_mm
from apo_kb.sensing.association import Expected, feature_events, match_events
from apo_kb.sensing.bodies import ScanLine, SimulatedSensor, scan_rays
from apo_kb.sensor_geometry.features import (
    PlannedFeature,
    displacement_reach,
    patch_margin,
    search_window,
    turn_limit,
)
from apo_kb.sensor_geometry.scene import pose_matrix

__all__ = [
    "ENVIRONMENT",
    "FIXED",
    "MANIPULATED",
    "Expectation",
    "Observation",
    "Trial",
    "rigid_bodies",
]

FloatArray = NDArray[np.float64]


Expectation = tuple[FloatArray, FloatArray]
"""The mean and covariance of an estimate's error as the prediction models it."""


class Observation(NamedTuple):
    """What one scan leaves the trial's estimate at, in the observed DOFs."""

    estimate: FloatArray
    """The estimated relative error (the environment's object less the manipulated)."""

    error: Expectation
    """The error the prediction expects of it: every scan's fits err as
    :func:`~apo_kb.planning.evaluation.feature_errors` says, weighed as the measurement
    weighs them (by what they claim)."""

    forecast: Expectation
    """The error one more such scan, after correcting by the estimate, is expected to
    leave: less spread, but the fits' mean errors (their misreads), which every scan
    repeats, weigh more against the prior."""


ENVIRONMENT, MANIPULATED, FIXED = "environment", "manipulated", "fixed"
"""The rigid bodies of a trial: the objects bound to environment slots move together by
the localisation error, those bound to the manipulated slot by the robot's; the rest of the
scene stays."""


def rigid_bodies(s: Strategy) -> dict[str, trimesh.Trimesh]:
    """The scene's meshes concatenated into the trial's rigid bodies."""
    assert s.geometry is not None
    op = s.instance
    body = {
        name: MANIPULATED if b.slot == op.manipulated else ENVIRONMENT
        for b in op.entry.bindings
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


class Trial:
    """The truth of one trial and the machinery to observe it."""

    def __init__(
        self,
        s: Strategy,
        sensor: SimulatedSensor,
        rng: np.random.Generator,
        face_tolerances: dict[str, float],
        ray_phase: bool = True,
        fit_errors: dict[str, Expectation] | None = None,
        fit_between: dict[tuple[str, str], FloatArray] | None = None,
    ) -> None:
        op = s.instance
        u = op.entry.uncertainty
        self.s, self.sensor, self.rng = s, sensor, rng
        noise = middle_noise(s, sensor.sensor)
        self.q = observe_basis(op.need.observe_translation)
        self.rotation = op.need.observe_rotation
        # each object's estimate solves for every direction, the unobserved ones too, and
        # reports the observed ones (as the prediction: evaluation.state_basis)
        self.state = state_basis(self.q)
        self.seen = observed_indices(len(self.q), self.rotation)
        self.lever = s.lever_mm or 1.0
        self.env_slot, self.manip_slot = op.environment, op.manipulated
        self.sigma_robot = u.robot_position_sigma_mm
        self.t_env = np.array([*rng.normal(0, u.object_position_sigma_mm, 2), 0.0])
        self.r_env = (
            rng.normal(0, math.radians(u.object_rotation_sigma_deg)) if self.rotation else 0.0
        )
        self.t_manip = rng.normal(0, self.sigma_robot, 3)
        self.r_manip = rng.normal(0, self.sigma_robot / self.lever) if self.rotation else 0.0
        self.env_prior, self.robot_prior = priors(u, self.state, self.rotation, s.lever_mm)
        # what is believed about each object's displacement in the estimate's unknowns
        # (mean, covariance): the priors at first; each scan updates them with its own measurements
        # only (the prior enters once), and each move shifts the manipulated object's by the
        # command (the robot knows its commands, not their errors) and widens it by its error
        zero = np.zeros(len(self.robot_prior))
        self.beliefs: dict[str, tuple[FloatArray, FloatArray]] = {
            self.env_slot: (zero, self.env_prior),
            self.manip_slot: (zero, self.robot_prior),
        }
        # the moves commanded so far, in the estimate's unknowns: the manipulated object's
        # features are looked for where the commands have put them
        self.commanded = zero.copy()
        # the error the prediction expects of each feature's fit in every scan, and of each
        # belief's mean after the updates so far (at first the prior's: the displacement)
        self.fit_errors = fit_errors or {}
        # and how the fits of one object's edges err together (they share the rays' grid)
        self.fit_between = fit_between or {}
        self.errors: dict[str, Expectation] = {
            self.env_slot: (zero, self.env_prior),
            self.manip_slot: (zero, self.robot_prior),
        }
        # how far a feature may be from where it is expected: three deviations of the
        # position errors (and of the rotation's, at the farthest feature), plus a margin
        self.window = search_window(displacement_reach(s.features, u, self.rotation))
        # a small face's points are taken as far from its boundary as its object's errors
        # and the sensor's may move them
        own = feature_reaches(s.features, self.manip_slot, u, self.rotation, s.lever_mm)
        self.margins = {k: patch_margin(v, noise) for k, v in own.items()}
        # how far each object may have turned: three deviations of its rotation's error
        self.turns = {
            f.id: turn_limit(f.slot == self.manip_slot, u, self.rotation, s.lever_mm)
            for f in s.features
        }
        self.outlier_mm = face_outlier_mm(noise)
        self.face_tolerances = face_tolerances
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
        """Relative error in the observed DOFs (environment minus manipulated), then rotation.

        The translation is the manipulated object's offset from the environment object
        in the environment object's own, turned axes, ``Rᵀ(t_env − t_manip)``: the
        clearance lies across the hole or the slot as it now is.  Until 2026-12-25 it was
        taken along the nominal axes, ``t_env − t_manip``.  Where a direction is not
        observed (along a screwdriver's slot), that is wrong by the turn times the
        displacement along it: the slot's centreline, moved along itself by ``t_x`` and
        turned by ``r``, crosses the blade's place ``r t_x`` from where the slot's origin
        went.  The measurement finds the centreline where it crosses, and the old test
        counted that as the estimate's error (cause 43 in docs/calibration.md)."""
        turned = self._offsets()[ENVIRONMENT][:3, :3]  # as the bodies are displaced
        t = self.q @ (turned.T @ (self.t_env - self.t_manip))
        return np.array([*t, self.r_env - self.r_manip]) if self.rotation else t

    def within(self, error: FloatArray) -> bool:
        c = self.s.instance.entry.clearance_mm
        k = len(self.q)
        ok = bool(np.all(np.abs(error[:k]) <= c))
        return ok and (not self.rotation or abs(float(error[k])) <= c / self.lever)

    def observe(self, c: Candidate, expected: Expected) -> Observation:
        """Update the beliefs with one scan; return what they then are
        (:class:`Observation`).

        On the first scan (the priors as beliefs) this is what the prediction computes for
        the pose, before the correcting motion.

        Raises:
            FittingError: a feature could not be fitted (its reason is the message).
        """
        lines = self.scan(c)
        p = c.pose
        features, expected = self._where_commanded(expected)
        events = feature_events(lines, features, self.face_tolerances)
        edges = match_events(events, expected, self.window)
        sensed = self.sensor.sensor.noise_at(p.standoff_mm)
        edge_outlier = edge_outlier_mm(sensed, p.ray_spacing_mm)
        points = np.concatenate([line.points[line.valid] for line in lines]).reshape(-1, 3)
        origins, directions = scan_rays(lines)
        forecast = dict(self.errors)  # each belief's error after one more such scan
        for slot in sorted({f.slot for f in self.s.features}):
            mine = [f for f in features if f.slot == slot]
            parts = [
                kind_of(f).measure(
                    f,
                    Seen(
                        edges.get(f.id, np.zeros((0, 3))),
                        points,
                        self.window,
                        self.margins[f.id],
                        self.outlier_mm,
                        edge_outlier,
                        kind_of(f).floor(sensed, p.ray_spacing_mm),
                        origins,
                        directions,
                        self.turns[f.id],
                    ),
                    self.state,
                    self.rotation,
                )
                for f in mine
            ]
            rows = np.concatenate([r for r, _, _ in parts])
            # (a fit the prediction does not expect: no mean error, the spread it claims)
            expects = [
                (e := self.fit_errors.get(f.id)) is not None and len(e[0]) == len(r)
                for f, (r, _, _) in zip(mine, parts, strict=True)
            ]
            fit = [
                self.fit_errors[f.id] if known else (np.zeros(len(r)), n)
                for f, known, (r, _, n) in zip(mine, expects, parts, strict=True)
            ]
            fit_error = (np.concatenate([m for m, _ in fit]), self._joint(mine, expects, fit))
            values = np.concatenate([v for _, v, _ in parts])
            if slot == self.manip_slot:  # measured from where the commands put it
                values = values + rows @ self.commanded
            noise = block_diag(*[n for _, _, n in parts])
            # what the features do not fix stays at the belief's mean (at first the prior's:
            # no displacement), as in the prediction, which uses the same priors and update
            mean, belief = self.beliefs[slot]
            gain, posterior = fuse(belief, rows, noise)
            self.beliefs[slot] = (mean + gain @ (values - rows @ mean), posterior)
            self.errors[slot] = _updated(self.errors[slot], gain, rows, fit_error)
            # one more scan: after the move (the peg's belief widened by it), the same fits
            widening = self.robot_prior if slot == self.manip_slot else 0.0
            again = fuse(posterior + widening, rows, noise)[0]
            mean_error, spread = self.errors[slot]
            forecast[slot] = _updated((mean_error, spread + widening), again, rows, fit_error)
        # an object no feature observes keeps its belief (the peg's widened by the move)
        if self.manip_slot not in {f.slot for f in self.s.features}:
            mean_error, spread = self.errors[self.manip_slot]
            forecast[self.manip_slot] = (mean_error, spread + self.robot_prior)
        env, manip = self.beliefs[self.env_slot][0], self.beliefs[self.manip_slot][0]
        return Observation(
            np.asarray(env - manip)[self.seen],
            self._relative(self.errors),
            self._relative(forecast),
        )

    def _joint(
        self, features: list[PlannedFeature], expects: list[bool], fit: list[Expectation]
    ) -> FloatArray:
        """The covariance of one object's fits' errors together: each fit's own
        (``fit``), and between two fits the prediction expects (``expects``) what
        :attr:`fit_between` says of them."""
        covariance = block_diag(*[c for _, c in fit])
        start = np.cumsum([0, *(len(m) for m, _ in fit)])
        for a, b in itertools.permutations(range(len(features)), 2):
            block = self.fit_between.get((features[a].id, features[b].id))
            if block is not None and expects[a] and expects[b]:
                covariance[start[a] : start[a + 1], start[b] : start[b + 1]] = block
                covariance[start[b] : start[b + 1], start[a] : start[a + 1]] = block.T
        return np.asarray(covariance)

    def _relative(self, errors: dict[str, Expectation]) -> Expectation:
        """The relative estimate's error (the environment's less the manipulated's, the
        two independent) in the observed DOFs."""
        (env, env_spread), (manip, manip_spread) = errors[self.env_slot], errors[self.manip_slot]
        return np.asarray(env - manip)[self.seen], self.observed(env_spread + manip_spread)

    def scan(self, c: Candidate) -> list[ScanLine]:
        """The laser lines of one scan at ``c``'s pose, its rays shifted along the slit by
        this scan's phase, over the bodies displaced by the trial's truth."""
        return self.sensor.scan(c.pose.phased(self.phase), self.rng, self._offsets())

    def _where_commanded(self, expected: Expected) -> tuple[list[PlannedFeature], Expected]:
        """The features, and their expected edge events, with the manipulated object's
        moved by the commands so far (the robot knows where it sent the object).  Before
        2026-12-17 the loop looked for them where they were before its first correction,
        which is right only while the corrections are small beside the search window (of
        the bundled operations' 18 poses at 200 trials, one loop rate changed by 0.005)."""
        if not self.commanded.any():
            return self.s.features, expected
        turn = math.degrees(self.commanded[3]) if self.rotation else 0.0
        move = pose_matrix(list(self.state.T @ self.commanded[:3]), [0.0, 0.0, turn])
        features = [f.moved(move) if f.slot == self.manip_slot else f for f in self.s.features]
        mine = {f.id for f in self.s.features if f.slot == self.manip_slot}
        shifted = expected.moved(mine, move[:3, :3], move[:3, 3])
        return features, shifted

    def observed(self, covariance: FloatArray) -> FloatArray:
        """The block of an estimate's ``covariance`` in the observed DOFs."""
        return np.asarray(covariance[np.ix_(self.seen, self.seen)])

    def inserted_after(self, correction: FloatArray) -> bool:
        """Whether the insertion succeeds after the robot corrects by ``correction``, the
        trial then left as it was (but for its generator, which drew the move's error)."""
        saved = (
            self.t_manip.copy(),
            self.r_manip,
            dict(self.beliefs),
            dict(self.errors),
            self.commanded.copy(),
        )
        self.move(correction)
        ok = self.within(self.true_error())
        self.t_manip, self.r_manip, self.beliefs, self.errors, self.commanded = saved
        return ok

    def move(self, correction: FloatArray) -> None:
        """The robot moves the peg by ``correction`` (in the observed DOFs), with its error."""
        k = len(self.q)
        mean, belief = self.beliefs[self.manip_slot]
        commanded = np.zeros(len(mean))
        commanded[self.seen] = correction
        self.commanded = self.commanded + commanded
        self.beliefs[self.manip_slot] = (mean + commanded, belief + self.robot_prior)
        mean_error, spread = self.errors[self.manip_slot]
        self.errors[self.manip_slot] = (mean_error, spread + self.robot_prior)
        self.t_manip = (
            self.t_manip + self.q.T @ correction[:k] + self.rng.normal(0, self.sigma_robot, 3)
        )
        if self.rotation:
            self.r_manip += float(correction[k]) + self.rng.normal(0, self.sigma_robot / self.lever)


def _updated(
    error: Expectation, gain: FloatArray, rows: FloatArray, fit_error: Expectation
) -> Expectation:
    """A belief's ``error`` (mean, covariance) after an update of gain ``gain`` by
    measurements ``rows`` that err by ``fit_error``, independently of it but for the mean
    (each scan misreads alike): ``(I − K R) d + K β`` and ``(I − K R) S (I − K R)ᵀ +
    K C Kᵀ``.  A move leaves the mean (the robot knows its commands) and widens the
    manipulated object's by the robot's error."""
    (mean, spread), (fit_mean, fit_spread) = error, fit_error
    keep = np.eye(len(mean)) - gain @ rows
    return (
        np.asarray(keep @ mean + gain @ fit_mean),
        np.asarray(keep @ spread @ keep.T + gain @ fit_spread @ gain.T),
    )
