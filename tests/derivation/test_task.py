"""Task models and instances derived from a scene as assembled (issue 13): the contact
states on the way in, the transitions, the matched or drafted task model, and drafts
that validate and plan."""

from __future__ import annotations

from pathlib import Path

import pytest

import apo_kb
from apo_kb.derivation import ContactDerivationError
from apo_kb.report.catalog_yaml import derived_task_files

ASSEMBLED = Path(__file__).with_name("assembled.yaml")

CASES = [
    # entry, object, shape family, task model, group, bundled instance
    ("peg_assembled", "peg", None, "insert_round_peg", "d", "peg_in_hole_r5"),
    ("block_assembled", "block", None, "insert_block_into_hole", "a", "block_into_hole_w20"),
    (
        "wall_assembled",
        "block",
        None,
        "slide_block_along_wall_into_hole",
        "b",
        "block_along_wall_w20",
    ),
    (
        "screwdriver_assembled",
        "blade",
        "blade",
        "put_screwdriver_on_bolt",
        "c",
        "screwdriver_on_m8_bolt",
    ),
]


@pytest.mark.parametrize(("entry", "obj", "family", "task_model", "group", "bundled"), CASES)
def test_the_assembled_cells_give_the_bundled_task_models(
    entry: str, obj: str, family: str | None, task_model: str, group: str, bundled: str
) -> None:
    """The transition found on the way in is the bundled task model's (the same initial
    and final sextuplets, the same group), and the dimensions its slots measure and the
    clearance are those of the bundled instance."""
    kb = apo_kb.load_catalog()
    task = apo_kb.derive_task(
        ASSEMBLED, obj, entry=entry, approach=(0, 0, -1), family=family, kb=kb
    )
    assert task.task_model_id == task_model
    assert task.task_model is None  # matched: no draft task model
    assert task.transitions[-1].group == group
    assert task.transitions[-1].need.needs_vision
    hand = kb.instances[bundled].value
    model = kb.task_models[task_model].value
    measured = {d for s in model.slots for d in s.measures}
    for dimension in measured:
        assert task.instance.dimensions[dimension] == pytest.approx(hand.dimensions[dimension])
    assert task.instance.clearance_mm == pytest.approx(hand.clearance_mm)


def test_the_peg_starts_where_its_contact_ends() -> None:
    """The peg 15 mm in: free once 15 mm back (derived at twice the tolerance beyond),
    and the instance's scene has it (and the gripper that holds it) 20 mm back, where
    the bundled cell has it."""
    task = apo_kb.derive_task(ASSEMBLED, "peg", entry="peg_assembled", approach=(0, 0, -1))
    assert [(s.back_mm, s.analysis.sextuplet) for s in task.states] == [
        (pytest.approx(15.4), (3, 0, 0, 1, 0, 0)),
        (0.0, (1, 0, 2, 1, 0, 0)),
    ]
    poses = {o.id: o.pose.position_mm for o in task.scene.objects}
    assert poses["peg"] == [0.0, 0.0, 25.0]
    assert poses["gripper"] == [0.0, 0.0, 65.0]
    assert poses["second_robot"] == [-250, 0, 130]  # not holding the peg: it stays
    assert task.instance.dimensions["gripper_width_mm"] == 20.0  # the gripper box's width


def _loaded(files: dict[str, str], folder: Path) -> apo_kb.KnowledgeBase:
    """The bundled catalogue with the drafts written into ``folder``."""
    for relative, text in files.items():
        path = folder / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return apo_kb.load_catalog(folder)


@pytest.mark.parametrize(
    ("entry", "obj", "family"),
    [
        ("block_assembled", "block", None),
        ("wall_assembled", "block", None),
        ("screwdriver_assembled", "blade", "blade"),
    ],
)
def test_the_drafts_validate_and_plan_without_editing(
    entry: str, obj: str, family: str | None, tmp_path: Path
) -> None:
    task = apo_kb.derive_task(ASSEMBLED, obj, entry=entry, approach=(0, 0, -1), family=family)
    kb = _loaded(derived_task_files(task, tmp_path), tmp_path)
    assert kb.validate() == []
    strategy = apo_kb.plan(kb, task.instance.id)
    assert strategy.template is not None
    assert strategy.chosen is not None


def test_without_a_matching_task_model_a_draft_is_written_that_validates(tmp_path: Path) -> None:
    """The blade as a plain block: no bundled task model has its transition for that
    shape family, so a draft task model and its two configurations are written; the
    catalogue validates them (the declared sextuplets against the analysis) and plans
    the instance from scratch."""
    task = apo_kb.derive_task(
        ASSEMBLED, "blade", entry="screwdriver_assembled", approach=(0, 0, -1)
    )
    assert task.task_model is not None
    assert task.task_model.transition.sextuplet_change == [[3, 0, 0, 1, 0, 0], [2, 0, 1, 0, 0, 1]]
    files = derived_task_files(task, tmp_path)
    assert sorted(files) == [
        "configurations/blade_screwdriver_assembled_final.yaml",
        "configurations/blade_screwdriver_assembled_initial.yaml",
        "instances/blade_screwdriver_assembled.yaml",
        "scenes/screwdriver_assembled_before.yaml",
        "tasks/blade_screwdriver_assembled.yaml",
    ]
    kb = _loaded(files, tmp_path)
    assert kb.validate() == []
    strategy = apo_kb.plan(kb, task.instance.id)
    assert strategy.template is None  # from scratch
    assert strategy.chosen is not None


def test_an_object_that_touches_nothing_has_no_transition() -> None:
    with pytest.raises(ContactDerivationError, match="never changes its contacts"):
        apo_kb.derive_task("block_cell", "block", approach=(0, 0, -1))


def test_an_approach_into_the_environment_says_so() -> None:
    """The peg moved back sideways runs into the hole's wall."""
    with pytest.raises(ContactDerivationError, match=r"back against the approach.*reaches"):
        apo_kb.derive_task(ASSEMBLED, "peg", entry="peg_assembled", approach=(1, 0, 0))


@pytest.mark.parametrize("approach", [(0, 1, 0), (0, 0, -1)])
def test_the_slot_gives_its_transition_along_the_slot_and_from_above(
    approach: tuple[float, ...],
) -> None:
    """The block between two walls, moved in along the slot or down between them: free
    before, in the slot after (the paper's Fig. 3c).  The walls touch it with no gap, so
    the clearance must be given."""
    with pytest.raises(ContactDerivationError, match="no gap"):
        apo_kb.derive_task(ASSEMBLED, "block", entry="slot_assembled", approach=approach)
    task = apo_kb.derive_task(
        ASSEMBLED, "block", entry="slot_assembled", approach=approach, clearance_mm=0.05
    )
    assert [s.analysis.sextuplet for s in task.states] == [
        (3, 0, 0, 1, 0, 0),
        (2, 0, 1, 0, 0, 1),
    ]
    assert task.instance.clearance_mm == 0.05


@pytest.mark.parametrize("approach", [(0, 0, 0), (float("nan"), 0, 1)])
def test_a_degenerate_approach_is_refused(approach: tuple[float, ...]) -> None:
    with pytest.raises(ContactDerivationError, match="nonzero direction"):
        apo_kb.derive_task(ASSEMBLED, "peg", entry="peg_assembled", approach=approach)
