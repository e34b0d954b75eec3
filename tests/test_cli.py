"""The apo-kb command: formats, exit codes, JSON Lines."""

from __future__ import annotations

import json

from tests.conftest import CASES, CONFIGURATIONS, run_cli


def test_analyse_json_lines_in_file_order() -> None:
    files = [CONFIGURATIONS / "block_on_wall.yaml", CONFIGURATIONS / "peg_in_round_hole.yaml"]
    code, out = run_cli("analyse", *map(str, files), "--format", "json")
    assert code == 0
    records = [json.loads(line) for line in out.splitlines()]
    assert [r["path"] for r in records] == [str(f) for f in files]
    wall = records[0]
    assert wall["translation"]["triplet"] == [2, 1, 0]
    assert wall["translation"]["region"] == "hemisphere"
    assert wall["translation"]["detaching"] == [[1.0, 0.0, 0.0]]
    assert wall["translation"]["maintaining"] == [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    assert wall["translation"]["constraining"] == []
    assert wall["rotation"]["triplet"] == [0, 0, 1]
    assert wall["sextuplet"] == [2, 1, 0, 0, 0, 1]


def test_analyse_reports_bad_files_and_goes_on() -> None:
    bad = CASES / "invalid" / "zero_normal.yaml"
    good = CONFIGURATIONS / "block_on_wall.yaml"
    code, out = run_cli("analyse", str(bad), str(good), "--format", "json")
    assert code == 1
    first, second = (json.loads(line) for line in out.splitlines())
    assert first["diagnostics"][0]["code"] == "geometry/zero-vector"
    assert second["sextuplet"] == [2, 1, 0, 0, 0, 1]


def test_missing_file_is_a_diagnostic() -> None:
    code, out = run_cli("analyse", "no/such/file.yaml")
    assert code == 1
    assert out.startswith("no/such/file.yaml:0:0: error io/unreadable: cannot read the file")


def test_usage_errors_exit_2() -> None:
    assert run_cli("analyse")[0] == 2
    assert run_cli("frobnicate")[0] == 2
    assert run_cli("transitions", "--rules", "nonsense")[0] == 2


def test_classify_text() -> None:
    free, slot = CONFIGURATIONS / "free_block.yaml", CONFIGURATIONS / "block_in_slot.yaml"
    code, out = run_cli("classify", str(free), str(slot))
    assert code == 0
    assert "observe translation: [1, 0, 0]" in out
    assert "group:               c" in out


def test_transitions_json_and_exports(tmp_path: object) -> None:
    from pathlib import Path

    graphml = Path(str(tmp_path)) / "g.graphml"
    node_link = Path(str(tmp_path)) / "g.json"
    code, out = run_cli(
        "transitions", "--format", "json", "--graphml", str(graphml), "--node-link", str(node_link)
    )
    assert code == 0
    table = json.loads(out)
    assert table["analysis"] == "polyhedral"
    assert table["paper"] == {"states": 10, "transitions": 13, "vision": 4, "groups": None}
    assert graphml.read_text().startswith("<?xml")
    graph = json.loads(node_link.read_text())
    assert len(graph["nodes"]) == table["counts"]["states"]
    assert len(graph["edges"]) == table["counts"]["cases"]


def test_validate_bundled_catalogue_is_clean() -> None:
    code, out = run_cli("validate")
    assert (code, out) == (0, "")
