"""``apo-kb contacts`` and ``apo-kb task derive`` through the real CLI: outputs, JSON equal
to the library's records, refusals that lose nothing."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import apo_kb
from apo_kb.contact_sets import load_configuration_text
from apo_kb.derivation.states import analysed
from tests.conftest import run_cli

ASSEMBLED = Path(__file__).with_name("assembled.yaml")


def test_contacts_prints_a_configuration_file_that_analyses_as_derived() -> None:
    code, out = run_cli(
        "contacts", str(ASSEMBLED), "--scene", "block_assembled", "--object", "block"
    )
    assert code == 0
    loaded = load_configuration_text(out, "<stdout>")
    assert loaded.diagnostics == [] and loaded.model is not None
    derived = apo_kb.derive_contacts(ASSEMBLED, "block", entry="block_assembled")
    assert loaded.model == derived.configuration
    assert "# Sextuplet (1, 0, 2, 0, 0, 1)" in out


def test_contacts_json_is_the_library_record() -> None:
    code, out = run_cli("contacts", "gear_cell", "--object", "gear", "--format", "json")
    assert code == 0
    found = apo_kb.derive_contacts("gear_cell", "gear")
    expected = {**found.to_dict(), "analysis": analysed(found.configuration).to_dict()}
    assert json.loads(out) == json.loads(json.dumps(expected))


def test_contacts_writes_its_file_and_refuses_to_write_over_the_scene(tmp_path: Path) -> None:
    scene = tmp_path / "cell.yaml"
    scene.write_bytes(ASSEMBLED.read_bytes())
    target = tmp_path / "peg_in.yaml"
    code, out = run_cli(
        "contacts", str(scene), "--scene", "peg_assembled", "--object", "peg", "--id", "peg_in",
        "-o", str(target),
    )  # fmt: skip
    assert code == 0 and out == ""
    assert apo_kb.analyse(target).sextuplet == (1, 0, 2, 1, 0, 0)
    before = scene.read_bytes()
    code, _ = run_cli(
        "contacts", str(scene), "--scene", "peg_assembled", "--object", "peg", "-o", str(scene)
    )
    assert code == 2
    assert scene.read_bytes() == before


@pytest.mark.parametrize(
    ("argv", "code"),
    [
        (["contacts", "peg_cell", "--object", "pge"], 1),
        (["contacts", "no_such_cell", "--object", "peg"], 1),
        (["contacts", "peg_cell", "--object", "peg", "--tolerance-mm", "-1"], 2),
        (["contacts", "peg_cell", "--object", "peg", "--reference-point", "1,2"], 2),
        (["contacts", "wall_cell", "--object", "block", "--rotation-axis", "0,0,0"], 1),
        (["task", "derive", "peg_cell", "--object", "peg", "--approach", "0,0,nan"], 2),
        (["task", "derive", "bayonet_cell", "--object", "shaft", "--approach", "0,0,-1"], 1),
    ],
)
def test_bad_requests_exit_with_a_line_and_no_trace(
    argv: list[str], code: int, capsys: pytest.CaptureFixture[str]
) -> None:
    assert run_cli(*argv)[0] == code
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.strip()


def test_task_derive_writes_a_new_folder_and_never_replaces_one(tmp_path: Path) -> None:
    drafts = tmp_path / "drafts"
    argv = ["task", "derive", str(ASSEMBLED), "--scene", "wall_assembled", "--object", "block",
            "--approach", "0,0,-1", "-o", str(drafts)]  # fmt: skip
    code, out = run_cli(*argv)
    assert code == 0
    assert "task model: slide_block_along_wall_into_hole" in out
    written = {p.relative_to(drafts): p.read_bytes() for p in drafts.rglob("*") if p.is_file()}
    assert sorted(map(str, written)) == [
        "instances/block_wall_assembled.yaml",
        "scenes/wall_assembled_before.yaml",
    ]
    (drafts / "instances" / "block_wall_assembled.yaml").write_text("# my edits\n")
    code, _ = run_cli(*argv)
    assert code == 2
    assert (drafts / "instances" / "block_wall_assembled.yaml").read_text() == "# my edits\n"


def test_task_derive_json_is_the_library_record() -> None:
    code, out = run_cli(
        "task", "derive", str(ASSEMBLED), "--scene", "peg_assembled", "--object", "peg",
        "--approach", "0,0,-1", "--format", "json",
    )  # fmt: skip
    assert code == 0
    task = apo_kb.derive_task(ASSEMBLED, "peg", entry="peg_assembled", approach=(0, 0, -1))
    assert json.loads(out) == json.loads(json.dumps({**task.to_dict(), "files": []}))


def test_a_scene_file_with_errors_gives_its_diagnostics(tmp_path: Path) -> None:
    scene = tmp_path / "cell.yaml"
    scene.write_text(
        "schema_version: 1\nkind: scene\nentries:\n  - id: cell\n    objects:\n"
        "      - {id: peg, role: part, shape: {type: cylinder, radius_mm: -5, height_mm: 20},\n"
        "         pose: {position_mm: [0, 0, 0]}}\n"
    )
    code, out = run_cli("contacts", str(scene), "--object", "peg")
    assert code == 1
    assert f"{scene}:6:" in out and "schema/" in out
