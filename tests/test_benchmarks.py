"""Every benchmark script still imports against the package (a moved module breaks a
benchmark that no other test runs: bench_simulation.py imported apo_kb.planning.geometry
for a day after it had moved to apo_kb.sensor_geometry.scene)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT

SCRIPTS = sorted((ROOT / "benchmarks").glob("bench_*.py"))


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_a_benchmark_imports(script: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = importlib.util.spec_from_file_location(f"_bench_{script.stem}", script)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, spec.name, module)
    spec.loader.exec_module(module)  # runs its imports, not its main()
    assert callable(getattr(module, "main", None))


def test_the_scaling_benchmark_widens_the_template_and_counts_the_rays(tmp_path: Path) -> None:
    """bench_scaling.py's candidates curve: the wall template's azimuths widened give more
    candidates, and the rays a plan casts are counted and cast again for the bound."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import bench_scaling as bench
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    from apo_kb.planning.strategy import plan

    narrow = plan(bench._widened(tmp_path / "a", 0.0), bench.WALL)
    wide = bench._widened(tmp_path / "b", 15.0)
    assert len(narrow.candidates) == 3  # one azimuth, three elevations
    with bench.recorded_rays() as rays:
        s = plan(wide, bench.WALL, geometry=narrow.geometry)
    assert len(s.candidates) == 21
    count, seconds = bench.bound(rays)
    assert count > 0 and seconds > 0


def test_the_predictions_benchmark_tells_a_moved_prediction_from_a_moved_choice() -> None:
    """bench_predictions.py's comparison: a prediction that moves on the same candidates
    counts its change; another order of the candidates, or an operation planned on one
    side only, counts as reordered; two checkouts generating different operations are an
    error, not a silent comparison."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import bench_predictions as bench
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    base = [
        {"index": 0, "archetype": "peg", "candidates": [[40.0, 0.50], [50.0, 0.40]]},
        {"index": 1, "archetype": "peg", "candidates": [[40.0, 0.50], [50.0, 0.40]]},
        {"index": 2, "archetype": "wall", "candidates": [[30.0, 0.80]]},
        {"index": 3, "archetype": "wall", "unplanned": "no feasible pose"},
    ]
    head = [
        {"index": 0, "archetype": "peg", "candidates": [[40.0, 0.47], [50.0, 0.41]]},
        {"index": 1, "archetype": "peg", "candidates": [[50.0, 0.52], [40.0, 0.50]]},
        {"index": 2, "archetype": "wall", "candidates": [[30.0, 0.80]]},
        {"index": 3, "archetype": "wall", "candidates": [[30.0, 0.10]]},
    ]
    table = bench.differences(base, head)
    assert (table["peg"].operations, table["peg"].differ, table["peg"].reordered) == (2, [0, 1], 1)
    assert table["peg"].largest == pytest.approx(0.03)
    assert (table["wall"].differ, table["wall"].reordered, table["wall"].largest) == ([3], 1, 0.0)
    with pytest.raises(ValueError, match="different operations"):
        bench.differences(base[:1], [{**head[0], "archetype": "wall"}])


def test_the_predictions_benchmark_finds_a_checkout_equal_to_itself(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """bench_predictions.py end to end, this checkout against itself on the first two
    generated operations: both children plan them, and the plans agree (planning is
    deterministic)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import bench_predictions as bench
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    assert bench.main([str(ROOT), str(ROOT), "--seed", "1", "--operations", "2"]) == 0
    rows = capsys.readouterr().out.splitlines()[2:]
    assert len(rows) == 2  # operations 0 and 1 are of two task models
    assert all(row.split()[1:4] == ["1", "0", "0"] for row in rows), rows


def test_the_profile_benchmark_times_a_named_function_in_both_checkouts(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """bench_plan_profile.py end to end, this checkout against itself, one run each: the
    named function is found in the profile of both, and its median ratio is printed; a
    function the base never calls has no ratio."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import bench_plan_profile as bench
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    names = ["_shadows_beside", "no_such_function"]
    assert bench.main([str(ROOT), str(ROOT), "--functions", *names, "--runs", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    runs = [line for line in lines if line.startswith(("base", "head"))]
    assert len(runs) == 2
    assert all("_shadows_beside 0.000 s" not in line for line in runs)
    summary = next(line for line in lines if line.startswith("_shadows_beside: median"))
    assert summary.endswith("x)")
    missing = next(line for line in lines if line.startswith("no_such_function: median"))
    assert missing.endswith("(not in the base)")
