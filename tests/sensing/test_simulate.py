"""Simulated execution: repeatable trials, recorded failures, the report and its plot."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from apo_kb.kb import KnowledgeBase, read_catalog
from apo_kb.planning.strategy import middle_noise
from apo_kb.sensing.outcome import wilson_interval
from apo_kb.sensing.simulate import simulate
from tests.conftest import CATALOG, run_cli


@pytest.fixture(scope="module")
def kb() -> KnowledgeBase:
    return read_catalog(CATALOG)


def test_trials_repeat_with_the_seed(kb: KnowledgeBase) -> None:
    a = simulate(kb, "block_along_wall_w20", trials=8, seed=3, candidates=1).to_dict()
    b = simulate(kb, "block_along_wall_w20", trials=8, seed=3, candidates=1).to_dict()
    assert a == b
    assert a["candidates"][0]["trials"] == 8


def test_every_bundled_example_runs_and_failures_are_counted(kb: KnowledgeBase) -> None:
    for instance in sorted(kb.instances):
        outcome = simulate(kb, instance, trials=3, seed=0, candidates=1).outcomes[0]
        failed = outcome.trials - outcome.loop
        assert sum(outcome.failures.values()) == failed, instance
    gear = simulate(kb, "gear_mating_m1", trials=12, seed=0, candidates=1).outcomes[0]
    # three laser lines cross each flank; when noise hides one, the line fit has too few
    # points: recorded as the trial's reason, not raised
    assert any("fit failed: a line fit needs at least 3 points" in k for k in gear.failures)


def test_wilson_interval_bounds() -> None:
    assert wilson_interval(0, 10)[0] == 0.0
    assert wilson_interval(10, 10)[1] == 1.0
    low, high = wilson_interval(50, 100)
    assert low < 0.5 < high and high - low < 0.2


def test_cli_report_and_plot(tmp_path: Path) -> None:
    report, plot = tmp_path / "sim.json", tmp_path / "sim.svg"
    code, out = run_cli(
        "simulate",
        "block_along_wall_w20",
        "--trials",
        "5",
        "--candidates",
        "2",
        "-o",
        str(report),
        "--svg",
        str(plot),
    )
    assert code == 0 and out.splitlines()[0].startswith("instance")
    data = json.loads(report.read_text())
    assert len(data["instances"][0]["candidates"]) == 2
    assert plot.read_text().count("<circle") == 2


def test_cli_shares_the_operation_arguments_with_plan(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _ = run_cli("simulate", "peg_in_hole_r6", "--trials", "1")
    err = capsys.readouterr().err
    assert code == 1 and "apo-kb: simulate: no task-instance has id 'peg_in_hole_r6'" in err
    assert "did you mean 'peg_in_hole_r5'?" in err
    monkeypatch.chdir(CATALOG.parent)
    bad = "tests/cases/invalid-catalog/instance_unknown_object.yaml"
    code, text = run_cli("simulate", bad, "--trials", "1")
    assert code == 1 and "scene/unknown-object" in text
    assert "fix them before running simulate" in capsys.readouterr().err


def test_carried_objects_move_with_their_slot(kb: KnowledgeBase) -> None:
    from apo_kb.planning.strategy import plan
    from apo_kb.sensing.trial import MANIPULATED, rigid_bodies

    s = plan(kb, "pin_into_groove_s6")
    bodies = rigid_bodies(s)
    assert s.geometry is not None
    pin = s.geometry.meshes["pin"].bounds
    manipulated = bodies[MANIPULATED].bounds
    assert np.all(manipulated[0] <= pin[0]) and np.all(pin[1] <= manipulated[1])


def test_fuse_is_the_scalar_kalman_update() -> None:
    from apo_kb.planning.evaluation import fuse

    gain, posterior = fuse(np.array([[4.0]]), np.array([[1.0]]), np.array([[1.0]]))
    assert gain[0, 0] == pytest.approx(0.8) and posterior[0, 0] == pytest.approx(0.8)
    # a prior that is exactly known stays so, without an inverse of it
    gain, posterior = fuse(np.zeros((1, 1)), np.array([[1.0]]), np.array([[1.0]]))
    assert gain[0, 0] == 0.0 and posterior[0, 0] == 0.0


def _edge_along_x(slot: str, size: float, fixes_rotation: bool) -> Any:
    """A straight edge along x through the origin, on a horizontal face, measured across."""
    from apo_kb.sensor_geometry.features import PlannedFeature

    return PlannedFeature(
        "e",
        slot,
        "straight_edge",
        "straight_edge",
        np.array([[0.0, 1.0, 0.0]]),
        fixes_rotation,
        np.zeros(3),
        size,
        np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 0.0, 1.0]),
    )


def test_an_edge_point_of_the_other_slot_edge_does_not_pull_the_fit() -> None:
    """Eleven points on the edge y = 0 and one of the slot's other edge, 1.2 mm away: the
    fit leaves it out (it lies beyond the limit from the points' repeated-median line), so
    the measured offset is the edge's, not 0.1 mm off."""
    from apo_kb.primitives import kind_of
    from apo_kb.primitives.base import Seen

    edge = _edge_along_x("bolt", 12.0, False)
    rng = np.random.default_rng(0)
    x = np.linspace(-5, 5, 11)
    points = np.column_stack([x, rng.normal(0, 0.01, 11), np.zeros(11)])
    points = np.vstack([points, [[5.5, 1.2, 0.0]]])
    q = np.array([[0.0, 1.0, 0.0]])
    none = np.zeros((0, 3))
    _, values, _ = kind_of(edge).measure(edge, Seen(points, none, 2.0, 0.0, 0.3, 0.4), q, False)
    assert abs(float(values[0])) < 0.02
    seen = Seen(points, none, 2.0, 0.0, 0.3, 10.0)  # no point left out
    _, pulled, _ = kind_of(edge).measure(edge, seen, q, False)
    assert abs(float(pulled[0])) > 0.05


def test_a_point_of_another_edge_beyond_a_short_edges_end_is_left_out() -> None:
    """Cause 40 (docs/calibration.md): the points of a 0.8 mm gear flank scatter by
    about 0.09 mm across it (where it falls between rays 0.33 mm apart), and the scan's
    last line, past the flank's end, gives the neighbouring tooth's edge 1.07 mm away
    (seed 4's operation 64, trial 0, as measured).  A first least-squares line through
    all nine turned towards that point (its angle 1.39 rad) and kept it: the offset came
    out at -0.154 mm, 0.11 mm off the eight's -0.040.  The repeated-median line is the
    eight's, and the point is left out."""
    from apo_kb.primitives import kind_of
    from apo_kb.primitives.base import Seen

    edge = _edge_along_x("gear", 0.815, True)
    flank = [
        [0.196, -0.107],
        [0.137, -0.086],
        [0.034, -0.145],
        [0.004, -0.093],
        [-0.067, -0.061],
        [-0.077, 0.051],
        [-0.168, 0.034],
        [-0.207, 0.087],
    ]
    points = np.array([[x, y, 0.0] for x, y in [*flank, [-0.257, -1.065]]])
    q, none = np.zeros((0, 3)), np.zeros((0, 3))
    seen = Seen(points, none, 1.403, 0.0, 0.3, 0.402)
    _, values, _ = kind_of(edge).measure(edge, seen, q, True)
    own = np.mean([y for _, y in flank])
    assert len(values) == 2  # the offset across, and the angle
    assert float(values[0]) == pytest.approx(own, abs=0.01)
    assert abs(float(values[1])) < 0.6
    # with the far point counted the mean is more than 0.1 mm off, as the first fit left it
    assert abs(float(np.mean(points[:, 1])) - own) > 0.1


def test_line_residuals_follow_siegels_repeated_median() -> None:
    """The vectorised residuals are those of the repeated-median line written out point by
    point (slopes between points at the same place along the edge left out), on 300
    random sets of 3 to 30 points, a third of them with half their points at one place
    along the edge."""
    from apo_kb.primitives.fits import line_residuals

    def written_out(points: Any, direction: Any, max_turn: float = np.inf) -> Any:
        d = direction[:2] / np.linalg.norm(direction[:2])
        u, v = points[:, :2] @ d, points[:, :2] @ np.array([-d[1], d[0]])
        medians = []
        for i in range(len(u)):
            slopes = [(v[j] - v[i]) / (u[j] - u[i]) for j in range(len(u)) if u[j] != u[i]]
            if slopes:
                medians.append(np.median(slopes))
        slope = np.median(medians) if medians else 0.0
        if np.isfinite(max_turn):
            slope = np.clip(slope, -np.tan(max_turn), np.tan(max_turn))
        return np.abs(v - slope * u - np.median(v - slope * u)) / np.hypot(1.0, slope)

    rng = np.random.default_rng(7)
    for case in range(300):
        n = int(rng.integers(3, 31))
        points = rng.normal(size=(n, 3))
        direction = rng.normal(size=3)
        if case % 3 == 0:  # along x, half the points at one x
            points[: n // 2, 0] = points[0, 0]
            direction = np.array([1.0, 0.0, 0.0])
        assert np.allclose(line_residuals(points, direction), written_out(points, direction))
        turn = float(rng.uniform(0.0, 0.5))  # a line turned at most this far
        bounded = line_residuals(points, direction, turn)
        assert np.allclose(bounded, written_out(points, direction, turn))


def test_an_upright_edge_gets_no_repeated_median_line() -> None:
    """An edge along the vertical has no direction in the horizontal plane that the
    line fit works in: a fitting error, not a division by zero."""
    from apo_kb.primitives.fits import FittingError, line_residuals

    points = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.01, 0.0, 2.0]])
    with pytest.raises(FittingError, match="upright"):
        line_residuals(points, np.array([0.0, 0.0, 1.0]))


