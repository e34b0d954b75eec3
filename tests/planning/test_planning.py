"""Planning: the paper's choices on the bundled examples, template against scratch, bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from apo_kb.kb import KnowledgeBase, read_catalog
from apo_kb.models.task_instance import Uncertainty
from apo_kb.planning.candidates import Candidate
from apo_kb.planning.evaluation import Context, predict
from apo_kb.planning.strategy import Strategy, middle_noise, plan
from apo_kb.primitives import samples
from apo_kb.sensor_geometry.features import PlannedFeature, measured, smallest_spanning
from apo_kb.sensor_geometry.pose import pose
from apo_kb.tolerance import TOL
from tests.conftest import CATALOG, ROOT, run_cli


@pytest.fixture(scope="module")
def kb() -> KnowledgeBase:
    return read_catalog(CATALOG)


@pytest.fixture(scope="module")
def plans(kb: KnowledgeBase) -> dict[str, Strategy]:
    return {i: plan(kb, i) for i in sorted(kb.instances)}


def test_every_bundled_example_has_a_feasible_strategy(plans: dict[str, Strategy]) -> None:
    groups = {s.instance.group for s in plans.values()}
    assert groups == set("abcdef")
    for s in plans.values():
        assert s.features_from == "template"
        assert s.chosen is not None and 0 < (s.chosen.probability or 0) < 1


def _edge(s: Strategy, fid: str) -> PlannedFeature:
    return next(f for f in s.features if f.id == fid)


def test_screwdriver_observes_only_the_bolt_slot_edges(plans: dict[str, Strategy]) -> None:
    s = plans["screwdriver_on_m8_bolt"]
    assert [(f.id, f.slot, f.kind) for f in s.features] == [
        ("e1p", "bolt", "straight_edge"),
        ("e2p", "bolt", "straight_edge"),
    ]
    assert s.instance.need.observe_rotation


def test_gear_mating_observes_the_rotation_only(plans: dict[str, Strategy]) -> None:
    s = plans["gear_mating_m1"]
    assert len(s.instance.need.observe_translation) == 0 and s.instance.need.observe_rotation
    assert {f.slot for f in s.features} == {"gear", "fixed_gear"}
    assert all(f.kind == "straight_edge" and f.fixes_rotation for f in s.features)


def test_group_b_one_hole_edge_perpendicular_to_the_movable_direction(
    plans: dict[str, Strategy],
) -> None:
    s = plans["block_along_wall_w20"]
    (movable,) = s.instance.need.observe_translation
    (edge,) = s.features
    assert edge.kind == "straight_edge" and abs(float(edge.direction @ movable)) < TOL.round_off


def test_group_a_a_pair_of_neighbouring_hole_edges(plans: dict[str, Strategy]) -> None:
    s = plans["block_into_hole_w20"]
    edges = [f for f in s.features if f.slot == "hole"]
    assert len(edges) == 2 and abs(float(edges[0].direction @ edges[1].direction)) < TOL.round_off


def test_template_and_scratch_reach_the_same_dofs_and_features(kb: KnowledgeBase) -> None:
    for instance in sorted(kb.instances):
        template, scratch = plan(kb, instance), plan(kb, instance, scratch=True)
        observe = template.instance.need.observe_translation
        assert np.allclose(observe, scratch.instance.need.observe_translation)
        assert {f.signature(observe) for f in template.features} == {
            f.signature(observe) for f in scratch.features
        }, instance


def test_rejections_name_their_cause(plans: dict[str, Strategy]) -> None:
    reasons = {c.rejected for c in plans["peg_in_hole_r5"].candidates if not c.feasible}
    assert "sensor body collides with second_robot" in reasons


def test_smallest_spanning_set_of_four_hole_edges() -> None:
    def edge(name: str, d: list[float]) -> PlannedFeature:
        dirs, rot = measured("perpendicular_in_plane", direction=d, plane_normal=[0, 0, 1])
        return PlannedFeature(
            name,
            "hole",
            "straight_edge",
            "straight_edge",
            dirs,
            rot,
            np.zeros(3),
            10.0,
            np.array(d, float),
            np.array([0.0, 0, 1]),
        )

    edges = [
        edge("ex1", [1, 0, 0]),
        edge("ex2", [-1, 0, 0]),
        edge("ey1", [0, 1, 0]),
        edge("ey2", [0, -1, 0]),
    ]
    y = np.array([[0.0, 1.0, 0.0]])
    assert [f.id for f in smallest_spanning(edges, y, False) or []] == ["ex1"]
    xy = np.array([[1.0, 0, 0], [0, 1.0, 0]])
    assert [f.id for f in smallest_spanning(edges, xy, True) or []] == ["ex1", "ey1"]
    assert smallest_spanning(edges[:2], xy, False) is None


def test_prediction_matches_the_formula_for_one_face(kb: KnowledgeBase) -> None:
    """One face seen head-on, on the environment object: its posterior variance is
    1 / (1 / sigma_obj^2 + sum_i w_i / var_i) over the samples of the scan's laser lines that
    cross it; the relative error adds the robot's twice (the manipulated object is not
    observed, and the correcting motion)."""
    sensor = kb.sensors["lrf"].value
    dirs, _ = measured("normal_offset", plane_normal=[-1, 0, 0])
    face = PlannedFeature(
        "f",
        "hole",
        "planar_face",
        "planar_face",
        dirs,
        True,
        np.zeros(3),
        10.0,
        None,
        np.array([-1.0, 0, 0]),
    )
    p = pose(np.zeros(3), 0.0, 0.0, 200.0, sensor, 10.0)
    s = samples(face, p)
    # the 11 laser planes are horizontal and 1 mm apart: each crosses the 10 mm square in a
    # 10 mm segment, which holds 10 / spacing rays
    assert len(s.points) == 11 * 5
    assert s.weight.sum() == pytest.approx(11 * 10.0 / p.ray_spacing_mm)
    c = Candidate(p, passing={"f": s})
    u = Uncertainty(object_position_sigma_mm=0.3, robot_position_sigma_mm=0.02)
    ctx = Context([face], sensor, np.array([[1.0, 0, 0]]), False, None, 0.1, u, "peg")
    prediction = predict(c, ctx)
    rays = s.points - s.origins
    along_view = (rays / np.linalg.norm(rays, axis=1)[:, None])[:, 0]  # the normal is along x
    info = float((s.weight / (sensor.noise.sigma_range_mm * along_view) ** 2).sum())
    expected = math.sqrt(1 / (1 / 0.3**2 + info) + 2 * 0.02**2)
    assert prediction.sigma_mm == pytest.approx([expected])
    assert prediction.probability == pytest.approx(math.erf(0.1 / (math.sqrt(2) * expected)))


def test_circle_crossings_lie_on_the_circle_and_on_the_laser_planes(kb: KnowledgeBase) -> None:
    sensor = kb.sensors["lrf"].value
    dirs, _ = measured("centre_in_plane", plane_normal=[0, 0, 1])
    rim = PlannedFeature(
        "e",
        "hole",
        "circular_edge",
        "circular_edge",
        dirs,
        False,
        np.array([1.0, 2.0, 0.0]),
        5.0,
        None,
        np.array([0.0, 0.0, 1.0]),
    )
    p = pose(np.array([1.0, 2.0, 0.0]), 30.0, 45.0, 250.0, sensor, 8.0)
    s = samples(rim, p)
    assert len(s.points) == 2 * 11  # every laser plane of an 8 mm scan cuts a 10 mm circle
    radial = s.points[:, :2] - rim.centre[:2]
    assert np.allclose(np.linalg.norm(radial, axis=1), 5.0)
    assert np.allclose(s.measures[:, :2], radial / 5.0)
    normal = np.cross(p.view, p.slit)
    assert np.allclose(np.einsum("ij,j->i", s.points - s.origins, normal), 0.0, atol=TOL.length)


def test_plan_table_and_json_are_deterministic(tmp_path: Path) -> None:
    code, table = run_cli("plan")
    assert code == 0 and table.splitlines()[0].startswith("instance")
    first = run_cli("plan", "peg_in_hole_r5", "--format", "json")[1]
    assert first == run_cli("plan", "peg_in_hole_r5", "--format", "json")[1]
    record = json.loads(first)
    assert record["template"] == "lrf_round_peg_into_hole" and record["chosen"]["probability"] > 0


def test_svg_of_the_candidates(tmp_path: Path, plans: dict[str, Strategy]) -> None:
    svg = tmp_path / "peg.svg"
    code, _ = run_cli("plan", "peg_in_hole_r5", "--svg", str(svg))
    assert code == 0
    text = svg.read_text()
    s = plans["peg_in_hole_r5"]
    feasible = sum(c.feasible for c in s.candidates)
    assert text.startswith("<svg") and "<title>chosen</title>" in text
    assert text.count('fill="#27ae60">') == feasible  # one green dot per feasible candidate
    assert text.count('fill="#c0392b">') == len(s.candidates) - feasible


def test_no_feasible_candidate_is_reported_and_keeps_an_existing_output(tmp_path: Path) -> None:
    out = tmp_path / "strategy.json"
    out.write_text("previous")
    code, text = run_cli(
        "plan", "pin_into_groove_s6", "--scratch", "--format", "json", "-o", str(out)
    )
    assert code == 1 and out.read_text() == "previous"
    assert "kept as it was" in text
    fresh = tmp_path / "fresh.json"
    run_cli("plan", "pin_into_groove_s6", "--scratch", "--format", "json", "-o", str(fresh))
    record = json.loads(fresh.read_text())
    assert record["chosen"] is None and record["rejected"]
    assert all(r["rejected"] for r in record["rejected"])


def test_unknown_instance_and_broken_catalogue(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _ = run_cli("plan", "peg_in_hole_r6")
    assert code == 1 and "did you mean 'peg_in_hole_r5'?" in capsys.readouterr().err
    bad = "tests/cases/invalid-catalog/instance_unknown_object.yaml"
    monkeypatch.chdir(CATALOG.parent)
    code, text = run_cli("plan", bad)
    assert code == 1 and "scene/unknown-object" in text


def test_unreadable_mesh_is_a_clear_error(tmp_path: Path) -> None:
    (tmp_path / "robot.stl").write_text("this is not an STL file")
    scene = tmp_path / "scene.yaml"
    scene.write_text(
        "schema_version: 1\nkind: scene\nentries:\n  - id: broken_cell\n    objects:\n"
        "      - {id: hole_block, role: part, shape: {type: box, size_mm: [80, 80, 60]},\n"
        "         pose: {position_mm: [0, 0, -30]}}\n"
        "      - {id: peg, role: part, shape: {type: cylinder, radius_mm: 5, height_mm: 40},\n"
        "         pose: {position_mm: [0, 0, 25]}}\n"
        "      - {id: robot, role: robot, shape: {type: mesh, path: robot.stl},\n"
        "         pose: {position_mm: [-200, 0, 0]}}\n"
    )
    instance = tmp_path / "instance.yaml"
    instance.write_text(
        "schema_version: 1\nkind: task-instance\nentries:\n  - id: peg_in_broken_cell\n"
        "    task_model: insert_round_peg\n    scene: broken_cell\n    sensor: lrf\n"
        "    bindings: [{slot: peg, object: peg}, {slot: hole, object: hole_block}]\n"
        "    dimensions: {radius_mm: 5, hole_radius_mm: 5.05, gripper_width_mm: 8}\n"
        "    clearance_mm: 0.05\n"
        "    uncertainty: {object_position_sigma_mm: 0.08, robot_position_sigma_mm: 0.02}\n"
    )
    code, text = run_cli("plan", "--catalog", str(CATALOG), "--catalog", str(scene), str(instance))
    assert code == 1
    # found by validation, at the scene's line, before any planning
    assert f"{scene}:10:60: error scene/mesh-invalid: " in text
    assert "robot.stl holds no triangles" in text or "is not a readable mesh" in text
    # the library path that skips validation says the same, without a traceback
    from apo_kb.kb import read_catalog
    from apo_kb.sensor_geometry.scene import SceneGeometryError, scene_geometry

    kb = read_catalog(CATALOG, scene)
    with pytest.raises(SceneGeometryError, match=r"object 'robot': .*robot\.stl"):
        _ = scene_geometry(kb, "broken_cell").meshes


def test_an_empty_feasible_set_for_the_dimensions_is_an_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import shutil

    from apo_kb.instance import PlanningError

    catalog = tmp_path / "catalog"
    shutil.copytree(CATALOG, catalog)
    templates = catalog / "sensing-tasks" / "lrf-templates.yaml"
    text = templates.read_text().replace('min: "-90 + atan(g / (2 * r))"', 'min: "-90 + 25 * r"')
    templates.write_text(text)
    kb = read_catalog(catalog)
    assert plan(kb, "peg_in_hole_r5").chosen is not None  # r = 5: theta from 35 to 51.3
    with pytest.raises(
        PlanningError, match=r"theta_deg is empty: min .* \(at r = 7, h = 5\.05, g = 8\)"
    ):
        plan(kb, "peg_in_hole_r5", dimensions={"radius_mm": 7})


def test_a_mesh_that_is_not_watertight_is_flagged(tmp_path: Path) -> None:
    import trimesh

    from apo_kb.models.scene import Scene
    from apo_kb.sensor_geometry.scene import SceneGeometry

    box = trimesh.creation.box(extents=[10, 10, 10])
    box.update_faces(np.arange(len(box.faces) - 2))  # drop one side: not watertight
    box.export(tmp_path / "open.stl")
    scene = Scene.model_validate(
        {
            "id": "s",
            "objects": [
                {
                    "id": "open_box",
                    "role": "obstacle",
                    "shape": {"type": "mesh", "path": "open.stl"},
                    "pose": {"position_mm": [0, 0, 0]},
                }
            ],
        }
    )
    warnings = SceneGeometry(scene, tmp_path).warnings
    assert warnings and "'open_box' is not watertight" in warnings[0]


def test_an_instance_file_of_the_catalogue_plans_each_operation_once() -> None:
    instances = CATALOG / "instances" / "task-instances.yaml"
    _, text = run_cli("plan", str(instances), "peg_in_hole_r5", "--format", "json")
    names = [s["instance"] for s in json.loads(text)["strategies"]]
    assert "duplicate-id" not in text and names[0] == "peg_in_hole_r5"
    assert sorted(names) == sorted(set(names)) == sorted(read_catalog(CATALOG).instances)


def test_svg_with_several_instances_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    svg = tmp_path / "plans.svg"
    code, out = run_cli("plan", "peg_in_hole_r5", "block_along_wall_w20", "--svg", str(svg))
    assert code == 2 and not out  # usage errors go to stderr
    assert "apo-kb: plan: --svg draws one instance; 2 were named" in capsys.readouterr().err
    assert not svg.exists()
    code, _ = run_cli("plan", "--svg", str(svg))  # none named: every bundled one
    assert code == 2 and not svg.exists()


@pytest.mark.parametrize("extra", [[], ["--scratch"]])
def test_plan_in_worker_processes_prints_what_one_process_does(
    extra: list[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Every bundled instance planned by 2 forked workers: the JSON and the table are
    those of one process, byte for byte."""
    monkeypatch.chdir(ROOT)
    for fmt in ("json", "text"):
        one = run_cli("plan", "--jobs", "1", "--format", fmt, *extra)
        two = run_cli("plan", "--jobs", "2", "--format", fmt, *extra)
        assert one == two and one[1]


