"""The calibration study's machinery (benchmarks/bench_calibration.py), on a fast subset.

The full study is a documented benchmark command (docs/calibration.md); here one generated
operation per task model is checked against every catalogue rule and simulated briefly,
and the statistics are checked on hand-built records.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from apo_kb.planning.candidates import Candidate
from apo_kb.planning.strategy import middle_noise, plan
from apo_kb.rules import check
from tests.conftest import ROOT, with_laser_limit

FloatArray = NDArray[np.float64]

_SPEC = importlib.util.spec_from_file_location(
    "bench_calibration", ROOT / "benchmarks" / "bench_calibration.py"
)
assert _SPEC is not None and _SPEC.loader is not None
bench: Any = importlib.util.module_from_spec(_SPEC)
sys.modules["bench_calibration"] = bench
_SPEC.loader.exec_module(bench)
_SCALE_SPEC = importlib.util.spec_from_file_location(
    "bench_scale", ROOT / "benchmarks" / "bench_scale.py"
)
assert _SCALE_SPEC is not None and _SCALE_SPEC.loader is not None
bench_scale: Any = importlib.util.module_from_spec(_SCALE_SPEC)
_SCALE_SPEC.loader.exec_module(bench_scale)


def test_generation_is_deterministic_and_covers_every_task_model() -> None:
    specs = [bench.spec(7, i) for i in range(6)]
    assert specs == [bench.spec(7, i) for i in range(6)]
    assert {s.archetype for s in specs} == set(bench.ARCHETYPES)
    for s in specs:
        assert 2.0 <= s.size_mm <= 25.0 and 0.01 <= s.clearance_mm <= 0.5
        assert 0.02 <= s.object_sigma_mm <= 0.5 and 0.005 <= s.robot_sigma_mm <= 0.1
        assert 0.5 <= s.noise_factor <= 3.0


@pytest.mark.parametrize("index", range(6))
def test_a_generated_operation_passes_every_rule_and_runs(index: int) -> None:
    s = bench.spec(3, index)
    kb, operation = bench.build(s)
    assert [str(d) for d in check(kb) if d.severity == "error"] == []
    instance = kb.instances[operation].value
    assert instance.clearance_mm == s.clearance_mm
    assert instance.uncertainty.object_position_sigma_mm == s.object_sigma_mm
    record = bench.run_one((s, 4, 3, None))
    assert "crashed" not in record, record
    assert all(c["trials"] == 4 for c in record["candidates"])


@pytest.mark.parametrize("index", range(6))
def test_a_generated_operation_runs_with_the_depth_camera(index: int) -> None:
    s = bench.spec(3, index)
    kb, operation = bench.build(s, "depth_camera")
    assert [str(d) for d in check(kb) if d.severity == "error"] == []
    camera = kb.sensors["depth_camera"].value
    bundled = bench.base().sensors["depth_camera"].value
    assert camera.depth_noise.a_mm == pytest.approx(bundled.depth_noise.a_mm * s.noise_factor)
    assert kb.instances[operation].value.sensor_ids() == ["depth_camera"]
    record = bench.run_one((s, 3, 3, "depth_camera"))
    assert "crashed" not in record, record
    assert all(c["trials"] == 3 for c in record["candidates"])


def test_the_generated_fit_is_the_clearance() -> None:
    s = bench.spec(3, 0)  # a peg
    kb, operation = bench.build(s)
    dims = kb.instances[operation].value.dimensions
    assert dims["hole_radius_mm"] - dims["radius_mm"] == pytest.approx(s.clearance_mm)
    hole = next(o for o in kb.scenes["peg_cell"].value.objects if o.id == "hole_block")
    assert hole.shape.inner_radius_mm == pytest.approx(dims["hole_radius_mm"])


SPEC = {"archetype": "peg_in_hole_r5"}


def test_summary_on_hand_built_records() -> None:
    def cand(predicted: float, successes: int, loop: int) -> dict[str, Any]:
        return {"predicted": predicted, "trials": 100, "single_shot": successes, "loop": loop}

    records = [
        {
            "spec": SPEC,
            "problems": [],
            "candidates": [cand(0.9, 90, 92), cand(0.5, 60, 60), cand(0.1, 10, 1)],
        },
        {"spec": SPEC, "problems": [], "candidates": [cand(0.8, 50, 50), cand(0.7, 70, 70)]},
        {"spec": SPEC, "problems": ["x"], "candidates": []},
    ]
    figures = bench.summary(records)
    assert figures["operations"] == 3 and figures["planned"] == 2 and figures["invalid"] == 1
    assert figures["poses"] == 5
    # 0.9 in [0.826, 0.945], 0.1 in [0.055, 0.174], 0.7 in [0.604, 0.781]; 0.5 and 0.8 out
    assert figures["inside_share"] == pytest.approx(3 / 5)
    assert figures["mean_signed_error"] == pytest.approx((0 - 0.1 + 0 + 0.3 + 0) / 5)
    assert figures["mean_regret"] == pytest.approx((0 + 0.2) / 2)  # the second chose 0.5 over 0.7
    assert figures["median_spearman"] == pytest.approx(1.0)  # only the first has 3 poses
    assert figures["loop_not_below_single_share"] == pytest.approx(
        4 / 5
    )  # 1 of 100 (at most 0.054) vs 0.1
    assert [row["count"] for row in figures["reliability"]] == [1, 1, 1, 1, 1]


def test_a_run_of_a_few_operations_updates_an_earlier_runs_records(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``--only`` runs the operations listed and ``--update`` puts them in place of an
    earlier run's records, the others kept as they were; another study's file, or an
    index outside the study, is refused with a message and exit 2."""
    import json

    earlier = tmp_path / "earlier.json"
    study = ["--seed", "1", "--operations", "2", "--trials", "2", "--jobs", "1"]
    assert bench.main([*study, "-o", str(earlier)]) == 0
    records = json.loads(earlier.read_text(encoding="utf-8"))["records"]
    records[0]["note"] = records[1]["note"] = "earlier"  # which records stay
    earlier.write_text(json.dumps({"records": records}), encoding="utf-8")
    updated = tmp_path / "updated.json"
    argv = [*study, "--only", "1", "--update", str(earlier), "-o", str(updated)]
    assert bench.main(argv) == 0
    now = json.loads(updated.read_text(encoding="utf-8"))
    assert [r.get("note") for r in now["records"]] == ["earlier", None]
    assert now["records"][1] == {k: v for k, v in records[1].items() if k != "note"}
    assert all(r["candidates"] for r in records)  # both planned and simulated
    assert now["summary"]["poses"] == sum(len(r["candidates"]) for r in records)
    capsys.readouterr()
    seed2 = [*study[:1], "2", *study[2:]]
    assert bench.main([*seed2, "--only", "1", "--update", str(earlier)]) == 2
    assert "is not that of --seed 2" in capsys.readouterr().err
    assert bench.main([*study, "--only", "1,7"]) == 2
    assert "operations [7] are not among the 2 run" in capsys.readouterr().err
    assert bench.main([*study, "--only", "1", "--update", str(tmp_path / "none.json")]) == 2
    assert "cannot read a study" in capsys.readouterr().err


def test_spearman() -> None:
    assert bench.spearman([1, 2, 3], [3, 2, 1]) == pytest.approx(-1.0)
    assert bench.spearman([1, 2], [1, 2]) is None
    assert bench.spearman([1, 1, 1], [1, 2, 3]) is None


def _operation(rates: tuple[float, ...]) -> dict[str, Any]:
    cands = [{"predicted": p, "single_shot": 0, "trials": 200, "loop": 0} for p in rates]
    return {"candidates": cands, "problems": [], "spec": {"archetype": "a"}}


def test_a_calibrated_model_ranks_close_candidates_no_better_than_chance() -> None:
    close = [_operation((0.30, 0.31, 0.32)) for _ in range(60)]
    far = [_operation((0.1, 0.5, 0.9)) for _ in range(60)]
    near = bench.oracle(close, "predicted", draws=40)
    apart = bench.oracle(far, "predicted", draws=40)
    assert near["median_spearman"] < 0.8 and near["spearman_reaching_0_8"] < 0.5
    assert apart["median_spearman"] == 1.0 and apart["spearman_reaching_0_8"] == 1.0
    for figures in (near, apart):  # a calibrated model: about 95 % inside
        assert 0.9 <= figures["inside_share"] <= 0.99


def test_the_reliability_diagram_is_svg(tmp_path: Path) -> None:
    svg = bench.reliability_svg(
        [{"bin": [0.5, 0.6], "count": 3, "predicted": 0.55, "observed": 0.4}], "t"
    )
    assert svg.startswith("<svg") and "<circle" in svg and svg.rstrip().endswith("</svg>")


def test_a_face_where_its_object_is_not_is_not_counted() -> None:
    """Found by the study (seed 1): the pin template placed the pin's top face at a fixed
    height (z = 6, the bundled pin's), so on a smaller pin its points floated in the air;
    the prediction counted them (P 0.693) and the simulation never succeeded (0 of 40).
    The laser passes through such points, so they no longer count: the pose is rejected.
    The template now takes the height from the instance (``pin_top_z_mm``); the floating
    face is made here by giving the scaled pin the bundled pin's height.  The sensor's
    noise is ×0.5 here, not the study's ×1.679: a small face's patch now keeps the points'
    error from its boundary, and at ×1.679 no laser line crosses the patch at all."""
    s = bench.Spec(0, "pin_into_groove_s6", 5.072, 0.0401, 0.1193, 0.0305, 0.5, 0.0, False)
    kb, operation = bench.build(s)
    assert plan(kb, operation).chosen is not None  # the template scales with the pin
    strategy = plan(kb, operation, dimensions={"pin_top_z_mm": 6.0})
    assert strategy.chosen is None
    assert any(
        "feature f2: 0 of its points pass (needs 3); no surface at the feature's point"
        in c.rejected
        for c in strategy.candidates
    )


def test_by_archetype_on_hand_built_records() -> None:
    records = [
        {
            "spec": {"archetype": "peg_in_hole_r5"},
            "candidates": [{"predicted": 0.9, "trials": 100, "single_shot": 80, "loop": 80}],
        },
        {"spec": {"archetype": "peg_in_hole_r5"}, "candidates": []},
    ]
    row = bench.by_archetype(records)["peg_in_hole_r5"]
    assert row["poses"] == 1 and row["not_plannable"] == 1
    assert row["inside_share"] == 0.0  # 0.9 is above [0.711, 0.867]
    assert row["mean_signed_error"] == pytest.approx(0.1)


