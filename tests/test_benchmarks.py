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
