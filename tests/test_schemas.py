"""JSON Schemas: committed, byte-stable, editor-friendly, and in agreement with pydantic."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from jsonschema import Draft202012Validator

from apo_kb.kb import FILE_KINDS
from apo_kb.models.validation import validate_document
from apo_kb.schemas import check_schemas, schema_text, write_schemas
from apo_kb.source import load_file
from tests.conftest import CASES, CATALOG, ROOT

SCHEMAS = ROOT / "schemas"


def test_committed_schemas_match_the_models() -> None:
    assert check_schemas(SCHEMAS) == []


def test_export_is_byte_stable(tmp_path: Path) -> None:
    write_schemas(tmp_path)
    first = {p: p.read_bytes() for p in tmp_path.rglob("*.json")}
    assert write_schemas(tmp_path) == []
    assert {p: p.read_bytes() for p in tmp_path.rglob("*.json")} == first


def test_check_reports_drift(tmp_path: Path) -> None:
    write_schemas(tmp_path)
    target = tmp_path / "sensor" / "v1.json"
    target.write_text(target.read_text().replace("Sensor", "Sensr"))
    assert check_schemas(tmp_path) == [target]


@pytest.mark.parametrize("kind", sorted(FILE_KINDS))
def test_schemas_are_valid_and_editor_friendly(kind: str) -> None:
    schema = json.loads(schema_text(kind))
    Draft202012Validator.check_schema(schema)
    assert schema["$id"] == f"urn:apo-kb:schemas:{kind}:v1"
    assert "prefixItems" not in schema_text(kind)


def test_every_catalogue_file_names_its_schema() -> None:
    for path in CATALOG.rglob("*.yaml"):
        first = path.read_text().splitlines()[0]
        kind = load_file(path).data["kind"]
        depth = len(path.relative_to(ROOT).parts) - 1
        assert first == f"# yaml-language-server: $schema={'../' * depth}schemas/{kind}/v1.json"
        assert (path.parent / ("../" * depth) / "schemas" / kind / "v1.json").resolve().is_file()


def _corpus() -> list[Path]:
    paths = list(CATALOG.rglob("*.yaml"))
    for folder in ("valid", "invalid", "invalid-catalog"):
        paths += sorted((CASES / folder).rglob("*.yaml"))
    return paths


STRUCTURAL = (
    "schema/missing",
    "schema/extra-forbidden",
    "schema/type",
    "schema/too-short",
    "schema/too-long",
    "schema/literal",
    "schema/range",
    "schema/pattern",
    "schema/unknown-kind",
    "schema/version",
)


@pytest.mark.parametrize("path", _corpus(), ids=lambda p: str(p.relative_to(ROOT)))
def test_pydantic_and_json_schema_agree(path: Path) -> None:
    document = load_file(path)
    if document.diagnostics or not isinstance(document.data, dict):
        pytest.skip("not a YAML mapping: no structural verdict")
    kind = document.data.get("kind")
    if kind not in FILE_KINDS:
        pytest.skip("unknown kind: no schema to compare")
    _, problems = validate_document(document, FILE_KINDS[kind])
    codes = {p.code for p in problems}
    if codes - set(STRUCTURAL):
        pytest.skip(f"not a structural case: {sorted(codes - set(STRUCTURAL))}")
    validator = Draft202012Validator(json.loads(schema_text(kind)))
    assert validator.is_valid(document.data) == (not problems), [str(p) for p in problems]