def test_from_scratch_a_rim_has_the_holes_radius_and_no_shaft_is_left_out(
    kb: KnowledgeBase,
) -> None:
    """Cause 23: the contact's cylinder is the manipulated object's; the hole's rim is the
    clearance wider (it sat at the peg's radius, 0.05 mm inside the hole); a shaft's face
    the clearance narrower, and a clearance that leaves no shaft is an error, not a
    feature of negative size."""
    import copy

    from apo_kb.instance import PlanningError, resolve_instance
    from apo_kb.kb import Located
    from apo_kb.planning.scratch import candidate_features

    peg = resolve_instance(kb, "peg_in_hole_r5")
    rims = [f for f in candidate_features(kb, peg) if f.kind == "circular_edge"]
    assert [f.size for f in rims] == [pytest.approx(5.05)]
    gear = resolve_instance(kb, "gear_mating_m1")
    faces = [f for f in candidate_features(kb, gear) if f.kind == "cylindrical_face"]
    config = kb.configurations[gear.task.transition.final].value
    shaft = next(c.cylinder for c in config.contacts if hasattr(c, "cylinder"))
    assert [f.size for f in faces] == [pytest.approx(shaft.radius - gear.entry.clearance_mm)]
    wide = copy.copy(kb)
    wide.entries = {kind: dict(table) for kind, table in kb.entries.items()}
    located = kb.instances["gear_mating_m1"]
    entry = located.value.model_copy(update={"clearance_mm": shaft.radius + 1.0})
    wide.entries["task-instance"]["gear_mating_m1"] = Located(
        entry, located.source, located.pointer
    )
    with pytest.raises(PlanningError, match="leaves no shaft"):
        candidate_features(wide, resolve_instance(wide, "gear_mating_m1"))


