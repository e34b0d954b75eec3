"""The public API: one function per command, results whose to_dict() is the CLI's JSON."""

from __future__ import annotations

import doctest
import importlib
import inspect
import json
import os
import pkgutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

import apo_kb
from apo_kb.cli import EVALUATOR_NAMES, RULE_SET_NAMES
from tests.conftest import CONFIGURATIONS, ROOT, run_cli

PEG_COPY = """schema_version: 1
kind: task-instance
entries:
  - id: my_peg
    task_model: insert_round_peg
    scene: peg_cell
    sensor: lrf
    bindings: [{slot: peg, object: peg}, {slot: hole, object: hole_block}]
    dimensions: {radius_mm: 5, hole_radius_mm: 5.05, gripper_width_mm: 8, depth_mm: 15}
    clearance_mm: 0.05
    motion: {grasp: [0, 0, 40], approach: [0, 0, 5], depart: [0, 0, 80]}
    uncertainty: {object_position_sigma_mm: 0.08, robot_position_sigma_mm: 0.02}
"""


def test_the_python_api_page_runs_as_doctests() -> None:
    result = doctest.testfile(
        str(ROOT / "docs" / "python-api.md"),
        module_relative=False,
        optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
    )
    assert result.attempted >= 10 and result.failed == 0


def test_plan_to_dict_is_the_cli_json() -> None:
    kb = apo_kb.load_catalog()
    for scratch in (False, True):
        strategy = apo_kb.plan(kb, "block_along_wall_w20", scratch=scratch)
        argv = ["plan", "block_along_wall_w20", "--format", "json"] + ["--scratch"] * scratch
        code, out = run_cli(*argv)
        assert code == 0
        assert json.loads(out) == json.loads(json.dumps(strategy.to_dict()))


def test_simulate_to_dict_is_the_cli_json() -> None:
    kb = apo_kb.load_catalog()
    sim = apo_kb.simulate(kb, apo_kb.plan(kb, "peg_in_hole_r5"), trials=4, seed=2)
    code, out = run_cli(
        "simulate", "peg_in_hole_r5", "--trials", "4", "--seed", "2", "--candidates", "1",
        "--format", "json",
    )  # fmt: skip
    assert code == 0
    expected = {"seed": 2, "trials": 4, "instances": [sim.to_dict()]}
    assert json.loads(out) == json.loads(json.dumps(expected))


def test_a_scratch_strategy_can_be_simulated() -> None:
    kb = apo_kb.load_catalog()
    strategy = apo_kb.plan(kb, "peg_in_hole_r5", scratch=True)
    assert strategy.features_from == "scratch" and strategy.chosen is not None
    sim = apo_kb.simulate(kb, strategy, trials=3)
    assert sim.outcomes[0].trials == 3
    assert sim.outcomes[0].predicted == strategy.chosen.probability


def test_analyse_and_classify_to_dict_are_the_cli_json() -> None:
    free, hole = CONFIGURATIONS / "peg_free.yaml", CONFIGURATIONS / "peg_in_round_hole.yaml"
    code, out = run_cli("analyse", str(hole), "--format", "json")
    assert json.loads(out) == {"path": str(hole), **apo_kb.analyse(hole).to_dict()}
    code, out = run_cli("classify", str(free), str(hole), "--format", "json")
    assert code == 0 and json.loads(out) == apo_kb.classify(free, hole).to_dict()
    # analyses and models are accepted as well as files
    by_analysis = apo_kb.classify(apo_kb.analyse(free), apo_kb.analyse(hole))
    assert by_analysis.to_dict() == apo_kb.classify(free, hole).to_dict()


def test_bad_input_raises_one_error_with_every_diagnostic(tmp_path: Path) -> None:
    bad = ROOT / "tests" / "cases" / "invalid" / "zero_normal.yaml"
    with pytest.raises(apo_kb.InvalidInputError) as caught:
        apo_kb.analyse(bad)
    assert isinstance(caught.value, apo_kb.ApoKbError)
    assert [d.code for d in caught.value.diagnostics] == ["geometry/zero-vector"]
    with pytest.raises(apo_kb.ApoKbError, match="no task-instance has id 'nosuch'"):
        apo_kb.plan(apo_kb.load_catalog(), "nosuch")
    with pytest.raises(apo_kb.ApoKbError, match="nothing to load"):
        apo_kb.load_catalog(bundled=False)