def test_an_edge_where_its_part_is_not_is_not_counted() -> None:
    """Found by the study (seed 1): the gear template placed its flanks at fixed heights
    (z = -8 and -20, the bundled gears'), so on a gear of pitch radius 21 mm they floated;
    the prediction counted the edge points (P 0.892) and every simulated trial found none
    ("a line fit needs at least 3 points, got 0").  Probes beside each edge point find no
    surface on either side, so the pose is rejected.  The template now takes the heights
    from the instance; the floating flanks are made here by giving the bundled heights."""
    s = bench.Spec(0, "gear_mating_m1", 21.006, 0.1431, 0.1527, 0.0131, 1.522, 0.0, False)
    kb, operation = bench.build(s)
    assert plan(kb, operation).chosen is not None  # the template scales with the gears
    fixed = {"gear_face_z_mm": -8.0, "fixed_gear_face_z_mm": -20.0}
    strategy = plan(kb, operation, dimensions=fixed)
    assert strategy.chosen is None
    assert any("no surface beside the edge's point" in c.rejected for c in strategy.candidates)


def test_a_part_deeper_than_the_working_area_is_aimed_at_what_faces_the_laser(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The bundled peg twice as large (radius 10 mm): seen from 45° above, the side that
    faces the laser lies some 14 mm nearer than the peg's axis, past the working area's
    ±10 mm in depth when the pose aims at the features' centre.  The chosen pose aims
    nearer, along its view, and every passing sample lies in the working area; aimed at
    the centre (the shift switched off), no pose is feasible."""
    import numpy as np

    from apo_kb.planning import candidates as module
    from apo_kb.sensor_geometry.pose import working_area

    s = bench.Spec(0, "peg_in_hole_r5", 10.0, 0.05, 0.08, 0.02, 1.0, 0.0, False)
    kb, operation = bench.build(s)
    strategy = plan(kb, operation)
    c = strategy.chosen
    assert c is not None
    features = np.mean([f.centre for f in strategy.features], axis=0)
    moved = c.pose.origin + c.pose.standoff_mm * c.pose.view - features
    assert np.linalg.norm(np.cross(moved, c.pose.view)) < 1e-9  # along the view
    assert moved @ c.pose.view < -1.0  # nearer the sensor
    depth_area = working_area(kb.sensors["lrf"].value, c.pose)[1]
    for samples in c.passing.values():
        depth = np.einsum("ij,j->i", samples.points - samples.origins, c.pose.view)
        assert np.all(np.abs(depth - c.pose.standoff_mm) <= depth_area / 2 + 1e-6)
    monkeypatch.setattr(module, "_aim_shift", lambda *args: 0.0)
    assert plan(kb, operation).chosen is None


SCALES_BADLY = {"block_into_hole_w20"}
"""Templates that still plan a part twice as large markedly worse (docs/calibration.md)."""


@pytest.mark.parametrize(
    "archetype",
    [
        pytest.param(a, marks=pytest.mark.xfail(strict=True, reason="does not scale yet"))
        if a in SCALES_BADLY
        else a
        for a in bench.ARCHETYPES
    ],
)
def test_a_part_twice_as_large_plans_about_as_well(archetype: str) -> None:
    """Issue 10, item 5: the whole cell scaled by 2, clearance and errors unchanged."""
    single, double = bench_scale.table([1.0, 2.0], [archetype])[archetype]
    assert single is not None and double is not None
    assert double >= single - 0.02


def _study_operation(seed: int, index: int, limit_deg: float | None = None) -> tuple[Any, Any]:
    """A generated operation of the study, planned: its strategy and the chosen pose (with
    the laser's incidence limit at ``limit_deg``, if given)."""
    kb, operation = bench.build(bench.spec(seed, index))
    if limit_deg is not None:
        kb = with_laser_limit(kb, limit_deg)
    strategy = plan(kb, operation)
    assert strategy.chosen is not None
    return kb, strategy


def _scanned(seed: int, index: int, theta_deg: float) -> tuple[Any, Any, Any, Any, Candidate, Any]:
    """A generated operation of the study, planned, with its simulated sensor, the edges'
    face tolerances, its candidate at ``theta_deg`` and that pose's expected edge events."""
    from apo_kb.sensing.association import expected_events, face_tolerances
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import rigid_bodies

    kb, s = _study_operation(seed, index)
    assert s.geometry is not None
    sensor = kb.sensors[s.instance.sensor].value
    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    tolerances = face_tolerances(s, middle_noise(s, sensor))
    c = next(c for c in s.candidates if c.feasible and c.pose.theta_deg == theta_deg)
    return kb, s, sim, tolerances, c, expected_events(sim, c, s.features, tolerances)


def test_a_face_within_its_objects_turn_of_the_incidence_limit_is_not_counted(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Cause 34, found by the camera's study (seed 2, operation 1: a 21.1 mm block with
    0.28 mm clearance): at 65°, 35° elevation, the block's face f2 meets the camera
    within 0.2° of its 70° limit; the block turns by the robot's error (here 0.49°), and
    the scans of the trials where it turned the wrong way gave the face no point (16 of
    40 fits failed, predicted 0.964, observed 0.630 in 200).  Turned back by 0.5° the
    scan gives it its points, turned on by 0.5° none; the plan no longer counts a sample
    that its object's turn (three deviations) takes past the limit."""
    from apo_kb.planning import candidates as module
    from apo_kb.primitives.fits import FittingError
    from apo_kb.sensing.association import expected_events, face_tolerances
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import Trial, rigid_bodies

    kb, operation = bench.build(bench.spec(2, 1), "depth_camera")
    steep = "feature f2: 0 of its points pass (needs 4); incidence too steep once its object turns"
    at_65 = [c for c in plan(kb, operation).candidates if c.pose.theta_deg == 65.0]
    assert [c.rejected for c in at_65 if c.pose.elevation_deg == 35.0] == [steep]
    monkeypatch.setattr(module, "TURN_SIGMAS", 0.0)
    s = plan(kb, operation)
    c = next(c for c in s.candidates if c.pose.theta_deg == 65.0 and c.feasible)
    assert s.geometry is not None and c.pose.elevation_deg == 35.0
    sensor = kb.sensors[s.instance.sensor].value
    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    tolerances = face_tolerances(s, middle_noise(s, sensor))
    expected = expected_events(sim, c, s.features, tolerances)
    fitted = []
    for turn_deg in (0.5, -0.5):
        trial = Trial(s, sim, np.random.default_rng(0), tolerances)
        trial.r_manip = float(np.radians(turn_deg))
        try:
            trial.observe(c, expected)
            fitted.append(True)
        except FittingError as error:
            assert "plane fit needs at least 4 points, got 0" in str(error)
            fitted.append(False)
    assert fitted == [True, False]


def test_a_cameras_pixels_on_a_pegs_side_err_with_where_the_image_falls() -> None:
    """Cause 35, found by the camera's study (seed 2, operation 18: a 2.11 mm peg, predicted
    0.36, observed 0.24-0.28): the side's fit across the view scattered 0.0185 mm in the
    trials against 0.0074 planned.  Where the projector's ray meets the side at its limit,
    a pixel with one of its two sub-rays lit takes that one's depth along its own centre
    ray, off the side; which pixel, and by how much, changes with where the image falls.
    Over 16 phases of the noise-free image the fitted centre moves as the plan's phase
    errors say (within a quarter); without them the plan has none of it."""
    from apo_kb.planning.evaluation import _fitted
    from apo_kb.planning.strategy import context
    from apo_kb.primitives.cylindrical_face import HEIGHT
    from apo_kb.primitives.fits import fit_circle
    from apo_kb.sensing.association import face_tolerances
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import Trial, rigid_bodies

    kb, operation = bench.build(bench.spec(2, 18), "depth_camera")
    s = plan(kb, operation)
    # the pose the study chose when the cause was found (since cause 51 a runner-up)
    c = next(
        c
        for c in s.candidates
        if c.feasible and round(c.pose.theta_deg, 2) == 51.34 and c.pose.elevation_deg == 40.0
    )
    assert s.geometry is not None
    sensor = kb.sensors[s.instance.sensor].value
    f = next(f for f in s.features if f.kind == "cylindrical_face")
    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    tolerances = face_tolerances(s, middle_noise(s, sensor))
    window = Trial(s, sim, np.random.default_rng(0), tolerances).window
    centres = []
    for phase in np.arange(16) / 16 - 0.5:
        points = np.concatenate(
            [line.points[line.valid] for line in sim.scan(c.pose.phased(phase))]
        )
        radial = np.linalg.norm(points[:, :2] - f.centre[:2], axis=1)
        used = (np.abs(radial - f.size) <= window) & (
            np.abs(points[:, 2] - f.centre[2]) <= HEIGHT * f.size
        )
        centres.append(fit_circle(points[used], f.size, f.centre[:2]).centre)
    observed = np.array(centres).std(axis=0)
    ctx = context(s, sensor)
    with_phase = _fitted(f, c, ctx).covariance
    errors = c.phase_errors.pop(f.id)
    without = _fitted(f, c, ctx).covariance
    c.phase_errors[f.id] = errors
    planned = np.sqrt(np.diag(with_phase - without))
    assert observed.min() > 0.005  # the effect is there
    assert np.all(np.abs(planned / observed - 1) <= 0.25), (planned, observed)


def test_a_shadow_boundary_beside_a_rim_is_not_taken_for_the_rim() -> None:
    """Found by the study (seed 1, operation 66: a 3.2 mm peg over its hole): the nominal
    scan has events within 0.3 mm of the rim where the peg's shadow begins, beside no
    sample the plan counts; taken for the rim, they lay 0.25 mm outside it on average and
    pulled the fitted centre 0.065 mm off.  They are no longer expected of the rim."""
    from apo_kb.primitives import kind_of
    from apo_kb.sensing.association import (
        EXPECTED_MM,
        expected_events,
        face_tolerances,
        feature_events,
    )
    from apo_kb.sensing.lrf import SimulatedLRF
    from apo_kb.sensing.trial import rigid_bodies

    kb, s = _study_operation(1, 66)
    rim = next(f for f in s.features if f.kind == "circular_edge")
    lrf = SimulatedLRF(kb.sensors["lrf"].value, rigid_bodies(s), s.geometry.engine)
    tolerances = face_tolerances(s, lrf.sensor.noise)
    events = feature_events(lrf.scan(s.chosen.pose), s.features, tolerances)[rim.id]
    near = int((kind_of(rim).edge_distance(rim, events.points) <= EXPECTED_MM).sum())
    expected = expected_events(lrf, s.chosen, s.features, tolerances).own[rim.id]
    passing = s.chosen.passing[rim.id].points
    assert 0 < len(expected) < near  # some steps near the rim are not the rim's
    for _, _, point in expected:  # each expected one lies beside a counted sample
        gap = min(float(((point - p) ** 2).sum() ** 0.5) for p in passing)
        assert gap <= EXPECTED_MM + s.chosen.pose.ray_spacing_mm


def test_a_displaced_objects_shadow_beside_an_edge_lowers_the_prediction() -> None:
    """The prediction's side of the same cause (seed 1, operation 10: gears, where the
    gear above shadows the fixed gear's flank): some pose's flank points may be covered
    by the upper gear's shadow as the gears move, and the prediction counts the risk."""
    from apo_kb.planning.shadows import tails

    kb, operation = bench.build(bench.spec(1, 10))
    strategy = plan(kb, operation)
    clearance = strategy.instance.entry.clearance_mm
    risks = [
        float(tails(covered, clearance).max(initial=0.0))
        for c in strategy.candidates
        if c.feasible
        for covered in c.covered.values()
    ]
    assert max(risks) > 0.01


def test_a_hole_edge_moving_under_the_block_is_covered_where_the_geometry_says() -> None:
    """Found by the study (seed 1, operation 116: a 6.1 mm block over its hole beside the
    wall, the hole off by 0.48 mm, predicted 1.000, observed 0.970): in the six trials that
    failed, the hole had moved 0.9 to 1.2 mm towards the block, its edge had gone under the
    block, and the scan's face ended at the block's shadow, 0.4 to 0.6 mm short of the edge.
    The plan now finds how far the edge may move before the block covers it.  From the
    geometry: the block's side is the clearance inside the edge, and the line of sight to
    the face passes under the block's bottom (its height ``h`` over the face) ``h`` times
    the view's slope towards the block before it reaches the face; the plan's figure is
    that, to within a thirty-second of a deviation (the plan cuts its quarter-deviation
    steps into sixteen parts; until cause 47 it was placed to within a quarter)."""
    kb, operation = bench.build(bench.spec(1, 116))
    strategy = plan(kb, operation)
    chosen = strategy.chosen
    assert chosen is not None
    (edge,) = strategy.features
    scene = kb.scenes[strategy.instance.entry.scene].value
    block = next(o for o in scene.objects if o.id == "block")
    height = block.pose.position_mm[2] - block.shape.size_mm[2] / 2  # over the face (z = 0)
    view = chosen.pose.view
    assert edge.centre[1] < 0  # the edge lies at -y, the block inside it (towards +y)
    slope = abs(float(view[1] / view[2]))
    expected = strategy.instance.entry.clearance_mm + height * slope
    covered = chosen.covered[edge.id]
    sigma = covered[0, 2]
    assert np.isfinite(covered[:, 1]).all() and np.isinf(covered[:, 0]).all()
    assert abs(covered[:, 1].min() - expected) <= sigma / 32
    assert chosen.probability is not None and chosen.probability < 0.999


def test_a_straight_edges_points_stay_away_from_its_corners() -> None:
    """Found by the study (seed 1, operation 55: a 10.8 mm block into its hole): the scan
    line that crossed the hole's corner gave points of both edges to each edge's fit, 0.3 to
    0.4 mm off, and the fitted offset's error was 0.10 mm where the fit claimed 0.054 mm.
    The plan now counts an edge's points only its trim (three deviations of its ends'
    displacement along it) from its ends, and the measurement expects no others."""
    from apo_kb.primitives.straight_edge import edge_trim
    from apo_kb.sensor_geometry.features import object_errors

    _, s = _study_operation(1, 55)
    u = s.instance.entry.uncertainty
    rotation = s.instance.need.observe_rotation
    for f in (f for f in s.features if f.kind == "straight_edge"):
        errors = object_errors(f.slot == s.instance.manipulated, u, rotation, s.lever_mm)
        trim = edge_trim(f, errors)
        assert trim > 0
        along = abs((s.chosen.passing[f.id].points - f.centre) @ f.direction)
        assert (along <= f.size / 2 - trim + 1e-9).all()


def test_a_face_too_small_for_its_margin_gives_no_points() -> None:
    """Found by the study (seed 1, operation 11: a pin 0.77 mm wide seen with a lateral
    error of 0.2 mm): points of the surfaces beside the pin's face fell in it, and its
    plane fit came out 0.15 mm low on average.  A small face's points are now taken only
    as far from its boundary as its object's errors and the sensor's may move them; this
    face has no room left (nor, from most poses, the 2.3 mm housing face beside the
    groove, whose object is off by 0.2 mm), so no pose can measure it.  Where the pin's face
    is the reason, the plan says that it is too narrow for its margin; for the housing's
    face, that its small patch (0.488 mm) lies beyond the scan's last line (before
    2026-12-25 both said "no laser line of the scan crosses it")."""
    from apo_kb.primitives import samples
    from apo_kb.sensor_geometry.features import face_patch, patch_margin

    kb, operation = bench.build(bench.spec(1, 11))
    strategy = plan(kb, operation)
    assert strategy.chosen is None
    rejected = [c for c in strategy.candidates if not c.rejected.startswith("sensor body")]
    narrow = (
        "feature f2: 0 of its points pass (needs 3); the face (0.769 mm) is no wider than "
        "twice the margin its points keep from its boundary"
    )
    missed = (
        "feature f1: 0 of its points pass (needs 3); its patch (the 0.488 mm square about its "
        "centre that the fit takes) lies beyond the scan's last line"
    )
    assert rejected and all(c.rejected.startswith((narrow, missed)) for c in rejected)
    assert any(c.rejected.startswith(narrow) for c in rejected)
    pin = next(f for f in strategy.features if f.id == "f2")
    margin = patch_margin(0.0, kb.sensors["lrf"].value.noise)  # the sensor's error alone
    assert face_patch(pin.size, 10.0, margin) <= 0
    assert not len(samples(pin, rejected[0].pose, 10.0, 0.0, margin).points)


PIN_IN_BUSHING = """\
schema_version: 1
kind: scene
entries:
  - id: bushing_cell
    objects:
      - {id: bushing, role: part,
         shape: {type: annulus, inner_radius_mm: 4.03, outer_radius_mm: 15, height_mm: 20},
         pose: {position_mm: [0, 0, -10]}}
      - {id: pin, role: part, shape: {type: cylinder, radius_mm: 4, height_mm: 30},
         pose: {position_mm: [0, 0, 20]}}
      - {id: gripper, role: robot, shape: {type: box, size_mm: [12, 20, 30]},
         pose: {position_mm: [0, 0, 49]}}
---
schema_version: 1
kind: task-instance
entries:
  - id: pin_in_bushing
    task_model: insert_round_peg
    scene: bushing_cell
    sensor: lrf
    bindings: [{slot: peg, object: pin}, {slot: hole, object: bushing}]
    dimensions: {radius_mm: 4, hole_radius_mm: 4.03, gripper_width_mm: 12}
    clearance_mm: 0.03
    uncertainty: {object_position_sigma_mm: 0.1, robot_position_sigma_mm: 0.03}
"""
"""Written by ``apo-kb task derive`` from an assembled cell (issue 13), with no tuning:
an 8 mm pin 5 mm above a bushing whose bore is 0.06 mm wider."""


@pytest.mark.parametrize("limit_deg", [60.0, 85.0])
def test_a_rim_beside_a_pegs_silhouette_is_misread_where_its_wall_is_met(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, limit_deg: float
) -> None:
    """Cause 18 (docs/calibration.md): seen from the chosen pose, the pin's silhouette
    grazes the bushing's far rim.  A ray a whole step beyond the rim meets the pin 5 mm
    above it, but the rays a fraction of a step beyond meet the bore's wall just below the
    rim, within the plate's tolerance, and the simulated rim points there lay 0.04 to
    0.07 mm inside the rim on average.  The prediction took the misread chance from the
    whole step's ray (0.03 where the fractions give 0.375), predicted 0.222 and observed
    0.140 (0.109-0.177, 400 trials).  It now probes the step at several fractions.  (The
    prediction may then leave those points out, as a shadow may cover them: the probes'
    figures are taken before it does.)  The grazing samples lie 53° round the rim from the
    view, where the ray beyond meets the wall at 65° from its normal: a laser that gives
    points that steep (85°) misreads them, the bundled laser (60°) gives no point there
    (cause 31); the simulation agrees with the prediction both ways."""
    import apo_kb.planning.strategy as strategy_module
    from apo_kb.api import load_catalog, simulate

    probed: dict[int, tuple[FloatArray, FloatArray]] = {}
    predict = strategy_module.predict

    def recording(c: Candidate, ctx: Any) -> Any:
        rim_id = next(f.id for f in ctx.features if f.kind == "circular_edge")
        probed[id(c)] = (c.passing[rim_id].points.copy(), c.misread[rim_id][:, 0].copy())
        return predict(c, ctx)

    monkeypatch.setattr(strategy_module, "predict", recording)
    scene, instance = PIN_IN_BUSHING.split("---\n")
    (tmp_path / "scene.yaml").write_text(scene)
    (tmp_path / "instance.yaml").write_text(instance)
    kb = load_catalog(tmp_path)
    assert kb.validate() == []
    kb = with_laser_limit(kb, limit_deg)
    strategy = plan(kb, "pin_in_bushing")
    chosen = strategy.chosen
    assert chosen is not None
    rim = next(f for f in strategy.features if f.kind == "circular_edge")
    view = chosen.pose.view[:2] / np.linalg.norm(chosen.pose.view[:2])
    points, chance = probed[id(chosen)]
    points = points[:, :2] - rim.centre[:2]
    seen_at = np.degrees(np.arccos(points @ view / np.linalg.norm(points, axis=1)))
    grazing = (seen_at > 30) & (seen_at < 65)  # the far rim beside the silhouette
    # the wall's normal there is the rim's radial direction, the ray's is the view's
    unit = chosen.pose.view / np.linalg.norm(chosen.pose.view)
    met = np.degrees(np.arccos(np.abs(points @ unit[:2] / np.linalg.norm(points, axis=1))))
    assert grazing.any()
    if limit_deg > met[grazing].max():
        assert (chance[grazing] > 0.25).all()
    else:
        assert (chance[grazing & (met > limit_deg)] == 0.0).all()
    outcome = simulate(kb, strategy, trials=200, seed=0).outcomes[0]
    low, high = outcome.single_shot_ci95
    assert low <= chosen.probability <= high, (chosen.probability, low, high)


def test_a_face_running_less_than_a_ray_step_beside_its_edge_may_give_no_point() -> None:
    """Cause 19 (docs/calibration.md): seen from 150°, the top of the fixed gear's tooth
    runs along the laser line for less than a ray step beside one flank sample before
    the tip, so the nearest ray on the face's side may fall beyond the face and the line
    shows no edge there.  The plan probes the step and gives that line a chance below one
    (0.875; 0.913 since cause 28 probes the crossings the gear's turn moves along the
    flank, where the run is longer as often as shorter); the middle sample's face runs on
    wherever the turn moves its crossing (the first sample's falls to 0.972 with cause 28)."""
    from apo_kb.api import load_catalog

    strategy = plan(load_catalog(), "gear_mating_m1")
    at_150 = next(c for c in strategy.candidates if c.feasible and c.pose.theta_deg == 150.0)
    detected = at_150.detected["e1p"]
    assert int(np.argmin(detected)) == len(detected) - 1 and detected.min() < 0.95
    assert detected[len(detected) // 2] == pytest.approx(1.0)
    chosen = strategy.chosen
    assert chosen is not None
    assert chosen.detected["e1p"] == pytest.approx(1.0)


def test_a_fixed_gear_displaced_sideways_is_estimated_with_its_displacement() -> None:
    """Cause 20 (docs/calibration.md): seed 1's operation 58, a 21 mm gear whose fixed gear
    is placed to 0.153 mm, seen by the depth camera.  Only the rotation decides the mesh,
    but the sideways displacement moves the tooth's flank as much; estimated and
    predicted in the rotation alone it was taken for a turn (predicted 0.919, 0.60
    observed in 100 trials).  Both now solve for every displacement."""
    from apo_kb.sensing.outcome import wilson_interval
    from apo_kb.sensing.simulate import simulate

    kb, operation = bench.build(bench.spec(1, 58), "depth_camera")
    strategy = plan(kb, operation)
    assert strategy.chosen is not None and strategy.chosen.probability is not None
    outcome = simulate(kb, strategy, trials=100, seed=1, candidates=1).outcomes[0]
    low, high = wilson_interval(outcome.single_shot, outcome.trials)
    assert low <= strategy.chosen.probability <= high
    assert strategy.chosen.probability < 0.8


def test_a_fit_through_few_points_claims_about_the_sensors_noise() -> None:
    """Cause 21: a line through three points whose residuals happen to vanish claimed its
    angle to round-off, and the estimate trusted it over everything else.  Its claim is
    now pooled with the sensor's noise; the prediction pools its drawn claims alike."""
    from apo_kb.planning.evaluation import fitted
    from apo_kb.primitives.fits import NOISE_PRIOR_DOF, fit_line

    points = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]])
    assert fit_line(points).sigma_offset == 0.0
    floor = 0.01
    line = fit_line(points, floor)
    pooled = NOISE_PRIOR_DOF * floor / (1 + NOISE_PRIOR_DOF)
    assert line.sigma_offset == pytest.approx(np.sqrt(pooled / 3))
    many = np.column_stack([np.linspace(0, 10, 200), 0.1 * np.sin(np.arange(200))])
    alone, with_floor = fit_line(many), fit_line(many, floor)
    assert with_floor.sigma_offset == pytest.approx(alone.sigma_offset, rel=0.02)
    rows = np.ones((3, 1))
    f = fitted(rows, np.zeros(3), np.zeros(3), np.ones(3), None, 1, floor)
    drawn = f.claims(np.array([0.0, 1.0]))  # the residuals vanish: the floor alone
    assert drawn[0, 0, 0] == pytest.approx(NOISE_PRIOR_DOF * floor / (2 + NOISE_PRIOR_DOF) / 3)
    assert drawn[1, 0, 0] == pytest.approx(drawn[0, 0, 0])