def test_a_short_edges_first_line_turns_no_further_than_its_object() -> None:
    """Cause 42 (docs/calibration.md): three points matched to a gear's 0.8 mm flank, the
    third the far boundary of the upper gear's shadow 1.0 mm across (seed 4's operation
    64 with the template's scan pitch at ``m / 2``, trial 79, as measured).  Of three
    points each one's median slope is the mean of its two, so the repeated-median line
    turned towards the third and passed within 0.14 mm of it: the three were fitted and
    the offset came out 0.33 mm off the two's.  The fixed gear turns by 1° (one
    deviation), so the line may turn 3° from the flank's direction: the third lies
    0.96 mm off that line, two points are left, and the flank is not found, as the plan
    counts a flank with too few points of its own."""
    from apo_kb.primitives import kind_of
    from apo_kb.primitives.base import Seen
    from apo_kb.primitives.fits import FittingError

    edge = _edge_along_x("gear", 0.815, True)
    points = np.array([[0.257, -0.001, 0.0], [0.19, 0.023, 0.0], [0.456, 0.999, 0.0]])
    q, none = np.zeros((0, 3)), np.zeros((0, 3))
    free = Seen(points, none, 1.403, 0.0, 0.3, 0.402)
    _, values, _ = kind_of(edge).measure(edge, free, q, True)
    assert float(values[0]) - 0.011 > 0.3  # the two's offset is 0.011
    bounded = Seen(points, none, 1.403, 0.0, 0.3, 0.402, turn=3 * np.radians(1.0))
    with pytest.raises(FittingError, match="at least 3 points, got 2"):
        kind_of(edge).measure(edge, bounded, q, True)


