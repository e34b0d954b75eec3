"""Shared fixtures: paths of the bundled catalogue and of the test data."""

from __future__ import annotations

import dataclasses
import io
from pathlib import Path

import pytest

from apo_kb.cli import main
from apo_kb.kb import KnowledgeBase

ROOT = Path(__file__).resolve().parent.parent
CATALOG = ROOT / "catalog"
CONFIGURATIONS = CATALOG / "configurations"
CASES = Path(__file__).resolve().parent / "cases"


def with_laser_limit(kb: KnowledgeBase, limit_deg: float) -> KnowledgeBase:
    """``kb`` with its laser's incidence limit (``range.max_incidence_deg``) at
    ``limit_deg``."""
    entry = kb.sensors["lrf"]
    laser = entry.value
    steep = laser.model_copy(
        update={"range": laser.range.model_copy(update={"max_incidence_deg": limit_deg})}
    )
    kb.sensors["lrf"] = dataclasses.replace(entry, value=steep)
    return kb


def run_cli(*argv: str) -> tuple[int, str]:
    """Run ``apo-kb`` in-process; return (exit code, stdout)."""
    out = io.StringIO()
    code = main(list(argv), out)
    return code, out.getvalue()


@pytest.fixture
def cli() -> object:
    return run_cli


def pytest_terminal_summary(terminalreporter: object) -> None:
    """Say loudly when the browser test did not run."""
    skipped = terminalreporter.stats.get("skipped", [])  # type: ignore[attr-defined]
    if any("BROWSER TEST SKIPPED" in str(getattr(r, "longrepr", "")) for r in skipped):
        bar = "!" * 78
        terminalreporter.write_line(bar, red=True, bold=True)  # type: ignore[attr-defined]
        terminalreporter.write_line(  # type: ignore[attr-defined]
            "THE BROWSER TEST WAS SKIPPED: chromium is not installed. Run tools/ensure-browser.sh",
            red=True,
            bold=True,
        )
        terminalreporter.write_line(bar, red=True, bold=True)  # type: ignore[attr-defined]