def test_a_round_part_is_meshed_round_enough_for_its_fit() -> None:
    """Cause 22: with 48 sides a 24 mm peg's chords lay up to 0.051 mm inside its circle,
    and its face's fit, from points near its silhouette (seed 1, operation 108), took that
    for a displacement of its centre (0.13 mm on average over where the rays fall); the
    loop, scanning again, did worse than one look (0.46 against 0.58).  Round shapes are
    now meshed to ``TOL.chord_mm``: noise-free scans of the nominal scene, the rays
    shifted along the slit by eighths of their spacing, fit the peg where it is.  (Since
    cause 31 the bundled laser, which gives no point steeper than 60°, leaves this peg's
    side no point within its working area from any pose of the template; the laser here
    gives points up to 85°.)"""

    from apo_kb.primitives import kind_of
    from apo_kb.primitives.base import Seen
    from apo_kb.primitives.fits import FittingError, point_sigma
    from apo_kb.sensing.lrf import SimulatedLRF
    from apo_kb.sensing.trial import rigid_bodies
    from apo_kb.sensor_geometry.features import search_window
    from apo_kb.sensor_geometry.scene import round_sections
    from apo_kb.tolerance import TOL

    radius = 24.069
    assert radius * (1 - np.cos(np.pi / round_sections(radius))) <= TOL.chord_mm
    kb, s = _study_operation(1, 108, 85.0)
    assert s.chosen is not None
    face = next(f for f in s.features if f.kind == "cylindrical_face")
    assert face.size == pytest.approx(radius)
    lrf = SimulatedLRF(kb.sensors["lrf"].value, rigid_bodies(s), s.geometry.engine)
    floor = point_sigma(lrf.sensor.noise, 0.0) ** 2
    errors = []
    for phase in np.arange(-4, 4) / 8:
        p = s.chosen.pose.phased(phase)
        points = np.concatenate([line.points[line.valid] for line in lrf.scan(p)])
        seen = Seen(np.zeros((0, 3)), points, search_window(1.0), 0.0, 1.0, 1.0, floor)
        try:
            errors.append(kind_of(face).measure(face, seen, np.eye(3)[:2], False)[1])
        except FittingError:  # the rays fall beyond the points the pose sees at its margins
            continue
    # 48 sides: 0.126 mm along the view on average, 0.021 to 0.206 by the phase
    assert len(errors) >= 3
    assert np.abs(np.mean(errors, axis=0)).max() < 0.01