def test_cylinder_and_face_samples_lie_on_their_laser_planes(kb: KnowledgeBase) -> None:
    """Cause 31 (docs/calibration.md): a cylinder's samples were placed on the laser plane
    mirrored through its centre (26.7 mm off their own lines for a 10.9 mm peg of the
    study), so a scan not centred on the cylinder was planned on points it never lights."""
    sensor = kb.sensors["lrf"].value
    dirs, _ = measured("centre_in_plane", plane_normal=[0, 0, 1])
    axis = np.array([0.0, 0.0, 1.0])
    peg = PlannedFeature(
        "f", "peg", "cylindrical_face", "cylindrical_face", dirs, False,
        np.array([1.0, 2.0, 12.0]), 5.0, None, axis,
    )  # fmt: skip
    top = PlannedFeature(
        "t", "block", "planar_face", "planar_face", dirs[:1], False,
        np.array([1.0, 2.0, 12.0]), 8.0, None, axis,
    )  # fmt: skip
    # the scan centred 6 mm below both features: its lines' offsets are not symmetric
    p = pose(np.array([1.0, 2.0, 6.0]), 30.0, 45.0, 250.0, sensor, 30.0)
    normal = np.cross(p.view, p.slit)
    for f in (peg, top):
        s = samples(f, p)
        assert len(s.points)
        on_line = np.einsum("ij,j->i", s.points - p.rays_from[s.line], normal)
        assert np.allclose(on_line, 0.0, atol=TOL.length), f.kind


