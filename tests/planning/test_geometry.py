"""Scene geometry: collision and the two ray engines."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from apo_kb.kb import read_catalog
from apo_kb.sensor_geometry.scene import PASSES, SceneGeometry, pose_matrix
from apo_kb.tolerance import TOL
from tests.conftest import CATALOG


@pytest.fixture(scope="module")
def scene() -> object:
    return read_catalog(CATALOG).scenes["peg_cell"].value


def test_embree_and_trimesh_engines_agree(scene: object) -> None:
    pytest.importorskip("embreex")
    rng = np.random.default_rng(3)
    origins = np.tile([-200.0, -150.0, 200.0], (300, 1))
    targets = rng.uniform([-40, -40, -10], [40, 40, 50], size=(300, 3))
    directions = (targets - origins) / np.linalg.norm(targets - origins, axis=1)[:, None]
    fast = SceneGeometry(scene, engine="embree").first_hits(origins, directions)  # type: ignore[arg-type]
    slow = SceneGeometry(scene, engine="trimesh").first_hits(origins, directions)  # type: ignore[arg-type]
    finite = np.isfinite(slow[0])
    assert np.array_equal(np.isfinite(fast[0]), finite)
    assert np.allclose(fast[0][finite], slow[0][finite], rtol=TOL.round_off)  # both double
    assert fast[1] == slow[1]


def test_a_ray_straight_down_hits_the_peg_first(scene: object) -> None:
    distances, objects = SceneGeometry(scene).first_hits(  # type: ignore[arg-type]
        np.array([[0.0, 0.0, 300.0]]), np.array([[0.0, 0.0, -1.0]])
    )
    assert objects == ["gripper"]  # the gripper holds the peg from above: 300 - 80 = 220
    assert distances[0] == pytest.approx(220.0)


def test_a_ray_goes_through_the_objects_it_passes(scene: object) -> None:
    """Straight down the peg's axis: the gripper (top at 80), the peg (45 to 5), the
    table under the hole (its top at -60).  Passing the gripper, the ray meets the peg;
    passing both, the table; the ray that passes nothing meets the gripper as
    :meth:`first_hits` does; one that passes everything meets nothing."""
    g = SceneGeometry(scene)  # type: ignore[arg-type]
    ids = g.object_ids
    passes = [set(), {"gripper"}, {"gripper", "peg"}, set(ids)]
    passed = np.array([[name in p for name in ids] for p in passes])
    origins = np.tile([0.0, 0.0, 300.0], (len(passes), 1))
    down = np.tile([0.0, 0.0, -1.0], (len(passes), 1))
    distances, owners, starts = g.first_hits_past(origins, down, passed)
    assert [ids[k] if k >= 0 else None for k in owners] == ["gripper", "peg", "table", None]
    assert distances[:3] == pytest.approx([220.0, 255.0, 360.0], abs=1e-3)
    assert np.isinf(distances[3])
    assert starts[0].tolist() == [0.0, 0.0, 300.0]  # started where it was: passed nothing
    assert starts[2][2] == pytest.approx(5.0, abs=1e-3)  # just out of the peg's bottom


def test_a_ray_through_an_object_does_not_meet_it_again() -> None:
    """A laser probe of the bundled wall cell that goes through the block: the
    single-precision caster met the block's face again 1e-4 mm behind each new start, and
    the ray stopped on the block after :data:`PASSES` passes, as if it had not passed
    through (found on the ray below, 2026-12-25).  It now goes on to what lies beyond."""
    g = SceneGeometry(read_catalog(CATALOG).scenes["wall_cell"].value)
    ids = g.object_ids
    origin = np.array([[-194.45436483, -10.1, 190.45436483]])
    direction = np.array([[7.05510272e-01, 3.79641127e-04, -7.08699592e-01]])
    direction /= np.linalg.norm(direction)
    passed = np.array([[name == "block" for name in ids]])
    _, first = g.first_hits(origin, direction)
    assert first == ["block"]
    distance, owner, _ = g.first_hits_past(origin, direction, passed)
    assert owner[0] == -1 or ids[owner[0]] != "block"
    assert distance[0] > 263.4 + 1.0  # beyond the block's near face


def test_a_ray_that_keeps_meeting_a_face_it_passes_steps_on_no_more_than_the_cap(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A ray along a face may meet it again behind each new start, pass after pass (the
    bundled wall's face, up to four times in a row for 48 probes of its plans).  Each time it
    starts ten times farther on, but never more than ``TOL.pass_through_max_mm`` past:
    a start a millimetre on could step over another object's surface."""
    g = SceneGeometry(read_catalog(CATALOG).scenes["wall_cell"].value)
    ids = g.object_ids
    block = ids.index("block")
    face = int(np.flatnonzero(g.combined[1] == block)[0])

    class Stuck:
        """A caster that meets the block's face at the start, whatever the start."""

        def first(self, origins: np.ndarray, directions: np.ndarray) -> tuple[Any, Any]:
            return np.zeros(len(origins)), np.full(len(origins), face)

    monkeypatch.setattr(g, "_caster", Stuck())
    origin, direction = np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]])
    passed = np.array([[name == "block" for name in ids]])
    distance, _, start = g.first_hits_past(origin, direction, passed)
    # the steps grow tenfold from pass_through_mm up to the cap, then stay there
    steps, step = [], TOL.pass_through_mm
    for _ in range(PASSES):
        step = min(step * 10.0, TOL.pass_through_max_mm)
        steps.append(step)
    assert distance[0] == pytest.approx(sum(steps))
    assert start[0, 0] == pytest.approx(sum(steps))
    assert max(steps) == TOL.pass_through_max_mm < 0.1


def test_collision_of_a_box(scene: object) -> None:
    g = SceneGeometry(scene)  # type: ignore[arg-type]
    assert g.collides([10, 10, 10], pose_matrix([-250, 0, 100], [0, 0, 0])) == ["second_robot"]
    assert g.collides([10, 10, 10], pose_matrix([0, 200, 200], [0, 0, 0])) == []


def test_a_gear_has_its_teeth_and_its_first_flank_on_the_x_axis() -> None:
    from apo_kb.models.scene import Scene

    scene = Scene.model_validate(
        {
            "id": "g",
            "title": "gear",
            "objects": [
                {
                    "id": "gear",
                    "role": "part",
                    "shape": {"type": "gear", "teeth": 40, "module_mm": 1, "height_mm": 10},
                    "pose": {"position_mm": [0, 0, 0]},
                }
            ],
        }
    )
    g = SceneGeometry(scene)
    mesh = g.meshes["gear"]
    assert mesh.is_watertight and mesh.volume > 0
    tips = np.isclose(np.hypot(mesh.vertices[:, 0], mesh.vertices[:, 1]), 21.0)
    assert tips.sum() == 40 * 2 * 2  # two tip corners per tooth, top and bottom
    down = np.array([[0.0, 0.0, -1.0]] * 2)
    # just above the x axis is the first tooth (top face at z = 5); just below, its gap
    distances, _ = g.first_hits(np.array([[20.0, 0.05, 50.0], [20.0, -0.05, 50.0]]), down)
    assert distances[0] == pytest.approx(45.0) and np.isinf(distances[1])
