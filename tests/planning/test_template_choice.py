"""When several sensing task models match, each is planned and the best predicted wins; an
instance may name its template (``sensing_task_model``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from apo_kb.instance import PlanningError
from apo_kb.kb import read_catalog
from apo_kb.planning.strategy import plan
from apo_kb.rules import check
from tests.conftest import CATALOG, run_cli

TEMPLATE_TEXT = (CATALOG / "sensing-tasks" / "lrf-templates.yaml").read_text()
PEG = TEMPLATE_TEXT[
    TEMPLATE_TEXT.index("  - id: lrf_round_peg_into_hole") : TEMPLATE_TEXT.index(
        "  - id: lrf_gear_mating"
    )
]


def _variant(template_id: str, elevation: str) -> str:
    """The bundled peg template under another id, looking from another elevation."""
    return PEG.replace("id: lrf_round_peg_into_hole", f"id: {template_id}").replace(
        'elevation_deg: {min: "45", max: "45"}',
        f'elevation_deg: {{min: "{elevation}", max: "{elevation}"}}',
    )


def _peg_naming(folder: Path, template_id: str) -> Path:
    """The bundled peg operation as ``peg_named``, naming ``template_id`` as its template."""
    text = (CATALOG / "instances" / "task-instances.yaml").read_text()
    entry = text[
        text.index("  - id: peg_in_hole_r5") : text.index("  - id: screwdriver_on_m8_bolt")
    ]
    path = folder / "instance.yaml"
    path.write_text(
        "schema_version: 1\nkind: task-instance\nentries:\n"
        + entry.replace("id: peg_in_hole_r5", "id: peg_named").replace(
            "    sensor: lrf\n", f"    sensor: lrf\n    sensing_task_model: {template_id}\n"
        )
    )
    return path


@pytest.fixture
def two_templates(tmp_path: Path) -> Path:
    path = tmp_path / "templates.yaml"
    path.write_text(
        "schema_version: 1\nkind: sensing-task-model\nentries:\n"
        + _variant("lrf_peg_from_low", "35")
    )
    return path


def test_every_matching_template_is_planned_and_the_best_predicted_chosen(
    two_templates: Path,
) -> None:
    kb = read_catalog(CATALOG, two_templates)
    assert not check(kb)
    s = plan(kb, "peg_in_hole_r5")
    compared = dict(s.compared)
    assert set(compared) == {"lrf_peg_from_low", "lrf_round_peg_into_hole"}
    assert s.chosen is not None and s.template is not None
    assert compared[s.template] == s.chosen.probability
    assert s.chosen.probability == max(p for p in compared.values() if p is not None)
    # chosen by predicted success, not by id: the variant sorts first and predicts less
    assert s.template == "lrf_round_peg_into_hole"
    assert compared["lrf_peg_from_low"] is not None
    assert compared["lrf_peg_from_low"] < compared["lrf_round_peg_into_hole"]
    assert any("best predicted of the matching templates" in r for r in s.reasons)


def test_a_matching_template_without_a_feasible_pose_loses(tmp_path: Path) -> None:
    path = tmp_path / "templates.yaml"
    path.write_text(
        "schema_version: 1\nkind: sensing-task-model\nentries:\n"
        + _variant("lrf_peg_from_low", "30")
    )
    s = plan(read_catalog(CATALOG, path), "peg_in_hole_r5")
    assert dict(s.compared)["lrf_peg_from_low"] is None
    assert s.template == "lrf_round_peg_into_hole" and s.chosen is not None


def test_an_instance_may_name_its_template(two_templates: Path, tmp_path: Path) -> None:
    kb = read_catalog(CATALOG, two_templates)
    best = plan(kb, "peg_in_hole_r5")
    worse = next(t for t, _ in best.compared if t != best.template)
    instance = _peg_naming(tmp_path, worse)
    kb = read_catalog(CATALOG, two_templates, instance)
    assert not check(kb)
    s = plan(kb, "peg_named")
    assert s.template == worse and [t for t, _ in s.compared] == [worse]
    assert "named by the instance (sensing_task_model)" in s.reasons
    assert s.chosen is not None and s.chosen.probability == dict(best.compared)[worse]


def test_a_named_template_that_does_not_match_is_an_error(tmp_path: Path) -> None:
    instance = _peg_naming(tmp_path, "lrf_block_into_hole")
    code, out = run_cli("validate", str(instance))
    assert code == 1
    assert (
        f"{instance}:9:25: error sensing/template-mismatch: the instance names "
        "sensing_task_model 'lrf_block_into_hole', which does not match it: does not serve "
        "task model 'insert_round_peg' [/entries/0/sensing_task_model]"
    ) in out
    kb = read_catalog(CATALOG, instance)
    with pytest.raises(PlanningError, match="sensing_task_model 'lrf_block_into_hole' does not"):
        plan(kb, "peg_named")