def test_an_event_nearer_another_expected_one_is_not_the_features() -> None:
    """Cause 41 (docs/calibration.md): on a laser line whose expected flank event is
    missing from a trial's scan, the nearest event within reach on the same side may be
    one the predicted scans show elsewhere on that line (the far boundary of another
    object's shadow on the face, 1.0 to 1.1 mm across a gear's flank).  It is passed
    over; an event nearer the expected one than to any such is taken."""
    from apo_kb.sensing.association import Expected, match_events
    from apo_kb.sensing.events import EdgeEvents

    expected = np.array([-0.243, -0.079, 0.0])
    rival = np.array([0.425, 1.078, 0.0])
    expect = Expected({"e1p": [(10, -1, expected)]}, {"e1p": [(10, -1, rival)]})

    def observed(*points: list[float], line: int = 10, side: int = -1) -> dict[str, Any]:
        n = len(points)
        return {"e1p": EdgeEvents(np.array(points), np.full(n, line), np.full(n, side))}

    assert len(match_events(observed([0.382, 1.016, 0.0]), expect, 1.403)["e1p"]) == 0
    got = match_events(observed([0.382, 1.016, 0.0], [-0.2, -0.05, 0.0]), expect, 1.403)
    assert np.allclose(got["e1p"], [[-0.2, -0.05, 0.0]])
    # without the rival the shadow's boundary is within reach and taken
    alone = Expected(expect.own, {})
    assert len(match_events(observed([0.382, 1.016, 0.0]), alone, 1.403)["e1p"]) == 1
    # a rival on another line, or on the other side, does not count
    elsewhere = Expected(expect.own, {"e1p": [(11, -1, rival), (10, 1, rival)]})
    assert len(match_events(observed([0.382, 1.016, 0.0]), elsewhere, 1.403)["e1p"]) == 1


