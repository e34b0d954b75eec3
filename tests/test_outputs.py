"""Outputs: atomic files, refusals, a site swapped in whole (apo_kb/outputs.py)."""

from __future__ import annotations

import errno
import io
import os
import threading
from pathlib import Path

import pytest

from apo_kb import cli
from apo_kb.outputs import FileOutput, Inputs, OutputError, OutputSet, SiteOutput, is_site
from tests.conftest import run_cli


def test_a_failed_run_keeps_an_existing_file_and_writes_a_new_one(tmp_path: Path) -> None:
    old = tmp_path / "old.json"
    old.write_text("previous")
    kept = FileOutput.open(old, Inputs())
    assert kept.commit("new", succeeded=False) is False
    assert old.read_text() == "previous"
    fresh = FileOutput.open(tmp_path / "fresh.json", Inputs())
    assert fresh.commit("new", succeeded=False) is True
    assert (tmp_path / "fresh.json").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fresh.json", "old.json"]


def test_a_full_device_leaves_the_target_and_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "plan.json"
    target.write_text("previous")
    output = FileOutput.open(target, Inputs())

    def full(*_: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "replace", full)
    with pytest.raises(OutputError, match="cannot write there: No space left on device"):
        output.commit("new")
    assert target.read_text() == "previous"
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]


def test_an_existing_files_permissions_are_kept(tmp_path: Path) -> None:
    target = tmp_path / "plan.json"
    target.write_text("previous")
    target.chmod(0o640)
    FileOutput.open(target, Inputs()).commit("new")
    assert target.stat().st_mode & 0o777 == 0o640


def test_an_interrupted_run_leaves_no_temporary_file(tmp_path: Path) -> None:
    with pytest.raises(KeyboardInterrupt), OutputSet(Inputs()) as outputs:
        outputs.open(tmp_path / "a.json")
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_exits_130_with_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def interrupted(*_: object) -> int:
        raise KeyboardInterrupt

    monkeypatch.setattr(cli.catalog, "cmd_validate", interrupted)  # the parser reads it there
    code = cli.main(["validate"], io.StringIO())
    err = capsys.readouterr().err
    assert code == 130
    assert err == "apo-kb: interrupted; no output was changed\n"


def test_inputs_refuse_files_folders_and_their_parents(tmp_path: Path) -> None:
    catalog = tmp_path / "cat"
    (catalog / "sensors").mkdir(parents=True)
    (catalog / "sensors" / "lrf.yaml").write_text("x")
    mesh = tmp_path / "meshes" / "peg.stl"
    mesh.parent.mkdir()
    mesh.write_text("solid")
    inputs = Inputs.of(catalog, files=[catalog / "sensors" / "lrf.yaml", mesh])
    assert inputs.refusal(catalog / "sensors" / "lrf.yaml") == "it is an input of this run"
    assert inputs.refusal(mesh) == "it is an input of this run"
    assert inputs.refusal(catalog) == "it is a catalogue folder of this run"
    assert "holds a catalogue folder" in (inputs.refusal(tmp_path) or "")
    assert "holds an input" in (inputs.refusal(mesh.parent) or "")
    assert "inside a catalogue folder" in (inputs.refusal(catalog / "new.yaml") or "")
    assert inputs.refusal(catalog / "plan.json") is None
    assert inputs.refusal(tmp_path / "plan.json") is None


def test_concurrent_site_builds_leave_one_complete_site(tmp_path: Path) -> None:
    target = tmp_path / "site"
    builds = [SiteOutput.open(target, Inputs()) for _ in range(2)]
    assert builds[0].staging != builds[1].staging  # one staging folder per build
    for index, build in enumerate(builds):
        for page in range(20):
            build.write(f"page{page}.html", f"build {index}")
    threads = [threading.Thread(target=b.commit) for b in builds]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    pages = sorted(p.name for p in target.iterdir() if p.suffix == ".html")
    assert len(pages) == 20 and is_site(target)
    assert len({(target / p).read_text() for p in pages}) == 1  # all pages of one build
    assert sorted(p.name for p in tmp_path.iterdir()) == ["site"]


def test_a_killed_builds_staging_folder_is_removed_by_the_next(tmp_path: Path) -> None:
    stale = tmp_path / ".site.building-999999999-abc"  # no such process
    stale.mkdir()
    build = SiteOutput.open(tmp_path / "site", Inputs())
    build.commit()
    assert not stale.exists()


def test_the_site_is_refused_before_any_work(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("mine")
    built = []
    monkeypatch.setattr("apo_kb.docgen.build._build", lambda *a: built.append(a))
    code, _ = run_cli(
        "docs",
        "build",
        "--no-bundled",
        "--catalog",
        "tests/cases/docs-catalog",
        "-o",
        str(tmp_path / "mine"),
    )
    assert code == 2 and not built
    assert (tmp_path / "mine" / "notes.txt").read_text() == "mine"
