"""JSON Schemas of the file kinds, generated from the pydantic models.

``apo-kb schema export`` writes ``schemas/<kind>/v1.json``; ``--check`` compares
instead and reports drift.  The output is byte-stable (sorted keys, two-space
indent, a final newline) so that a diff means a model changed.  Tuples are
never used in the models, so the schemas have no ``prefixItems``, which YAML
editors handle poorly.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from apo_kb.kb import FILE_KINDS, package_folder
from apo_kb.outputs import FileOutput, Inputs, OutputError

__all__ = [
    "SCHEMA_VERSION",
    "check_schemas",
    "default_schema_dir",
    "schema_for",
    "schema_text",
    "write_schemas",
]

SCHEMA_VERSION = 1
"""The file-format version the schemas describe."""


def default_schema_dir() -> Path:
    """The bundled schemas (package data ``apo_kb/schemas``; in a source checkout a link
    to the top-level ``schemas/``, which the catalogue's files name in their
    ``yaml-language-server`` comments)."""
    return package_folder("schemas")


def schema_for(kind: str) -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of one file kind, with its ``$id``."""
    schema = FILE_KINDS[kind].model_json_schema(mode="validation")
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": f"urn:apo-kb:schemas:{kind}:v{SCHEMA_VERSION}",
        **schema,
    }


def schema_text(kind: str) -> str:
    """The schema as the exact text that is committed."""
    return json.dumps(schema_for(kind), indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def _path(folder: Path, kind: str) -> Path:
    return folder / kind / f"v{SCHEMA_VERSION}.json"


def write_schemas(folder: Path) -> list[Path]:
    """Write every schema under ``folder``; return the files whose content changed.

    Each file is written atomically (:class:`~apo_kb.outputs.FileOutput`).

    Raises:
        OutputError: when a folder cannot be made or a file cannot be written (``folder``
            is a file, a read-only place); files written before stay whole.
    """
    changed = []
    for kind in sorted(FILE_KINDS):
        path = _path(folder, kind)
        text = schema_text(kind)
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as error:
                raise OutputError.cannot_write(path.parent, error) from error
            FileOutput.open(path, Inputs()).commit(text)
            changed.append(path)
    return changed


def check_schemas(folder: Path) -> list[Path]:
    """Files under ``folder`` that are missing or differ from the models (nothing is written)."""
    return [
        _path(folder, kind)
        for kind in sorted(FILE_KINDS)
        if not _path(folder, kind).is_file()
        or _path(folder, kind).read_text(encoding="utf-8") != schema_text(kind)
    ]
