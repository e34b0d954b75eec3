"""Reporters of diagnostics: one function per ``validate --format``, apart from the checks.

* ``text``: one ``path:line:col: severity code: message [pointer]`` line each;
* ``json``: one record (``paths``, ``files``, ``diagnostics``);
* ``github``: GitHub Actions workflow commands (``::error file=…,line=…,col=…::…``), which
  a workflow turns into annotations on the lines of a pull request;
* ``sarif``: a SARIF 2.1.0 log, for code-scanning services and editors.

Each takes the diagnostics and the validation's context and returns the text to print.

Example:
    >>> d = Diagnostic("c/a.yaml", 3, 5, "error", "ref/unknown", "no sensor has id 'x'", "/s")
    >>> print(REPORTERS["github"]([d], Report(["c"], 1)))
    ::error file=c/a.yaml,line=3,col=5,title=ref/unknown::no sensor has id 'x' [/s]
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from apo_kb import __version__
from apo_kb.diagnostics import CODES, Diagnostic

__all__ = ["REPORTERS", "Report", "sarif_log"]


@dataclass(frozen=True)
class Report:
    """What was validated, for the reporters that say so."""

    paths: list[str]
    """The catalogue paths loaded, as named."""

    files: int
    """How many files were read."""


def _text(diagnostics: Sequence[Diagnostic], report: Report) -> str:
    return "\n".join(str(d) for d in diagnostics)  # str(d) escapes control characters


def _json(diagnostics: Sequence[Diagnostic], report: Report) -> str:
    record = {
        "paths": report.paths,
        "files": report.files,
        "diagnostics": [d.to_dict() for d in diagnostics],
    }
    return json.dumps(record)


def _escape_data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_property(text: str) -> str:
    return _escape_data(text).replace(":", "%3A").replace(",", "%2C")


def _github(diagnostics: Sequence[Diagnostic], report: Report) -> str:
    lines = []
    for d in diagnostics:
        where = [f"file={_escape_property(d.path)}"]
        if d.line > 0:
            where += [f"line={d.line}", f"col={max(d.column, 1)}"]
        where.append(f"title={_escape_property(d.code)}")
        message = d.message + (f" [{d.pointer}]" if d.pointer else "")
        lines.append(f"::{d.severity} {','.join(where)}::{_escape_data(message)}")
    return "\n".join(lines)


def _uri(path: str) -> str:
    p = Path(path)
    return p.as_uri() if p.is_absolute() else p.as_posix()


def sarif_log(diagnostics: Sequence[Diagnostic]) -> dict[str, Any]:
    """A SARIF 2.1.0 log of one run of ``apo-kb validate``: one result per diagnostic, one
    rule per code used (with its meaning, and where ``docs/errors.md`` explains it)."""
    codes = sorted({d.code for d in diagnostics})
    index = {code: i for i, code in enumerate(codes)}
    rules = [
        {
            "id": code,
            "shortDescription": {"text": CODES[code]},
            "help": {"text": f"{CODES[code]}; see docs/errors.md, section {code}"},
        }
        for code in codes
    ]
    results = []
    for d in diagnostics:
        location: dict[str, Any] = {"artifactLocation": {"uri": _uri(d.path)}}
        if d.line > 0:
            location["region"] = {"startLine": d.line, "startColumn": max(d.column, 1)}
        result: dict[str, Any] = {
            "ruleId": d.code,
            "ruleIndex": index[d.code],
            "level": d.severity,
            "message": {"text": d.message},
            "locations": [{"physicalLocation": location}],
        }
        if d.pointer:
            result["properties"] = {"jsonPointer": d.pointer}
        results.append(result)
    driver = {
        "name": "apo-kb",
        "version": __version__,
        "rules": rules,
    }
    return {
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{"tool": {"driver": driver}, "results": results}],
    }


def _sarif(diagnostics: Sequence[Diagnostic], report: Report) -> str:
    return json.dumps(sarif_log(diagnostics), indent=1)


REPORTERS: dict[str, Callable[[Sequence[Diagnostic], Report], str]] = {
    "text": _text,
    "json": _json,
    "github": _github,
    "sarif": _sarif,
}
"""Format name → reporter."""