def test_an_edge_with_too_few_points_of_its_own_is_not_found() -> None:
    """Three points matched to a flank, two of them another edge's 0.8 and 1.1 mm off
    (seed 4's operation 64, trial 5).  The repeated-median line of three is the
    majority's, here the other edge's two, and two points are too few for a line: the
    edge is not found, as the plan counts a flank without its points (before, the three
    were fitted, 0.66 mm off)."""
    from apo_kb.primitives import kind_of
    from apo_kb.primitives.base import Seen
    from apo_kb.primitives.fits import FittingError

    edge = _edge_along_x("gear", 0.815, True)
    points = np.array([[0.293, 0.073, 0.0], [0.433, 1.09, 0.0], [0.208, 0.823, 0.0]])
    seen = Seen(points, np.zeros((0, 3)), 1.403, 0.0, 0.3, 0.402)
    with pytest.raises(FittingError, match="at least 3 points, got 2"):
        kind_of(edge).measure(edge, seen, np.zeros((0, 3)), True)


def test_a_fit_takes_as_many_points_as_its_primitive_asks() -> None:
    """A depth camera's plane asks 4 points (3 parameters and one for the residual); the
    plane fit's own least is 3.  The simulated fit fails with 3 where the plan counts 4,
    and fits with 4; the same with a primitive that asks 3."""
    from dataclasses import replace

    from apo_kb.primitives import kind_of
    from apo_kb.primitives.base import Seen
    from apo_kb.primitives.fits import FittingError
    from apo_kb.sensor_geometry.features import PlannedFeature

    face = PlannedFeature(
        "f", "shaft", "planar_face", "planar_face", np.array([[0.0, 0.0, 1.0]]), False,
        np.zeros(3), 4.0, None, np.array([0.0, 0.0, 1.0]), 4,
    )  # fmt: skip
    square = np.array([[0.1, 0.1, 0.0], [-0.1, 0.1, 0.01], [0.1, -0.1, -0.01], [-0.1, -0.1, 0.0]])
    q = np.array([[0.0, 0.0, 1.0]])
    none = np.zeros((0, 3))
    kind_of(face).measure(face, Seen(none, square, 1.0, 0.0, 0.3, 0.4), q, False)
    with pytest.raises(FittingError, match="a plane fit needs at least 4 points, got 3"):
        kind_of(face).measure(face, Seen(none, square[:3], 1.0, 0.0, 0.3, 0.4), q, False)
    three = replace(face, min_points=3)
    kind_of(three).measure(three, Seen(none, square[:3], 1.0, 0.0, 0.3, 0.4), q, False)