def test_a_faces_samples_stand_for_the_rays_that_meet_it(
    kb: KnowledgeBase, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Cause 31: each of a face's samples stands for its share of the segment a laser line
    crosses the face in, over the rays' step where they meet the face.  That step is the
    rays' spacing at the standoff only for a face square to the rays at the standoff; the
    bundled block's faces, seen obliquely, were counted 1.4-1.8 times the rays the scan
    gives them (seed 1's operation 25: 125 and 162 where 86 and 88 were fitted).  Here the
    noise-free scan's points on each face's patch, over eight ray phases, against the
    samples' weights, line by line (the block unturned: cause 34's margin for its turn
    leaves out samples that this scan gives)."""
    from apo_kb.planning import candidates as module
    from apo_kb.sensing.association import face_tolerances
    from apo_kb.sensing.simulate import simulated_sensor
    from apo_kb.sensing.trial import Trial, rigid_bodies
    from apo_kb.sensor_geometry.features import face_patch

    monkeypatch.setattr(module, "TURN_SIGMAS", 0.0)
    s = plan(kb, "block_into_hole_w20")
    c = s.chosen
    assert c is not None and s.geometry is not None
    sensor = kb.sensors[s.instance.sensor].value
    sim = simulated_sensor(sensor, rigid_bodies(s), s.geometry.engine)
    noise = middle_noise(s, sensor)
    # the measurement's search window and patch margins, which the plan's samples share
    trial = Trial(s, sim, np.random.default_rng(0), face_tolerances(s, noise))
    faces = [f for f in s.features if f.kind == "planar_face"]
    assert faces
    counted = {f.id: np.zeros(len(c.pose.scan)) for f in faces}
    phases = np.arange(-4, 4) / 8
    for phase in phases:
        for k, line in enumerate(sim.scan(c.pose.phased(phase))):
            points = line.points[line.valid]
            for f in faces:
                assert f.normal is not None
                rel = points - f.centre
                half = face_patch(f.size, trial.window, trial.margins[f.id]) / 2
                flat = rel - np.outer(rel @ f.normal, f.normal)
                inside = (np.abs(rel @ f.normal) <= 0.05) & (np.abs(flat).max(axis=1) <= half)
                counted[f.id][k] += inside.sum() / len(phases)
    for f in faces:
        planned = c.passing[f.id]  # past the checks: where the rays are not blocked
        weight = np.zeros(len(c.pose.scan))
        np.add.at(weight, planned.line, planned.weight)
        share = planned.weight.max()  # what one sample stands for, at most
        lit = counted[f.id] > 0
        assert lit.sum() >= 3, f.id
        # a line whose rays are partly blocked keeps or loses a whole sample (a fifth of its
        # segment), and its count at the patch's ends moves by whole rays with the phase
        assert (np.abs(weight - counted[f.id]) <= share + 0.5).all(), (f.id, weight, counted)
        # (the old count, at the spacing at the standoff: 1.4-1.8 times the scan's)
        assert weight.sum() == pytest.approx(counted[f.id].sum(), rel=0.1)