def test_a_line_that_never_leaves_its_face_loses_the_edge_point() -> None:
    """Cause 24: seed 1's operation 136, an 8.86 mm gear seen with a noisy laser (its face
    tolerance 0.44 mm).  At 165° the tooth space beyond one flank sample is shallower than
    that tolerance and the next tooth's top lies at the face's level, so the line shows
    no edge there in many trials and the flank's fit, with three samples, fails.  The
    prediction took the run as a move of two steps and the point as found (0.990 of the
    fits getting their points); it now loses the point where the rays never leave the
    tolerance."""
    from apo_kb.sensing.simulate import simulate

    kb, s = _study_operation(1, 136)
    c = next(c for c in s.candidates if c.feasible and c.pose.theta_deg == 165.0)
    assert min(float(c.detected[f].min()) for f in c.detected) < 0.9  # 1.0 before
    assert c.probability is not None and c.probability < 0.9  # 0.988 before
    index = [x for x in s.candidates if x.feasible].index(c)
    outcome = simulate(kb, s, trials=100, seed=1, candidates=index + 1).outcomes[index]
    lost = sum(n for why, n in outcome.failures.items() if "fit failed" in why)
    assert lost >= 8  # 38 of 200 in the study's trials


def test_each_planned_edge_crossing_expects_one_event() -> None:
    """Cause 25: seed 2's operation 76, a 13.9 mm gear at 155°.  The laser line that
    crosses the moving gear's flank near the tooth's tip leaves its face at the flank and
    meets it again one ray later; both events lay near the flank and beside the plan's
    sample, so the measurement fitted four points where the plan counts three, and the
    fourth, 0.2 to 0.5 mm across, turned the flank's line by 0.24 rad (median, 170 trials;
    −0.05 rad now).  A sample claims one event: the nearest on its line."""
    _, s, _, _, c, expected = _scanned(2, 76, 155.0)
    for f in s.features:
        lines = [line for line, _, _ in expected.own[f.id]]
        assert len(lines) == len(c.passing[f.id].points) == len(set(lines)), (f.id, lines)


def test_a_shadow_is_looked_for_where_the_line_crosses_the_moved_edge() -> None:
    """Cause 26: when an edge moves across itself by ``u``, a laser line at an angle
    ``α`` to it crosses it ``u / sin α`` further along the line, not ``u`` straight
    across; the shadow check looked straight across, beside the line (a gear's flank seen
    at 60°: the point the line meets was not the one checked)."""
    from types import SimpleNamespace

    from apo_kb.planning.candidates import _crossing_shift
    from apo_kb.sensor_geometry.samples import with_normal

    alpha = np.radians(60.0)
    slit = np.array([np.cos(alpha), np.sin(alpha), 0.0])  # the line on the face z = 0
    pose = SimpleNamespace(
        ray_spacing_mm=0.3, standoff_mm=100.0, view=np.array([0.0, 0, -1]), slit=slit
    )
    origin = np.array([[0.0, 0.0, 100.0]])
    # an edge along x at y = 0, its sample at the origin, measured across (y)
    s = with_normal(
        np.zeros((1, 3)), np.array([0.0, 1.0, 0.0]), np.array([0]), origin, np.array([0, 0, 1.0])
    )
    way = _crossing_shift(s, np.array([0]), pose, np.zeros(1))[0][0]  # type: ignore[arg-type]
    assert way @ np.array([0.0, 1.0, 0.0]) == pytest.approx(1.0)  # the edge, moved by 1
    assert np.cross(way, slit) == pytest.approx(np.zeros(3), abs=1e-12)  # along the line
    assert np.linalg.norm(way) == pytest.approx(1.0 / np.sin(alpha))
    # a line along the edge has no crossing to follow: straight across
    s_along = with_normal(
        np.zeros((1, 3)), np.array([0.0, 1.0, 0.0]), np.array([0]), origin, np.array([0, 0, 1.0])
    )
    along = SimpleNamespace(**{**vars(pose), "slit": np.array([1.0, 0.0, 0.0])})
    crossing, bend = _crossing_shift(s_along, np.array([0]), along, np.ones(1))  # type: ignore[arg-type]
    assert crossing[0] == pytest.approx([0.0, 1.0, 0.0]) and bend[0] == 0.0


