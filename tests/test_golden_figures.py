"""The paper's figures as golden transitions, run through the real CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from apo_kb.tolerance import TOL
from tests.conftest import CONFIGURATIONS, ROOT, run_cli

GOLDEN = yaml.safe_load((ROOT / "tests" / "golden" / "paper_figures.yaml").read_text())


def _classify(initial: str, final: str) -> dict:
    code, out = run_cli(
        "classify",
        str(CONFIGURATIONS / f"{initial}.yaml"),
        str(CONFIGURATIONS / f"{final}.yaml"),
        "--format",
        "json",
    )
    assert code == 0, out
    return json.loads(out)


def _same_subspace(got: list[list[float]], expected: list[list[float]]) -> bool:
    a, b = np.array(got).reshape(-1, 3), np.array(expected, dtype=float).reshape(-1, 3)
    if len(a) != len(b):
        return False
    if len(a) == 0:
        return True
    b = b / np.linalg.norm(b, axis=1, keepdims=True)
    return bool(np.allclose(a.T @ a, b.T @ b, atol=TOL.zero))


@pytest.mark.parametrize("case", GOLDEN["fig3"], ids=lambda c: c["name"])
def test_fig3(case: dict) -> None:
    record = _classify(case["initial"], case["final"])
    assert [record["initial"]["triplet"], record["final"]["triplet"]] == case["triplets"]
    assert _same_subspace(record["observe"]["translation"], case["observe_translation"])


@pytest.mark.parametrize("case", GOLDEN["fig5"], ids=lambda c: f"group {c['group']}")
def test_fig5(case: dict) -> None:
    record = _classify(case["initial"], case["final"])
    assert [record["initial"]["sextuplet"], record["final"]["sextuplet"]] == case["sextuplets"]
    assert _same_subspace(record["observe"]["translation"], case["observe_translation"])
    assert record["observe"]["rotation"] is case["observe_rotation"]
    assert record["needs_vision"] is True
    assert record["group"] == case["group"]


def test_fig5_sextuplets_of_paper_figure_12() -> None:
    """Fig. 12 prints the screwdriver's final sextuplet as (2, 0, 1, 0, 0, 1)."""
    code, out = run_cli(
        "analyse", str(CONFIGURATIONS / "screwdriver_in_bolt_slot.yaml"), "--format", "json"
    )
    assert code == 0
    assert json.loads(out)["sextuplet"] == [2, 0, 1, 0, 0, 1]
