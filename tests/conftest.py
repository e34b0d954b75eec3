"""Shared fixtures: paths of the bundled catalogue and of the test data."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from apo_kb.cli import main

ROOT = Path(__file__).resolve().parent.parent
CATALOG = ROOT / "catalog"
CONFIGURATIONS = CATALOG / "configurations"
CASES = Path(__file__).resolve().parent / "cases"


def run_cli(*argv: str) -> tuple[int, str]:
    """Run ``apo-kb`` in-process; return (exit code, stdout)."""
    out = io.StringIO()
    code = main(list(argv), out)
    return code, out.getvalue()


@pytest.fixture
def cli() -> object:
    return run_cli