def test_a_loop_whose_scans_all_misread_alike_does_not_scan_again(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Seed 3's operation 174, a 15.7 mm peg with 0.058 mm clearance, at 0°: the hole's
    far rim is misread in every scan (its fit errs −0.157 mm along the view, the plan
    predicts −0.162).  One scan's estimate keeps the prior's pull towards no displacement
    (its mean error −0.040); every further scan weighs the misread more (−0.068, −0.084).
    Deciding by the forecast spread alone, the loop scanned again and did worse than one
    look (0.320 against 0.490 at 200 trials: 51 trials lost, 17 won).  The decision weighs
    the mean error the prediction expects the scans to leave.  (The laser here gives points up
    to 85°, and the poses aim at the features' centre, as they did when this was found:
    aimed there, the bundled 60° laser leaves this peg's side no point within its working
    area since cause 31, and the planner now aims both nearer, where the far rim is not
    measured.)"""
    from apo_kb.planning import candidates as module
    from apo_kb.planning.evaluation import feature_errors
    from apo_kb.planning.strategy import context
    from apo_kb.sensing.outcome import CandidateOutcome
    from apo_kb.sensing.simulate import simulate

    monkeypatch.setattr(module, "_aim_shift", lambda *args: 0.0)
    kb, s = _study_operation(3, 174, 85.0)
    c = next(c for c in s.candidates if c.feasible)
    assert c.pose.theta_deg == 0.0
    fits = feature_errors(c, context(s, kb.sensors[s.instance.sensor].value))
    assert min(float(mean.min()) for mean, _ in fits.values()) < -0.1  # the far rim's misread
    outcome: CandidateOutcome = simulate(kb, s, trials=100, seed=3, candidates=1).outcomes[0]
    assert outcome.loop_worse_p >= 0.05, (outcome.loop_lost, outcome.loop_won)


def test_a_flank_crossing_moved_towards_the_root_is_probed_there() -> None:
    """Cause 28: seed 1's operation 118, a 13 mm gear at 160°.  The laser line that
    crosses the fixed gear's flank next to its root meets the tooth's top for 1.1 ray
    steps before the line reaches the root; when the fixed gear turns, the crossing moves
    along the flank towards the root (by ``u cot α`` for a move ``u`` across the flank
    seen at ``α``) and the run shortens, so the nearest ray may miss it and the line shows
    no edge there.  Probed only at the nominal crossing, the sample was taken as always
    found (1.0); 1,500 scans found it in 85.3 % of trials (0.835–0.870), those lost being
    those where the gear turned towards the root; now 0.832.  The probes now start where
    the displacement moves the crossing along the edge too."""
    from apo_kb.sensing.outcome import wilson_interval

    _, s, sim, tolerances, c, expected = _scanned(1, 118, 160.0)
    rim = c.passing["e1p"]
    j = int(np.argmin(rim.points[:, 0]))  # the sample nearest the root
    scans = 1000
    found = _scans_finding(s, sim, tolerances, c, expected, "e1p", j, scans)
    low, high = wilson_interval(found, scans)
    assert high < 0.95  # the scans do lose it
    # five nodes of the turn for a run clipped at one step: 0.832 against 0.853 (2026-12-18)
    assert abs(float(c.detected["e1p"][j]) - found / scans) <= 0.03, (c.detected["e1p"][j], low)


def test_a_crossing_moved_along_a_slot_leaves_the_screwdriver_where_it_is() -> None:
    """Cause 46, found on the probe outside the study's design (``benchmarks/probe``: the
    bundled screwdriver with the bolt turned by 2°, at −5°).  The bolt's displacement
    moves each laser line's crossing along the slot's wall, and the plan probes the face
    beside the wall from the moved crossings too (cause 28).  It probed them in the
    nominal scene, so the screwdriver above the slot moved with the crossing: the line
    2.9 mm from the slot's centre, next to the screwdriver's side at 3 mm, then ran into
    it, and the plan lost that line's point in 0.23 of scans.  The line stays where it is,
    and so does the screwdriver: the scans find the point every time."""
    from apo_kb.api import load_catalog
    from apo_kb.sensing.association import expected_events, face_tolerances
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import rigid_bodies

    probe = ROOT / "benchmarks" / "probe"
    kb = load_catalog(probe / "cells.yaml", probe / "operations.yaml")
    s = plan(kb, "nu_screw_rot2")
    assert s.geometry is not None
    c = next(c for c in s.candidates if c.feasible and c.pose.theta_deg == -5.0)
    sensor = kb.sensors[s.instance.sensor].value
    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    tolerances = face_tolerances(s, middle_noise(s, sensor))
    expected = expected_events(sim, c, s.features, tolerances)
    for wall in ("e1p", "e2p"):
        samples = c.passing[wall]
        j = int(np.argmax(samples.points[:, 0]))  # the line nearest the screwdriver's side
        assert 2.5 < samples.points[j, 0] < 3.0
        scans = 200
        found = _scans_finding(s, sim, tolerances, c, expected, wall, j, scans)
        assert found / scans >= 0.98
        assert abs(float(c.detected[wall][j]) - found / scans) <= 0.03


def test_a_shadow_covers_an_edge_where_the_scans_find_it_start_to_lag() -> None:
    """Cause 47, found on the probe (``benchmarks/probe``: the bundled gears with the fixed
    gear's rotation error at 2.5°, pose 175°).  Turned towards the upper gear's tooth,
    the fixed gear's flank goes under that tooth's shadow, and from there the scan shows
    the shadow's boundary, which stays, for the flank.  The plan placed the boundary
    midway in the first quarter deviation found covered, 0.109 mm from the flank, where
    the deviation is 0.87 mm and the clearance 0.05 mm; the scans' points start to lag
    at about 0.065.  With the fixed gear turned so that the flank has moved 0.08 mm past
    the plan's boundary, the points lag by what the plan says: 0.074 and 0.072 mm in
    1,000 scans against 0.083 and 0.080 planned (the old plan: 0.035 and 0.038)."""
    from apo_kb.api import load_catalog
    from apo_kb.sensing.association import feature_events
    from apo_kb.sensing.trial import Trial

    probe = ROOT / "benchmarks" / "probe"
    kb = load_catalog(probe / "cells.yaml", probe / "operations.yaml")
    s = plan(kb, "gm_r25")
    assert s.geometry is not None
    c = next(c for c in s.candidates if c.feasible and c.pose.theta_deg == 175.0)
    covered, samples = c.covered["e1p"], c.passing["e1p"]
    lagging = np.flatnonzero(np.isfinite(covered[:, 1]))
    assert len(lagging) == 2
    _, sim, tolerances, expected = _simulated(kb, s, c)
    # the fixed gear turns about the vertical through the origin; its flank, along x at
    # y = 0, moves towards the upper gear's tooth (+y) by x tan(turn)
    x = samples.points[lagging, 0]
    turn = math.atan((float(covered[lagging, 1].max()) + 0.08) / float(x.mean()))
    moved = x * math.tan(turn)

    def offsets(angle: float, scans: int = 400) -> NDArray[np.float64]:
        """Each lagging line's mean event across the flank, less where the flank is."""
        total = np.zeros(len(lagging))
        for k in range(scans):
            t = Trial(s, sim, np.random.default_rng([47, k]), tolerances)
            t.t_env[:], t.t_manip[:], t.r_env, t.r_manip = 0.0, 0.0, angle, 0.0
            events = feature_events(t.scan(c), s.features, tolerances)["e1p"]
            for n, j in enumerate(lagging):
                line, side, point = next(e for e in expected.own["e1p"] if e[0] == samples.line[j])
                near = events.points[(events.line == line) & (events.side == side)]
                q = near[int(np.argmin(np.linalg.norm(near - point, axis=1)))]
                total[n] += q[1] - q[0] * math.tan(angle)
        return total / scans

    lag = offsets(0.0) - offsets(turn)
    planned = np.maximum(moved - covered[lagging, 1], 0.0)
    assert planned.min() > 0.06
    assert np.abs(lag - planned).max() <= 0.02


def test_a_turned_edges_fit_finds_it_as_far_out_as_the_turns_second_order_says() -> None:
    """Cause 48, found on the probe (``benchmarks/probe``: the bundled rectangular hole
    with its rotation error at 2.5°).  A line fitted through a turned edge's points, read
    at their centroid with its rows there, finds the edge ``(m · p) / 2`` per squared
    radian farther along its measured direction than the rows' linear term says: 10.1
    mm from the axis, −0.0246 mm at 4°.  With only the hole turned (by ±4°, 200 scans
    each, less the same scans unturned) the fits of both its edges exceed their rows by
    that, and the plan's ``turn_curvature`` says so (before cause 48 the plan had no
    such term)."""
    from apo_kb.api import load_catalog
    from apo_kb.primitives import kind_of
    from apo_kb.primitives.base import Seen
    from apo_kb.primitives.level_rule import edge_outlier_mm
    from apo_kb.sensing.association import (
        feature_events,
        match_events,
    )
    from apo_kb.sensing.bodies import scan_rays
    from apo_kb.sensing.trial import Trial

    probe = ROOT / "benchmarks" / "probe"
    kb = load_catalog(probe / "cells.yaml", probe / "operations.yaml")
    s = plan(kb, "rh_r25")
    assert s.geometry is not None
    c = next(c for c in s.candidates if c.feasible and c.pose.theta_deg == 50.0)
    sensor, sim, tolerances, expected = _simulated(kb, s, c)
    edges = [f for f in s.features if f.id in ("e1", "e2")]

    def excess_at(degrees: float, scans: int = 200) -> dict[str, float]:
        """Each edge's fitted offset less what its rows give for the turn, on average."""
        turn = math.radians(degrees)
        excess = {f.id: 0.0 for f in edges}
        for k in range(scans):
            t = Trial(s, sim, np.random.default_rng([48, k]), tolerances)
            t.t_env[:], t.t_manip[:], t.r_env, t.r_manip = 0.0, 0.0, turn, 0.0
            lines = t.scan(c)
            events = feature_events(lines, s.features, tolerances)
            matched = match_events(events, expected, t.window)
            sensed = sensor.noise_at(c.pose.standoff_mm)
            points = np.concatenate([line.points[line.valid] for line in lines]).reshape(-1, 3)
            origins, directions = scan_rays(lines)
            truth = np.zeros(len(t.state) + 1)
            truth[-1] = turn
            for f in edges:
                kind = kind_of(f)
                seen = Seen(
                    matched[f.id],
                    points,
                    t.window,
                    t.margins[f.id],
                    t.outlier_mm,
                    edge_outlier_mm(sensed, c.pose.ray_spacing_mm),
                    kind.floor(sensed, c.pose.ray_spacing_mm),
                    origins,
                    directions,
                    t.turns[f.id],
                )
                rows, values, _ = kind.measure(f, seen, t.state, t.rotation)
                excess[f.id] += float(values[0] - rows[0] @ truth) / scans
        return excess

    level = excess_at(0.0)  # the same scans' misreads and grid, not turned
    for degrees in (4.0, -4.0):
        excess = excess_at(degrees)
        for f in edges:
            curvature = kind_of(f).turn_curvature(f, c.passing[f.id])
            assert curvature is not None
            planned = float(curvature.mean()) * math.radians(degrees) ** 2
            assert planned == pytest.approx(-0.0246, abs=0.002)
            found = excess[f.id] - level[f.id]
            assert found == pytest.approx(planned, abs=0.006), (f.id, degrees, found)


def test_a_flank_whose_points_lag_past_the_fits_limit_is_lost_as_often_as_the_plan_says() -> None:
    """Cause 49, found on the study's gears (seed 1, operation 52 at 175°: 12 of 400
    first fits failed where the plan counted none).  The fixed gear's flank has the three
    crossings its fit needs; two lie 0.06 mm from the other gear's shadow on the probe's
    gears at 175° (``benchmarks/probe``, ``gm_r25``).  Turned so that they lag beyond the
    line fit's outlier limit, those two make the repeated-median line and the third is
    left out, and the flank is not found.  With only the fixed gear turned (100 scans at
    each turn) the scans find the flank about as often as the plan's
    :class:`~apo_kb.planning.lagging.LaggingFit` says: at 0.15 mm short of the limit,
    and 0.1, 0.2 and 0.4 mm past it, in 0.99, 0.89, 0.63 and 0.05 of the scans, against
    1.00, 0.72, 0.44 and 0.06 planned (the lags and the left-out point's mean distance
    agree; its spread in the scans is smaller, see cause 49 in docs/calibration.md).
    Before cause 49 the plan kept every lagging point, so it found the flank always."""
    from apo_kb.api import load_catalog
    from apo_kb.planning import evaluation
    from apo_kb.planning.strategy import context
    from apo_kb.primitives.fits import FittingError
    from apo_kb.sensing.trial import Trial

    probe = ROOT / "benchmarks" / "probe"
    kb = load_catalog(probe / "cells.yaml", probe / "operations.yaml")
    s = plan(kb, "gm_r25")
    assert s.geometry is not None
    c = next(c for c in s.candidates if c.feasible and c.pose.theta_deg == 175.0)
    f = next(f for f in s.features if f.id == "e1p")
    sensor, sim, tolerances, expected = _simulated(kb, s, c)
    ctx = context(s, sensor)
    fit = evaluation._lagging(f, c, ctx, evaluation.edge_grid(f, c, ctx))
    covered, x = c.covered["e1p"], c.passing["e1p"].points[:, 0]
    lagging = np.isfinite(covered[:, 1])
    assert len(x) == f.min_points == 3 and int(lagging.sum()) == 2
    for past in (-0.15, 0.1, 0.2, 0.4):  # the lag beyond the fit's limit (mm)
        # the fixed gear turns about the vertical through the origin; its flank, along x
        # at y = 0, moves towards the upper gear's tooth (+y) by x tan(turn)
        target = float(covered[lagging, 1].max()) + fit.limit_mm + past
        turn = math.atan(target / float(x[lagging].mean()))
        lags = np.where(lagging, np.maximum(x * math.tan(turn) - covered[:, 1], 0.0), 0.0)
        outcome = fit.outcomes(lags[None])
        assert outcome is not None
        failed = 0
        for k in range(100):
            t = Trial(s, sim, np.random.default_rng([49, k]), tolerances)
            t.t_env[:], t.t_manip[:], t.r_env, t.r_manip = 0.0, 0.0, turn, 0.0
            try:
                t.observe(c, expected)
            except FittingError:
                failed += 1
        assert float(outcome[0][0]) == pytest.approx(1 - failed / 100, abs=0.2), past


def test_a_turned_edges_crossing_is_where_the_laser_line_meets_the_turned_edge() -> None:
    """Cause 50, found on the study's screwdriver (seed 4, operation 183 at −30°): the
    slot wall's seventh crossing, 7.9 mm from the bolt's axis, moves with the bolt's turn
    (deviation 5°) more than with its translation.  A laser line meets an edge turned by
    ``r`` where the turned edge has moved by ``u``, which is not where it meets the edge
    moved by ``u`` unturned: at ``u`` = 1.1 mm the two are 0.096 mm apart along the line
    (0.13 the other way).  `_crossing_shift`'s bend puts the shadow probe at the turned
    edge's crossing to within 0.02 mm (before cause 50 the probe went to the unturned
    edge's)."""
    from apo_kb.planning.candidates import _crossing_shift
    from apo_kb.sensor_geometry.pose import ray_step

    _, s = _study_operation(4, 183)
    c = next(c for c in s.candidates if c.feasible and c.pose.theta_deg == -30.0)
    samples = c.passing["e2p"]
    j = int(np.argmax(samples.points[:, 0]))
    p, m = samples.points[j], samples.measures[j]
    lever = float(m[1] * p[0] - m[0] * p[1])  # m · (z × p)
    assert lever > 7.5
    keep = np.array([j])
    crossing, bend = _crossing_shift(samples, keep, c.pose, np.array([1.0 / lever]))
    unbent, none = _crossing_shift(samples, keep, c.pose, np.array([0.0]))
    assert none[0] == 0.0
    w = ray_step(samples.points[keep], samples.origins[keep], samples.normals[keep], c.pose)[0]
    for u in (-1.5, -1.1, -0.7, 0.7, 1.1):
        r = u / lever  # the bolt turned alone
        cos, sin = math.cos(r), math.sin(r)
        turned = np.array([[cos, -sin, 0.0], [sin, cos, 0.0], [0.0, 0.0, 1.0]])
        normal = turned @ m
        exact = p + (normal @ (turned @ p - p)) / (normal @ w) * w  # the line meets the edge
        bent = p + u * crossing[0] / (1 + bend[0] * u)
        assert np.linalg.norm(bent - exact) <= 0.025, u
        if abs(u) >= 1.1:
            assert np.linalg.norm(p + u * unbent[0] - exact) >= 0.09, u


def test_a_rims_way_with_a_line_lost_errs_by_the_displacement_that_loses_it() -> None:
    """Cause 51, found on the study's peg (seed 4, operation 66 at 0°: a 4.9 mm peg, the
    hole off by 0.243 mm, predicted 0.7786, 282 of 400 trials).  The laser line at
    x = −4.95 mm, 0.08 mm inside the rim's tangent, meets the rim only while the hole has
    moved less than that in +x; without its two points the rim's fit claims twice as
    much, and the prior keeps more of a move that is then always large.  After the move
    the trials err in x by +0.0195 mm on average (400 trials; standard error 0.004); the
    plan, which conditions each way on the displacement that makes it
    (``evaluation._conditioned``), by +0.0178.  Before cause 51 it had no mean there."""
    from apo_kb.planning import evaluation
    from apo_kb.planning.strategy import context
    from apo_kb.primitives.fits import FittingError
    from apo_kb.sensing.trial import Trial
    from apo_kb.sensing.trials import _attempt

    kb, s = _study_operation(4, 66)
    c = next(c for c in s.candidates if c.feasible and c.pose.theta_deg == 0.0)
    index = [k for k in s.candidates if k.feasible].index(c)
    sensor, sim, tolerances, expected = _simulated(kb, s, c)
    ctx = context(s, sensor)
    predicted = evaluation.predict(c, ctx)
    assert predicted.bias is not None
    errors, between = evaluation.fit_errors(c, ctx)
    after = []
    for k in range(400):
        t = Trial(s, sim, np.random.default_rng([4, index, k]), tolerances, True, errors, between)
        seen = _attempt(t, c, expected)
        if isinstance(seen, FittingError):
            continue
        t.move(seen.estimate)
        after.append(t.true_error()[0])
    found = float(np.mean(after))
    assert found > 0.012  # the trials' mean, three standard errors from none
    assert -float(predicted.bias[0]) == pytest.approx(found, abs=0.008)


def test_a_hole_edges_misread_follows_the_block_whose_shadow_decides_it() -> None:
    """Cause 52, found on the depth camera's study (seed 1, operation 32 at 10°, 40°: a
    6.6 mm block slid along a wall into its hole, predicted 0.881, 158 of 200 trials).
    Near the hole's corner the pixels across its edge mix the rim's depth with the
    hole's side wall's, a point within the face's tolerance that the measurement takes
    for the rim's, but only where the projector lights the wall, which the block above
    shadows: how far the two rows nearest the corner misread follows where the block
    is relative to the hole.  Regressed on that relative displacement over 300
    noise-free scans, those rows' errors move by -0.41 and -0.95 mm per mm (standard
    errors 0.052 and 0.050); the plan now says -0.58 and -0.81 (:attr:`Candidate.misread`'s
    last column), 3.3 and 2.8 of those standard errors off, within the 0.25 asked here
    but not within the scans' own scatter.  Before cause 52 it took the block where it
    lies nominally, and nothing followed."""
    from apo_kb.sensing.association import feature_events, match_events
    from apo_kb.sensing.trial import Trial

    kb, operation = bench.build(bench.spec(1, 32), "depth_camera")
    s = plan(kb, operation)
    feasible = [c for c in s.candidates if c.feasible]
    c = next(c for c in feasible if (c.pose.theta_deg, c.pose.elevation_deg) == (10.0, 40.0))
    _, sim, tolerances, expected = _simulated(kb, s, c)
    edge = next(f for f in s.features if f.id == "e1")
    planned, follows = c.passing["e1"].points, c.misread["e1"][:, -1]
    found: dict[int, list[tuple[float, float]]] = {}
    for k in range(300):
        t = Trial(s, sim, np.random.default_rng([1, 0, k]), tolerances)
        lines = t.sensor.scan(c.pose.phased(t.phase), None, t._offsets())
        events = feature_events(lines, s.features, tolerances)
        for point in match_events(events, expected, t.window).get("e1", []):
            row = int(np.argmin(np.abs(planned[:, 0] - point[0])))
            error = point[1] - (edge.centre[1] + t.t_env[1])
            found.setdefault(row, []).append((t.t_env[1] - t.t_manip[1], error))
    slopes = {row: float(np.polyfit(*np.array(pairs).T, 1)[0]) for row, pairs in found.items()}
    following = [row for row, slope in slopes.items() if abs(slope) > 0.3]
    assert len(following) == 2  # the two rows nearest the corner
    for row in following:
        assert follows[row] == pytest.approx(slopes[row], abs=0.25)


def _simulated(kb: Any, s: Any, c: Candidate) -> tuple[Any, Any, dict[str, float], Any]:
    """The instance's sensor, its simulation over the trial's bodies, the edges' face
    tolerances and the expected events at ``c``: what a test that scans by hand needs."""
    from apo_kb.sensing.association import expected_events, face_tolerances
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import rigid_bodies

    sensor = kb.sensors[s.instance.sensor].value
    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    tolerances = face_tolerances(s, middle_noise(s, sensor))
    return sensor, sim, tolerances, expected_events(sim, c, s.features, tolerances)


def _scans_finding(
    s: Any,
    sim: Any,
    tolerances: dict[str, float],
    c: Candidate,
    expected: Any,
    feature: str,
    sample: int,
    scans: int,
) -> int:
    """In how many of ``scans`` simulated trials' first scans at ``c`` the line of
    ``feature``'s passing ``sample`` shows the edge near where it is expected."""
    from apo_kb.sensing.association import feature_events
    from apo_kb.sensing.trial import Trial

    samples = c.passing[feature]
    line, side, point = next(e for e in expected.own[feature] if e[0] == samples.line[sample])
    found = 0
    for k in range(scans):
        t = Trial(s, sim, np.random.default_rng([1, 7, k]), tolerances)
        events = feature_events(t.scan(c), s.features, tolerances)
        mine = events[feature]
        near = mine.points[(mine.line == line) & (mine.side == side)]
        found += bool(len(near)) and float(np.linalg.norm(near - point, axis=1).min()) <= t.window
    return found


def test_a_hole_edges_points_near_its_corner_err_as_the_trials_say(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Cause 30, found with the depth camera (seed 1, operation 25: a 10.86 mm block into its
    hole, the camera's noise ×2.4, so the face's tolerance is 0.73 mm).  Near the hole's
    corner the pixel beyond the rim meets the hole's side wall 1.3 mm down, and a mixed
    pixel of the rim and that wall counts as the rim's; its point lies along its ray at half
    the wall's depth, 0.5 mm into the hole.  The nominal scan misread two crossings so, and
    the measurement then never looked for them (it fitted 13 of the plan's 15 points); the
    plan took the counted pixel's point as the face's.  Now every crossing is expected and
    the plan's mean errors of the edge's fit are the trials' (60 scans: within three
    standard errors; the line's angle erred by -0.010 rad in the trials, +0.002 planned)."""
    from apo_kb.planning.evaluation import feature_errors
    from apo_kb.planning.strategy import context
    from apo_kb.sensing.association import expected_events, face_tolerances
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import rigid_bodies

    kb, operation = bench.build(bench.spec(1, 25), "depth_camera")
    s = plan(kb, operation)
    assert s.geometry is not None
    c = next(c for c in s.candidates if c.feasible and c.pose.theta_deg == 35.0)
    sensor = kb.sensors[s.instance.sensor].value
    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    tolerances = face_tolerances(s, middle_noise(s, sensor))
    expected = expected_events(sim, c, s.features, tolerances)
    assert len(expected.own["e1"]) == len(c.passing["e1"].points) == 15
    mean, _ = feature_errors(c, context(s, sensor))["e1"]
    observed = _recorded_fit_errors(monkeypatch, s, sensor, c, "e1", 60)
    standard_error = observed.std(axis=0) / np.sqrt(len(observed))
    assert (np.abs(observed.mean(axis=0) - mean) <= 3 * standard_error).all()


def _recorded_fit_errors(
    monkeypatch: pytest.MonkeyPatch, s: Any, sensor: Any, c: Candidate, feature: str, trials: int
) -> FloatArray:
    """The errors of ``feature``'s fit against each trial's truth, in the first scan of
    ``trials`` simulated trials at ``c`` with ``sensor`` (rows)."""
    from apo_kb.primitives import kind_of
    from apo_kb.sensing import trial as trial_module
    from apo_kb.sensing.association import expected_events, face_tolerances
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import Trial, rigid_bodies

    errors: list[FloatArray] = []

    class Recorded:
        """The feature's kind, recording its fit's error against the trial's truth."""

        def __init__(self, kind: Any, trial: Trial) -> None:
            self.kind, self.trial = kind, trial

        def __getattr__(self, name: str) -> Any:
            return getattr(self.kind, name)

        def measure(self, f: Any, seen: Any, q: FloatArray, rotation: bool) -> Any:
            rows, values, noise = self.kind.measure(f, seen, q, rotation)
            if f.id == feature:
                t = self.trial
                moved = (t.t_manip, t.r_manip) if f.slot == t.manip_slot else (t.t_env, t.r_env)
                truth = np.array([*(t.state @ moved[0]), moved[1]])[: rows.shape[1]]
                errors.append(values - rows @ truth)
            return rows, values, noise

    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    tolerances = face_tolerances(s, middle_noise(s, sensor))
    expected = expected_events(sim, c, s.features, tolerances)
    for k in range(trials):
        t = Trial(s, sim, np.random.default_rng([1, 0, k]), tolerances, True)
        monkeypatch.setattr(trial_module, "kind_of", lambda f, t=t: Recorded(kind_of(f), t))
        t.observe(c, expected)
    return np.array(errors)


def _sampled_face_counts(
    s: Any, c: Candidate, face: str, sensor: Any, phases: int = 32, levels: list[Any] | None = None
) -> Any:
    """How many points the fit of the planar face ``face`` takes from the simulated
    sensor's scans at ``c`` (:func:`~apo_kb.primitives.planar_face.patch_points`, as a
    trial's scan gives them): one trial per phase of the rays, its objects' errors and its
    points' drawn as the trials draw them; and what the same selection takes from the
    noise-free scan of the objects where they are expected.  ``levels``, when given,
    gets each noisy scan's chosen points' levels along the face's normal."""
    from apo_kb.primitives.base import Seen
    from apo_kb.primitives.planar_face import patch_points
    from apo_kb.sensing.association import face_tolerances
    from apo_kb.sensing.bodies import scan_rays
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import Trial, rigid_bodies

    f = next(f for f in s.features if f.id == face)
    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    tolerances = face_tolerances(s, middle_noise(s, sensor))
    noisy, quiet = [], []
    for k, phase in enumerate((np.arange(phases) + 0.25) / phases - 0.5):
        t = Trial(s, sim, np.random.default_rng([5, k]), tolerances, True)
        t.phase = float(phase)
        for lines, counts in ((t.scan(c), noisy), (sim.scan(c.pose.phased(phase)), quiet)):
            points = np.concatenate([line.points[line.valid] for line in lines])
            seen = Seen(
                np.zeros((0, 3)), points, t.window, t.margins[face], t.outlier_mm, 0.0, 0.0,
                *scan_rays(lines),
            )  # fmt: skip
            chosen = patch_points(f, seen)
            counts.append(len(chosen))
            if levels is not None and counts is noisy:
                assert f.normal is not None
                levels.append((chosen - f.centre) @ f.normal)
    return np.array(noisy), np.array(quiet)


def _face_count_law(kb: Any, operation: str, pose: tuple[float, float], face: str) -> Any:
    """The plan's law of ``face``'s count at ``pose`` (azimuth, elevation) against
    :func:`_sampled_face_counts`, for as many points as the fit needs and three more: the
    noisy trials' counts are the noise-free scan's, and the share of phases with enough
    is the plan's within two of the 32 phases.  Returns the noisy counts."""
    from dataclasses import replace

    from apo_kb.primitives.planar_face import patch_counts

    s = plan(kb, operation)
    assert s.geometry is not None
    c = next(c for c in s.candidates if (c.pose.theta_deg, c.pose.elevation_deg) == pose)
    f = next(f for f in s.features if f.id == face)
    sensor = kb.sensors[s.instance.sensor].value
    noisy, quiet = _sampled_face_counts(s, c, face, sensor)
    assert (noisy == quiet).all()
    for needed in range(f.min_points, f.min_points + 4):
        model = patch_counts(replace(f, min_points=needed), c.passing[face], c.pose)
        assert model == pytest.approx(float((noisy >= needed).mean()), abs=2 / 32), needed
    return noisy


def test_a_small_faces_count_depends_on_where_the_rays_fall_only() -> None:
    """Cause 36, found by the camera's study (seed 2, operation 23: a 6.47 mm pin, sensor
    noise x2.4): the pin's 2.16 mm face keeps a patch of 0.73 mm, and two rows of 2.36
    pixels cross it; the plan counted 4 to 6 points, the trials gave 2 to 6.  The count is
    decided by where the rays fall (one phase for all rows) and, until cause 37, by each
    point's error along its ray and the face's move along its normal, which moved the
    points chosen where they lay on or off the patch.  Chosen by their rays, the trials'
    counts are the noise-free scan's at the same phase, and the plan's law is theirs: here
    4 or 5 at every phase, so the fit never lacks its 4."""
    kb, operation = bench.build(bench.spec(2, 23), "depth_camera")
    counts = _face_count_law(kb, operation, (165.0, 50.0), "f2")
    assert counts.min() >= 4 and counts.max() > 4  # the phase decides between 4 and 5


def test_a_face_count_takes_the_scans_one_phase_for_all_its_lines() -> None:
    """Seed 3, operation 17 (a 3.75 mm pin): its 1.25 mm face's patch of 0.46 mm lies
    across two or three of a camera's rows of one or two pixels.  The rays of every row
    shift together with the scan's phase, so the rows' counts rise and fall together;
    taken as independent, the chance of 4 points was 0.091 against 0.21 sampled."""
    kb, operation = bench.build(bench.spec(3, 17), "depth_camera")
    _face_count_law(kb, operation, (180.0, 60.0), "f2")


def test_a_face_whose_top_is_hidden_is_fitted_where_it_is(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Cause 37, found with the depth camera (seed 3, operation 7: a 15 mm block, the
    camera's noise x2.9): the gripper hides the top of the block's face f1 from the pose at
    55 degrees, so its patch's only boundary in view is its bottom.  A point's depth error
    moves it along its pixel's ray, down the face as it moves away from the camera: chosen
    where they lay, the points that came onto the patch across that boundary erred towards
    the camera and those that left it away, and the plane came out 0.012 mm in front of the
    face, which the plan does not expect.  Chosen by their rays, its fit errs by nothing on
    average (60 trials: within three standard errors of nought; chosen where they lie, more
    than six from it)."""
    from apo_kb.primitives import planar_face

    kb, operation = bench.build(bench.spec(3, 7), "depth_camera")
    s = plan(kb, operation)
    assert s.geometry is not None
    c = next(c for c in s.candidates if (c.pose.theta_deg, c.pose.elevation_deg) == (55, 50))
    sensor = kb.sensors[s.instance.sensor].value
    errors = _recorded_fit_errors(monkeypatch, s, sensor, c, "f1", 60)[:, 0]
    assert abs(errors.mean()) <= 3 * errors.std() / np.sqrt(len(errors))
    chosen = planar_face.patch_points
    monkeypatch.setattr(  # the points chosen where they lie
        planar_face,
        "patch_points",
        lambda f, seen: chosen(f, replace(seen, origins=None, directions=None)),
    )
    where = _recorded_fit_errors(monkeypatch, s, sensor, c, "f1", 60)[:, 0]
    assert abs(where.mean()) > 6 * where.std() / np.sqrt(len(where))


def test_a_face_partly_hidden_is_counted_ray_by_ray() -> None:
    """Cause 37 (seed 3, operation 37: a 7.7 mm block, the depth camera at 45 degrees, 50
    elevation): the gripper hides most of the block's face f1, and 16 of its patch's 95
    samples pass.  Counted by the sample nearest each pixel's ray, 4 or 5 pixels met the
    patch at every phase (predicted 1.000); the image gave 2 to 5, some of the counted
    rays meeting the gripper, and 0.34 of the scans fitted 3.  Each ray is now cast
    against the scene, and a pixel counts only where its rays meet the face first."""
    from apo_kb.primitives.planar_face import patch_counts

    kb, operation = bench.build(bench.spec(3, 37), "depth_camera")
    counts = _face_count_law(kb, operation, (45.0, 50.0), "f1")
    assert 0.3 < float((counts >= 4).mean()) < 0.9
    s = plan(kb, operation)
    c = next(c for c in s.candidates if (c.pose.theta_deg, c.pose.elevation_deg) == (45, 50))
    f = next(f for f in s.features if f.id == "f1")
    by_samples = replace(c.passing["f1"], ray_counts=None)  # the nearest samples only
    assert patch_counts(f, by_samples, c.pose) > 0.95


def test_a_predicted_probability_is_never_above_one() -> None:
    """Seed 3, operation 42 with the depth camera (a 13.1 mm peg): its chosen pose's
    prediction, a mixture over the ways its lines may meet its features, came out
    1.0000000000000002 by round-off, and the study counted it outside the interval of its
    200 successes in 200 trials ([0.981, 1.000])."""
    kb, operation = bench.build(bench.spec(3, 42), "depth_camera")
    predicted = [c.probability for c in plan(kb, operation).candidates if c.feasible]
    assert all(p is not None and 0.0 <= p <= 1.0 for p in predicted)
    assert max(p or 0.0 for p in predicted) == 1.0


def test_the_bundled_pins_face_count_against_the_laser() -> None:
    """The same law for the slit laser on the bundled pin's face (one line across it, its
    points' lateral error along the line and their range error across it)."""
    from apo_kb.kb import read_catalog

    kb = read_catalog(ROOT / "catalog")
    s = plan(kb, "pin_into_groove_s6")
    assert s.chosen is not None
    pose = (s.chosen.pose.theta_deg, s.chosen.pose.elevation_deg)
    _face_count_law(kb, "pin_into_groove_s6", pose, "f2")


def test_a_narrow_run_of_phases_that_loses_a_faces_point_is_counted() -> None:
    """Cause 39, found by the camera's study (seed 3, operation 41: a 3.07 mm pin, the
    camera's noise x0.6): at 175 and 60 degrees the rays meet the pin's face f2's patch 4
    times at every one of 64 even phases, and 3 times in two narrow runs between them (5
    of 512 phases); the plan said 1.000, and 3 of 200 simulated scans gave the face 3
    points, too few for its plane.  Cut where a ray crosses the patch's sides, the phases
    miss no run: the plan's law is the noise-free scans' at 256 even phases, within one
    of them, and below 1.  (The noisy scans' counts are the same but where the fit leaves
    out one of the face's own points as another surface's: cause 38 in
    docs/calibration.md, whose chance the plan follows too; the law here is without it.)"""
    from apo_kb.primitives.planar_face import patch_counts

    kb, operation = bench.build(bench.spec(3, 41), "depth_camera")
    s = plan(kb, operation)
    c = next(c for c in s.candidates if (c.pose.theta_deg, c.pose.elevation_deg) == (175.0, 60.0))
    f = next(f for f in s.features if f.id == "f2")
    _, quiet = _sampled_face_counts(s, c, "f2", kb.sensors[s.instance.sensor].value, 256)
    law = patch_counts(f, c.passing["f2"], c.pose)
    assert law < 1.0
    assert law == pytest.approx(float((quiet >= f.min_points).mean()), abs=1 / 256)


def test_the_median_level_rule_that_leaves_out_a_faces_own_point_is_predicted() -> None:
    """Cause 38, found by the camera's study (seed 3, operation 41): at 165 and 60 degrees
    the pin's face f2 has the 4 points its plane needs at most phases, and the fit leaves
    out a point farther than three deviations of the noise at the middle standoff
    (0.18 mm) from the points' median level; the noise alone put one of the four there in
    2 of 198 simulated scans, which then failed, and the plan said 1.000.  The plan now
    follows the rule (:mod:`~apo_kb.primitives.level_rule`): the level deviation it takes
    is that of the simulated scans' points about their scan's mean (pooled over 64 scans,
    within 15 %), and the probability is below 1 by the rule's chance of leaving out one
    of 4 at that ratio on the phases with 4."""
    from apo_kb.planning.evaluation import point_variances
    from apo_kb.planning.strategy import context
    from apo_kb.primitives.level_rule import kept_enough
    from apo_kb.primitives.planar_face import patch_counts

    kb, operation = bench.build(bench.spec(3, 41), "depth_camera")
    s = plan(kb, operation)
    c = next(c for c in s.candidates if (c.pose.theta_deg, c.pose.elevation_deg) == (165.0, 60.0))
    f = next(f for f in s.features if f.id == "f2")
    sensor = kb.sensors[s.instance.sensor].value
    levels: list[Any] = []
    _sampled_face_counts(s, c, "f2", sensor, 64, levels)
    spread = sum(float(((x - x.mean()) ** 2).sum()) for x in levels if len(x) > 1)
    freedom = sum(len(x) - 1 for x in levels if len(x) > 1)
    sampled = math.sqrt(spread / freedom)
    planned = math.sqrt(float(point_variances(c.passing["f2"], c.pose, sensor).mean()))
    assert planned == pytest.approx(sampled, rel=0.15)
    limit = context(s, sensor).face_outlier_mm
    ratio = limit / planned
    assert 2.5 < ratio < 4.5  # the rule's limit is near the points' own scatter
    without = patch_counts(f, c.passing["f2"], c.pose)
    assert without == 1.0
    assert c.probability is not None and c.probability < 1.0
    counts = c.passing["f2"].ray_counts
    assert counts is not None and c.passing["f2"].ray_phases is not None
    four = float(c.passing["f2"].ray_phases @ (counts == f.min_points))
    lost = four * (1 - kept_enough(f.min_points, f.min_points, ratio))
    assert 1 - c.probability == pytest.approx(lost, rel=0.05)


def test_a_blade_on_the_turned_slots_centreline_is_inside_the_clearance() -> None:
    """Cause 43, in the simulated insertion (seed 4, operation 9: a 4.9 mm bolt off by
    0.43 mm, turned by 5°): the slot's walls were fitted as the plan says against the
    slot as it lies, yet the trial counted the estimate 0.052 mm off where the plan said
    0.035.  The test took the slot's offset along the nominal axes, and the bolt had moved
    along its slot as well as turned: the centreline then crosses the blade's place
    ``t_x tan r`` from where the bolt's origin went.  A blade put on the centreline, and
    turned with it, now fits; by the old test it was that far outside."""
    from apo_kb.sensing.association import face_tolerances
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import Trial, rigid_bodies

    kb, operation = bench.build(bench.spec(4, 9))
    s = plan(kb, operation)
    assert s.geometry is not None and s.instance.need.observe_rotation
    assert np.allclose(s.instance.need.observe_translation, [[0.0, 1.0, 0.0]])
    slot = next(f for f in s.features if f.id == "e1p")
    assert np.allclose(slot.direction, [1.0, 0.0, 0.0])  # the slot runs along x
    sensor = kb.sensors[s.instance.sensor].value
    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    trial = Trial(s, sim, np.random.default_rng(0), face_tolerances(s, middle_noise(s, sensor)))
    along, across, turn = 0.5, 0.08, math.radians(6.0)
    trial.t_env = np.array([along, across, 0.0])
    trial.r_env = turn
    # the centreline (through the bolt's axis, along x) after the move: R (u, 0) + t;
    # where it passes x = 0 and its direction there
    u = -along / math.cos(turn)
    crossing = u * math.sin(turn) + across
    trial.t_manip = np.array([0.0, crossing, 0.0])
    trial.r_manip = turn
    clearance = s.instance.entry.clearance_mm
    assert trial.true_error() == pytest.approx([0.0, 0.0], abs=1e-12)
    assert trial.within(trial.true_error())
    assert abs(across - crossing) > clearance  # the old test's error: t_x tan r
    # off the centreline by half the clearance, across the turned slot
    normal = np.array([-math.sin(turn), math.cos(turn), 0.0])
    trial.t_manip = np.array([0.0, crossing, 0.0]) + 0.5 * clearance * normal
    assert trial.true_error()[0] == pytest.approx(-0.5 * clearance)


def test_two_edges_in_one_scan_share_its_rays_grid(monkeypatch: pytest.MonkeyPatch) -> None:
    """Cause 44, in the prediction (seed 4, operation 9, the same bolt): the slot's two
    walls are crossed by the same laser lines, whose rays the scan places at one phase, so
    their fits' offsets err together.  In 400 simulated scans at each azimuth, against the
    slot as it lies (not the linear rows, cause 43), the offsets' errors correlate by
    −0.26 at −5° and +0.33 at −30°; the plan took the walls as independent (0) and so
    predicted the two alike (0.237 and 0.231, observed 0.325 and 0.165 in 200 trials after
    cause 43).  The plan's grid now gives −0.21 and +0.27, and 0.274 and 0.203."""
    from apo_kb.planning import evaluation
    from apo_kb.planning.strategy import context
    from apo_kb.primitives.fits import FittingError
    from apo_kb.primitives.straight_edge import StraightEdge
    from apo_kb.sensing.association import expected_events, face_tolerances
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import Trial, rigid_bodies

    kb, operation = bench.build(bench.spec(4, 9))
    s = plan(kb, operation)
    assert s.geometry is not None
    sensor = kb.sensors[s.instance.sensor].value
    ctx = context(s, sensor)
    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    tolerances = face_tolerances(s, middle_noise(s, sensor))
    walls = [f for f in s.features if f.kind == "straight_edge"]
    assert [f.id for f in walls] == ["e1p", "e2p"]
    assert all(np.allclose(f.direction, [1.0, 0.0, 0.0]) for f in walls)
    feasible = {c.pose.theta_deg: c for c in s.candidates if c.feasible}
    assert feasible[-5.0].probability > feasible[-30.0].probability + 0.05
    measure = StraightEdge.measure
    now: dict[str, Any] = {}

    def spy(self: Any, f: Any, seen: Any, q: Any, rotation: bool) -> Any:
        out = measure(self, f, seen, q, rotation)
        rows, values, _ = out
        x = float(rows[0][-1])  # the fit's centroid along the wall: its row's lever
        turn, t = now["trial"].r_env, now["trial"].t_env
        # the wall as it lies, R (u, y0) + t, where it passes the centroid's x
        u = (x - t[0] + f.centre[1] * math.sin(turn)) / math.cos(turn)
        lies = u * math.sin(turn) + f.centre[1] * math.cos(turn) + t[1]
        now[f.id] = float(values[0]) - (lies - f.centre[1])
        return out

    monkeypatch.setattr(StraightEdge, "measure", spy)
    for theta, sign in ((-5.0, -1.0), (-30.0, 1.0)):
        c = feasible[theta]
        fits = [evaluation._fitted(f, c, ctx) for f in walls]
        grid = evaluation.grid_covariance([evaluation.edge_grid(f, c, ctx) for f in walls])
        n = len(c.passing["e1p"].points)
        cross = fits[0].sensitivity[0] @ grid[:n, n:] @ fits[1].sensitivity[0]
        planned = cross / math.sqrt(fits[0].covariance[0, 0] * fits[1].covariance[0, 0])
        expected = expected_events(sim, c, s.features, tolerances)
        errors: dict[str, list[float]] = {"e1p": [], "e2p": []}
        for k in range(400):
            now["trial"] = Trial(s, sim, np.random.default_rng([4, 9, k]), tolerances)
            try:
                now["trial"].observe(c, expected)
            except FittingError:
                continue
            for fid, found in errors.items():
                found.append(now[fid])
        simulated = float(np.corrcoef(errors["e1p"], errors["e2p"])[0, 1])
        assert sign * simulated > 0.2  # where independent fits would give 0
        assert planned == pytest.approx(simulated, abs=0.1)