def test_with_one_observation_the_loop_is_the_single_shot(kb: KnowledgeBase) -> None:
    for instance in sorted(kb.instances):
        outcome = simulate(
            kb, instance, trials=30, seed=1, candidates=1, max_observations=1
        ).outcomes[0]
        fitted = outcome.trials - sum(n for k, n in outcome.failures.items() if "fit failed" in k)
        assert outcome.loop == outcome.single_shot, instance
        assert outcome.loop_lost == outcome.loop_won == 0  # trial by trial
        assert outcome.loop_worse_p == 1.0
        assert outcome.observations == outcome.trials
        assert fitted >= outcome.single_shot


@pytest.mark.parametrize(
    "instance",
    [
        "block_along_wall_w20",
        "block_into_hole_w20",
        "gear_mating_m1",
        "peg_in_hole_r5",
        "pin_into_groove_s6",
        "screwdriver_on_m8_bolt",
    ],
)
def test_the_loop_never_does_worse_than_one_look(kb: KnowledgeBase, instance: str) -> None:
    """Observed on the same truths: the loop's 95 % interval reaches the single shot's rate
    (it observes again only when that is predicted to help, and corrects by its best
    estimate).  Before the loop carried one belief per object across its scans, it was below
    the single shot's rate on 12 of the 18 bundled poses at 200 trials (the wall at 15°: 0.380
    against 0.715)."""
    outcome = simulate(kb, instance, trials=80, seed=5, candidates=1).outcomes[0]
    high = wilson_interval(outcome.loop, outcome.trials)[1]
    assert high >= outcome.single_shot / outcome.trials, (outcome.loop, outcome.single_shot)
    # trial by trial: the trials the loop lost to the single shot are no more than chance
    assert outcome.loop - outcome.single_shot == outcome.loop_won - outcome.loop_lost
    assert outcome.loop_worse_p >= 0.05, (outcome.loop_lost, outcome.loop_won)


