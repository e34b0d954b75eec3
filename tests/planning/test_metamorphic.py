"""Metamorphic properties of the prediction, on every bundled operation (hypothesis).

A larger clearance never lowers the predicted success of the chosen pose; a larger object
or robot position error, or a noisier sensor, never raises it.  The chosen pose's
probability is the best over the feasible candidates, each of which is monotone in these
quantities, so any violation is a bug in the prediction.
"""

from __future__ import annotations

import copy
from functools import cache

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb.kb import KnowledgeBase, Located, read_catalog
from apo_kb.planning.strategy import plan
from apo_kb.sensor_geometry.scene import SceneGeometry, scene_geometry
from apo_kb.tolerance import TOL
from tests.conftest import CATALOG

KB = read_catalog(CATALOG)
OPERATIONS = sorted(KB.instances)


@cache
def _geometry(scene: str) -> SceneGeometry:
    return scene_geometry(KB, scene)


def _predicted(kb: KnowledgeBase, operation: str) -> float:
    """The chosen pose's prediction; 0 when no pose is feasible (nothing to predict)."""
    s = plan(kb, operation, geometry=_geometry(kb.instances[operation].value.scene))
    if s.chosen is None:
        return 0.0
    assert s.chosen.probability is not None
    return s.chosen.probability


def _with_instance(operation: str, **update: object) -> KnowledgeBase:
    kb = copy.copy(KB)
    kb.entries = {kind: dict(table) for kind, table in KB.entries.items()}
    old = KB.instances[operation]
    new = old.value.model_copy(update=update)
    kb.entries["task-instance"][operation] = Located(new, old.source, old.pointer)
    return kb


def _with_noise(sensor_id: str, factor: float) -> KnowledgeBase:
    kb = copy.copy(KB)
    kb.entries = {kind: dict(table) for kind, table in KB.entries.items()}
    old = KB.sensors[sensor_id]
    noise = old.value.noise.model_copy(
        update={
            "sigma_range_mm": old.value.noise.sigma_range_mm * factor,
            "sigma_lateral_mm": old.value.noise.sigma_lateral_mm * factor,
        }
    )
    kb.entries["sensor"][sensor_id] = Located(
        old.value.model_copy(update={"noise": noise}), old.source, old.pointer
    )
    return kb


def _not_lower(after: float, before: float) -> bool:
    return after >= before - TOL.round_off * max(1.0, before)


@pytest.mark.parametrize("operation", OPERATIONS)
def test_every_bundled_operation_plans_so_the_comparisons_are_not_with_zero(
    operation: str,
) -> None:
    assert _predicted(KB, operation) > 0.0


FACTORS = st.sampled_from([1.25, 1.5, 2.0, 3.0])
SETTINGS = settings(max_examples=12, deadline=None, derandomize=True)


@SETTINGS
@given(operation=st.sampled_from(OPERATIONS), factor=FACTORS)
def test_a_larger_clearance_never_lowers_the_prediction(operation: str, factor: float) -> None:
    instance = KB.instances[operation].value
    wider = _with_instance(operation, clearance_mm=instance.clearance_mm * factor)
    assert _not_lower(_predicted(wider, operation), _predicted(KB, operation))


@SETTINGS
@given(
    operation=st.sampled_from(OPERATIONS),
    factor=FACTORS,
    which=st.sampled_from(["object_position_sigma_mm", "robot_position_sigma_mm"]),
)
def test_a_larger_position_error_never_raises_the_prediction(
    operation: str, factor: float, which: str
) -> None:
    u = KB.instances[operation].value.uncertainty
    worse = u.model_copy(update={which: getattr(u, which) * factor})
    assert _not_lower(
        _predicted(KB, operation),
        _predicted(_with_instance(operation, uncertainty=worse), operation),
    )


@SETTINGS
@given(operation=st.sampled_from(OPERATIONS), factor=FACTORS)
def test_a_noisier_sensor_never_raises_the_prediction(operation: str, factor: float) -> None:
    noisier = _with_noise(KB.instances[operation].value.sensor, factor)
    assert _not_lower(_predicted(KB, operation), _predicted(noisier, operation))


def _peg_cell(mirrored: bool) -> KnowledgeBase:
    """The peg's cell with its second robot moved off the symmetry plane (so that the mirror
    image is another scene), mirrored through the xz-plane (y -> -y) when asked."""
    kb = copy.copy(KB)
    kb.entries = {kind: dict(table) for kind, table in KB.entries.items()}
    old = KB.scenes["peg_cell"]
    objects = []
    for obj in old.value.objects:
        x, y, z = obj.pose.position_mm
        if obj.id == "second_robot":
            y = 120.0
        rx, ry, rz = obj.pose.rotation_deg
        if mirrored:  # M R M with M = diag(1, -1, 1), R = Rz Ry Rx
            y, rx, rz = -y, -rx, -rz
        pose = obj.pose.model_copy(update={"position_mm": [x, y, z], "rotation_deg": [rx, ry, rz]})
        objects.append(obj.model_copy(update={"pose": pose}))
    scene = old.value.model_copy(update={"objects": objects})
    kb.entries["scene"]["peg_cell"] = Located(scene, old.source, old.pointer)
    return kb


def test_a_mirrored_scene_gets_the_mirrored_poses_with_the_same_prediction() -> None:
    """The peg's template and features are symmetric about the xz-plane, so mirroring the
    cell through it must mirror every feasible azimuth (theta -> -theta) and keep each
    pose's predicted success; the azimuth grid is anchored at 0 for this reason."""

    def feasible(kb: KnowledgeBase, sign: float) -> list[tuple[float, float]]:
        s = plan(kb, "peg_in_hole_r5", geometry=scene_geometry(kb, "peg_cell"))
        return sorted(
            (round(sign * c.pose.theta_deg, 6) + 0.0, round(c.probability or 0.0, 9))
            for c in s.candidates
            if c.feasible
        )

    base, mirrored = feasible(_peg_cell(False), -1.0), feasible(_peg_cell(True), 1.0)
    assert base == mirrored
    assert len(base) >= 2 and len({theta for theta, _ in base}) == len(base)
    # the obstacle matters: the mirrored scene rejects poses the base one accepts
    assert base != feasible(_peg_cell(False), 1.0)


@pytest.mark.parametrize("direction", [-1.0, 1.0])
def test_a_pose_at_a_sensor_limit_does_not_hang_on_the_last_bit(
    direction: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The scratch plan of the wall aims poses at exactly the laser's 60° incidence limit
    (elevation 30° onto the vertical wall).  numpy's arccos differs in its last bit between
    CPUs; moved by one ulp either way, the plan must stay the same (TOL.angle_deg)."""
    import numpy as np

    import apo_kb.planning.candidates as candidates

    def shifted(x: object) -> object:
        exact = np.arccos(x)  # type: ignore[call-overload]
        return np.nextafter(exact, direction * np.inf)

    kb = read_catalog(CATALOG)
    before = plan(kb, "block_along_wall_w20", scratch=True).to_dict()
    monkeypatch.setattr(candidates, "np", _NumpyWith(arccos=shifted))
    after = plan(kb, "block_along_wall_w20", scratch=True).to_dict()
    assert after == before


class _NumpyWith:
    """numpy with some functions replaced (for one module under test)."""

    def __init__(self, **replaced: object) -> None:
        import numpy as np

        self._np, self._replaced = np, replaced

    def __getattr__(self, name: str) -> object:
        return self._replaced.get(name, getattr(self._np, name))
