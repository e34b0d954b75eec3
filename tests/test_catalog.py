"""The bundled catalogue validates; the engine's checks catch wrong catalogue data."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from apo_kb.kb import FILE_KINDS, read_catalog
from apo_kb.rules import RULES, check
from tests.conftest import CATALOG, run_cli


def test_bundled_catalogue_has_no_findings() -> None:
    kb = read_catalog(CATALOG)
    assert kb.diagnostics == []
    assert check(kb) == []
    assert len(kb.states) == 10


@pytest.fixture
def catalog_copy(tmp_path: Path) -> Path:
    target = tmp_path / "catalog"
    shutil.copytree(CATALOG, target)
    return target


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def test_a_wrong_triplet_is_caught(catalog_copy: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    states = catalog_copy / "states" / "contact-states.yaml"
    _edit(states, "triplet: [2, 1, 0]", "triplet: [2, 0, 1]")
    monkeypatch.chdir(catalog_copy.parent)
    code, out = run_cli("validate", "--no-bundled", "catalog")
    assert code == 1
    lines = out.splitlines()
    assert lines[0] == (
        "catalog/states/contact-states.yaml:14:14: error state/mismatch: the example gives "
        "triplet [2, 1, 0], not the declared [2, 0, 1] [/entries/1/triplet]"
    )
    assert any("state/duplicate" in line for line in lines)
    assert any("state/missing" in line and "[2, 1, 0]" in line for line in lines)


def test_a_wrong_region_is_caught(catalog_copy: Path) -> None:
    _edit(catalog_copy / "states" / "contact-states.yaml", "region: lune", "region: hemisphere")
    found = check(read_catalog(catalog_copy))
    assert [d.code for d in found] == ["state/mismatch"]
    assert "has region 'lune', not 'hemisphere'" in found[0].message


def test_an_unknown_example_reference_has_a_hint(catalog_copy: Path) -> None:
    _edit(
        catalog_copy / "reference" / "miura-ikeuchi.yaml",
        "example_final: gear_meshed",
        "example_final: gear_meshd",
    )
    found = check(read_catalog(catalog_copy))
    assert [d.code for d in found] == ["ref/unknown"]
    assert found[0].message.endswith("did you mean 'gear_meshed'?")
    assert found[0].pointer == "/entries/0/groups/4/example_final"


def test_a_wrong_fig5_example_is_caught(catalog_copy: Path) -> None:
    _edit(
        catalog_copy / "reference" / "miura-ikeuchi.yaml",
        "example_final: peg_in_round_hole",
        "example_final: block_in_rectangular_hole",
    )
    found = check(read_catalog(catalog_copy))
    assert "paper/group-mismatch" in [d.code for d in found]


def test_duplicate_ids_across_files(catalog_copy: Path) -> None:
    shutil.copy(
        catalog_copy / "configurations" / "peg_free.yaml",
        catalog_copy / "configurations" / "peg_free_copy.yaml",
    )
    kb = read_catalog(catalog_copy)
    assert [d.code for d in kb.diagnostics] == ["ref/duplicate-id"]


def test_every_rule_is_documented_and_uses_registered_codes() -> None:
    for registered in RULES.values():
        assert registered.doc, registered.id
        assert registered.codes


_KEYS = [
    "schema_version",
    "kind",
    "entries",
    "id",
    "sensor",
    "sensors",
    "feature",
    "measures",
    "task_models",
    "task_model",
    "transition",
    "initial",
    "final",
    "features",
    "parameters",
    "feasible_positions",
    "theta_deg",
    "min",
    "max",
    "objects",
    "shape",
    "type",
    "observe",
]
_LEAF = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-3, 60),
    st.floats(allow_nan=True),
    st.text(max_size=10),
    st.sampled_from(
        [
            "lrf",
            "straight_edge",
            "insert_round_peg",
            "peg_free",
            "r * 2",
            "asin(r)",
            "mesh",
            "box",
            "d",
            "1",
        ]
    ),
)
_TREE = st.recursive(
    _LEAF,
    lambda c: st.one_of(
        st.lists(c, max_size=3), st.dictionaries(st.sampled_from(_KEYS), c, max_size=5)
    ),
    max_leaves=25,
)


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.sampled_from(sorted(FILE_KINDS)), st.lists(_TREE, max_size=3))
def test_random_catalogue_files_never_raise(tmp_path: Path, kind: str, entries: list) -> None:
    path = tmp_path / "random.yaml"
    path.write_text(yaml.safe_dump({"schema_version": 1, "kind": kind, "entries": entries}))
    kb = read_catalog(CATALOG, path)
    check(kb)  # findings or not, never an exception


def test_a_file_named_twice_is_loaded_once() -> None:
    instances = CATALOG / "instances" / "task-instances.yaml"
    once, twice = read_catalog(CATALOG), read_catalog(CATALOG, instances.resolve())
    assert [d.code for d in twice.diagnostics] == [d.code for d in once.diagnostics]
    assert len(twice.documents) == len(once.documents)