def test_a_later_scan_that_cannot_be_fitted_does_not_fail_the_trial(
    kb: KnowledgeBase, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Every scan after the first fails its fit: the loop then inserts where the first
    estimate put the peg, as the single shot does (each with its own draw of the robot's
    error for the move), instead of counting the trial as failed."""
    from apo_kb.primitives.fits import FittingError
    from apo_kb.sensing import trials as module

    real, calls = module._attempt, {"n": 0}

    def first_only(t: object, c: object, expected: object) -> object:
        calls["n"] += 1
        if t is not calls.get("trial"):
            calls["trial"] = t
            return real(t, c, expected)  # type: ignore[arg-type]
        return FittingError("a line fit needs at least 3 points, got 2")

    monkeypatch.setattr(module, "_attempt", first_only)
    outcome = simulate(kb, "peg_in_hole_r5", trials=40, seed=2, candidates=1).outcomes[0]
    assert calls["n"] > 40  # the loop did ask for later scans (the peg's loop takes three)
    assert not any(k.startswith("fit failed") for k in outcome.failures)
    assert outcome.loop + outcome.failures["inserted outside the clearance"] == outcome.trials
    low, high = wilson_interval(outcome.loop, outcome.trials)
    assert low <= outcome.single_shot / outcome.trials <= high


def test_worker_processes_give_the_same_result_as_one(kb: KnowledgeBase) -> None:
    """Trials shared among 2 or 3 forked workers give the report of one process, byte for
    byte (each trial draws from its own generator, seeded by seed, candidate, trial)."""
    one = simulate(kb, "block_into_hole_w20", trials=12, seed=5, candidates=2)
    for jobs in (2, 3):
        many = simulate(kb, "block_into_hole_w20", trials=12, seed=5, candidates=2, jobs=jobs)
        assert json.dumps(many.to_dict()) == json.dumps(one.to_dict())


def test_a_split_run_adds_up_to_one_run(kb: KnowledgeBase) -> None:
    """Trials 0-7 and 8-15, run apart (as on two machines), count what one run of 16 does."""
    whole = simulate(kb, "peg_in_hole_r5", trials=16, seed=3, candidates=1).outcomes[0]
    parts = [
        simulate(kb, "peg_in_hole_r5", trials=8, seed=3, candidates=1, first_trial=start)
        for start in (0, 8)
    ]
    first, second = (p.outcomes[0] for p in parts)
    assert first.trials + second.trials == whole.trials
    assert first.single_shot + second.single_shot == whole.single_shot
    assert first.loop + second.loop == whole.loop
    assert first.observations + second.observations == whole.observations
    assert first.failures + second.failures == whole.failures


def test_the_loop_looks_for_the_moved_object_where_it_was_sent(kb: KnowledgeBase) -> None:
    """After a correction, the manipulated object's features (and their expected edge
    events) are where the command put them; the environment's stay."""
    from apo_kb.sensing.trial import Trial

    s, _, sim, tolerances, expected = _planned_scan(kb, "peg_in_hole_r5")
    t = Trial(s, sim, np.random.default_rng(0), tolerances)
    assert t._where_commanded(expected) == (s.features, expected)
    t.move(np.array([0.2, -0.1]))
    features, shifted = t._where_commanded(expected)
    step = t.q.T @ np.array([0.2, -0.1])
    for before, after in zip(s.features, features, strict=True):
        moved = before.slot == s.instance.manipulated
        assert np.allclose(after.centre - before.centre, step if moved else 0.0)
        for kind in ("own", "foreign"):
            pairs = zip(
                getattr(expected, kind).get(before.id, []),
                getattr(shifted, kind).get(before.id, []),
                strict=True,
            )
            for (_, _, p), (_, _, q) in pairs:
                assert np.allclose(q - p, step if moved else 0.0)
    assert any(f.slot == s.instance.manipulated for f in s.features)


