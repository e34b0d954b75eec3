"""Data-driven cases through the real CLI: tests/cases/valid and tests/cases/invalid.

Each invalid ``X.yaml`` has ``X.expected``, the exact diagnostics ``apo-kb analyse``
must print; each valid one has the sextuplet it must give.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from tests.conftest import CASES, ROOT, run_cli

INVALID = sorted((CASES / "invalid").glob("*.yaml"))
VALID = sorted((CASES / "valid").glob("*.yaml"))


def _relative(path: Path) -> str:
    return str(path.relative_to(ROOT))


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_invalid_case_gives_its_exact_diagnostics(
    path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(ROOT)
    before = path.read_bytes()
    code, out = run_cli("analyse", _relative(path))
    assert code == 1
    assert out == path.with_suffix(".expected").read_text()
    assert "Traceback" not in out
    assert path.read_bytes() == before  # a failing file is never touched


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_invalid_case_as_json(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    code, out = run_cli("analyse", _relative(path), "--format", "json")
    assert code == 1
    record = json.loads(out)
    texts = path.with_suffix(".expected").read_text().splitlines()
    assert len(record["diagnostics"]) == len(texts)
    for diagnostic, text in zip(record["diagnostics"], texts, strict=True):
        assert text.startswith(f"{diagnostic['path']}:{diagnostic['line']}:{diagnostic['column']}")
        assert f" {diagnostic['code']}: " in text


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.stem)
def test_valid_case(path: Path) -> None:
    expected = yaml.safe_load(path.with_suffix(".expected").read_text())
    code, out = run_cli("analyse", str(path), "--format", "json")
    assert code == 0
    assert json.loads(out)["sextuplet"] == expected["sextuplet"]


def test_corpus_is_large_enough() -> None:
    assert len(INVALID) >= 30
