"""Every number a user acts on is pinned: the JSON of ``plan`` and ``simulate``.

For each bundled operation, ``apo-kb plan OP --format json`` (through its template and
``--scratch``) and ``apo-kb simulate OP --trials 20 --format json`` must give exactly the
text under ``tests/snapshots/``. Changing any term of a model (a probability, a pose, a
rejection) therefore fails here until the new output is reviewed and the snapshots are
rewritten on purpose with ``APO_KB_UPDATE_SNAPSHOTS=1 python -m pytest tests/test_snapshots.py``;
the diff of the snapshot files is then the review.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from apo_kb.kb import default_catalog, read_catalog
from tests.conftest import ROOT, run_cli

SNAPSHOTS = ROOT / "tests" / "snapshots"
OPERATIONS = sorted(read_catalog(default_catalog()).instances)
UPDATE = os.environ.get("APO_KB_UPDATE_SNAPSHOTS") == "1"


def _check(path: Path, text: str) -> None:
    if UPDATE:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    assert path.is_file(), f"no snapshot {path}; run with APO_KB_UPDATE_SNAPSHOTS=1"
    assert text == path.read_text(encoding="utf-8"), f"{path.name} changed: review the diff"


@pytest.mark.parametrize("operation", OPERATIONS)
@pytest.mark.parametrize("how", ["template", "scratch"])
def test_plan_json_is_pinned(operation: str, how: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    extra = ["--scratch"] if how == "scratch" else []
    code, out = run_cli("plan", operation, "--format", "json", *extra)
    assert code in (0, 1)
    _check(SNAPSHOTS / f"plan-{how}" / f"{operation}.json", out)


@pytest.mark.parametrize("operation", OPERATIONS)
def test_simulate_json_is_pinned(operation: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    code, out = run_cli("simulate", operation, "--trials", "20", "--format", "json")
    assert code == 0
    _check(SNAPSHOTS / "simulate" / f"{operation}.json", out)


def test_every_operation_is_pinned() -> None:
    assert len(OPERATIONS) >= 6
    for folder in ("plan-template", "plan-scratch", "simulate"):
        pinned = sorted(p.stem for p in (SNAPSHOTS / folder).glob("*.json"))
        assert pinned == OPERATIONS, folder