@pytest.mark.parametrize("instance", ["peg_in_hole_r5", "block_into_hole_w20"])
def test_the_loops_first_look_expects_what_the_plan_predicts(
    kb: KnowledgeBase, instance: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The error the loop expects of its first estimate (by which it decides whether to
    look again) is the plan's: over trials, its mean and spread after the correcting move
    are the prediction's (which also averages over the fits' claims, drawn per trial).

    But for one thing: since cause 51 the plan conditions each way a circle's laser lines
    meet it on the displacement that makes it, which gives the peg's estimate a mean error
    (−0.0067 mm here); the loop's expectation does not condition on the lines its scan
    met, so it is compared with the plan's without that (an open gap, docs/calibration.md
    cause 51)."""
    from apo_kb.planning import evaluation
    from apo_kb.planning.evaluation import feature_errors, predict
    from apo_kb.planning.strategy import context
    from apo_kb.sensing.trial import Trial

    s, sensor, sim, tolerances, expected = _planned_scan(kb, instance)
    ctx = context(s, sensor)
    fits = feature_errors(s.chosen, ctx)
    conditioned = predict(s.chosen, ctx)
    monkeypatch.setattr(evaluation, "_conditioned", lambda total, bias, *_: (total, bias))
    predicted = predict(s.chosen, ctx)
    assert conditioned.bias is not None and predicted.bias is not None
    if instance == "peg_in_hole_r5":  # the gap: the conditioned mean, which the loop lacks
        assert np.abs(conditioned.bias - predicted.bias).max() > 0.005
    else:
        assert conditioned.bias == pytest.approx(predicted.bias)
    means, spreads = [], []
    for k in range(40):
        t = Trial(s, sim, np.random.default_rng([0, k]), tolerances, True, fits)
        mean, spread = t.observe(s.chosen, expected).error
        means.append(mean)
        spreads.append(spread + t.observed(t.robot_prior))
    n = len(predicted.sigma_mm)
    sigma = np.sqrt(np.diagonal(np.mean(spreads, axis=0)))[:n]
    assert sigma == pytest.approx(predicted.sigma_mm, rel=0.1)
    assert predicted.bias is not None
    assert np.mean(means, axis=0)[:n] == pytest.approx(predicted.bias[:n], abs=0.1 * min(sigma))


def test_the_loops_first_look_expects_the_plans_probability_where_edges_share_the_grid(
    kb: KnowledgeBase,
) -> None:
    """The screwdriver's two slot walls share the rays' grid, and the plan counts their
    fits' errors together (cause 44).  The loop's first look must expect of its estimate
    what the plan predicts of the pose, so it expects the pair's covariance too
    (:func:`~apo_kb.planning.evaluation.between_features`, cause 45): over trials, the
    success it expects of inserting now is the plan's probability.  With the walls taken
    as independent it expected 0.514 where the plan gives 0.5515."""
    from apo_kb.planning.evaluation import between_features, feature_errors
    from apo_kb.planning.insertion import success_probability
    from apo_kb.planning.strategy import context
    from apo_kb.sensing.trial import Trial

    s, sensor, sim, tolerances, expected = _planned_scan(kb, "screwdriver_on_m8_bolt")
    ctx = context(s, sensor)
    fits, pairs = feature_errors(s.chosen, ctx), between_features(s.chosen, ctx)
    assert set(pairs) == {("e1p", "e2p")}
    chances = []
    for k in range(30):
        t = Trial(s, sim, np.random.default_rng([0, k]), tolerances, True, fits, pairs)
        mean, spread = t.observe(s.chosen, expected).error
        covariance = spread + t.observed(t.robot_prior)
        chances.append(
            success_probability(
                covariance, len(t.q), s.instance.entry.clearance_mm, s.lever_mm, -mean
            )
        )
    assert float(np.mean(chances)) == pytest.approx(s.chosen.probability, abs=0.01)


def test_trying_the_single_shot_leaves_the_trial_as_it_was(kb: KnowledgeBase) -> None:
    """The single shot is tried on the loop's own trial: moving and inserting, then
    restoring everything the loop goes on from (the beliefs, the errors the plan expects
    of them, the commands and the truth), but for the generator."""
    from apo_kb.planning.evaluation import feature_errors
    from apo_kb.planning.strategy import context
    from apo_kb.sensing.trial import Trial

    s, sensor, sim, tolerances, expected = _planned_scan(kb, "peg_in_hole_r5")
    assert s.chosen is not None
    fits = feature_errors(s.chosen, context(s, sensor))
    t = Trial(s, sim, np.random.default_rng(3), tolerances, True, fits)
    seen = t.observe(s.chosen, expected)

    def state() -> list[object]:
        return [
            t.t_manip.tolist(),
            t.r_manip,
            t.commanded.tolist(),
            {k: (m.tolist(), c.tolist()) for k, (m, c) in t.beliefs.items()},
            {k: (m.tolist(), c.tolist()) for k, (m, c) in t.errors.items()},
        ]

    before = state()
    t.inserted_after(seen.estimate)
    assert state() == before


def _planned_scan(kb: KnowledgeBase, instance: str) -> tuple[Any, Any, Any, dict[str, float], Any]:
    """An instance planned, with its sensor, the simulated sensor, the edges' face
    tolerances and the chosen pose's expected edge events."""
    from apo_kb.planning.strategy import plan
    from apo_kb.sensing.association import expected_events, face_tolerances
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import rigid_bodies

    s = plan(kb, instance)
    assert s.geometry is not None and s.chosen is not None
    sensor = kb.sensors[s.instance.sensor].value
    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    tolerances = face_tolerances(s, middle_noise(s, sensor))
    expected = expected_events(sim, s.chosen, s.features, tolerances)
    return s, sensor, sim, tolerances, expected