def test_validate_is_what_the_cli_reports(tmp_path: Path) -> None:
    mine = tmp_path / "mine.yaml"
    mine.write_text(PEG_COPY.replace("sensor: lrf", "sensor: lfr"))
    kb = apo_kb.load_catalog(mine)
    code, out = run_cli("validate", str(mine), "--format", "json")
    assert code == 1
    assert json.loads(out)["diagnostics"] == [d.to_dict() for d in kb.validate(only=[mine])]
    assert [d.code for d in kb.validate()] == ["ref/unknown"]


def test_user_catalogues_are_added_to_the_bundled_one(tmp_path: Path) -> None:
    (tmp_path / "mine.yaml").write_text(PEG_COPY)
    kb = apo_kb.load_catalog(tmp_path)
    assert kb.validate() == []
    assert "my_peg" in kb.instances and "peg_in_hole_r5" in kb.instances
    alone = apo_kb.load_catalog(tmp_path, bundled=False)
    assert sorted(alone.instances) == ["my_peg"]
    assert {d.code for d in alone.validate()} == {"ref/unknown"}


def test_plan_with_another_sensor_of_the_catalogue(tmp_path: Path) -> None:
    kb = apo_kb.load_catalog()
    with pytest.raises(apo_kb.ApoKbError, match="no sensor has id 'lfr'; did you mean 'lrf'"):
        apo_kb.plan(kb, "peg_in_hole_r5", sensor="lfr")
    same = apo_kb.plan(kb, "peg_in_hole_r5", sensor="lrf")
    assert same.to_dict() == apo_kb.plan(kb, "peg_in_hole_r5").to_dict()


def test_every_exception_of_the_package_derives_from_the_one_base() -> None:
    found = []
    for info in pkgutil.walk_packages(apo_kb.__path__, "apo_kb."):
        module = importlib.import_module(info.name)
        for _, cls in inspect.getmembers(module, inspect.isclass):
            error = issubclass(cls, Exception) and not issubclass(cls, Warning)
            if error and cls.__module__ == info.name:
                found.append(cls)
    assert len(found) >= 8
    assert all(issubclass(cls, apo_kb.ApoKbError) for cls in found), found


def test_loading_and_validating_do_not_import_the_geometry_stack() -> None:
    code = (
        "import sys, apo_kb\n"
        "assert apo_kb.load_catalog().validate() == []\n"
        "import apo_kb.cli\n"
        "print(sorted(m for m in ('trimesh', 'scipy', 'fcl', 'embreex') if m in sys.modules))\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "[]"


def test_the_cli_choice_lists_match_the_library() -> None:
    from apo_kb.planning.evaluation import EVALUATORS
    from apo_kb.transitions.enumerate import RULE_SETS

    assert sorted(EVALUATORS) == list(EVALUATOR_NAMES)
    assert sorted(RULE_SETS) == list(RULE_SET_NAMES)


def test_worker_processes_build_no_ray_casters(monkeypatch: pytest.MonkeyPatch) -> None:
    """Embree builds with TBB threads, which a forked worker cannot use safely (it can hang):
    everything a worker casts rays at is built before the workers fork."""
    from apo_kb.sensor_geometry.scene import RayCaster

    parent, original = os.getpid(), RayCaster.__init__

    def made_here_only(self: RayCaster, *args: Any, **kwargs: Any) -> None:
        if os.getpid() != parent:
            raise RuntimeError("a worker process built a ray caster")
        original(self, *args, **kwargs)

    monkeypatch.setattr(RayCaster, "__init__", made_here_only)
    kb = apo_kb.load_catalog()
    ids = sorted(kb.instances)
    for scratch in (False, True):
        results = apo_kb.plan_all(kb, ids, jobs=2, scratch=scratch)
        assert len(results) == len(ids)
    strategy = apo_kb.plan(kb, "block_into_hole_w20")
    simulation = apo_kb.simulate(kb, strategy, trials=6, candidates=2, jobs=2)
    assert simulation.to_dict()
