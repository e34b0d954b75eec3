"""The reporters of validate: text, json, GitHub workflow commands and SARIF 2.1.0."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest

from apo_kb.diagnostics import CODES, Diagnostic
from apo_kb.reporters import REPORTERS, Report, sarif_log
from tests.conftest import run_cli
from tests.test_api import PEG_COPY

TYPO = PEG_COPY.replace("  - id: my_peg\n", "  - id: my_peg\n    titel: my peg\n")
"""A task instance with a typo on line 5 (``titel``)."""

HAND_BUILT = [
    Diagnostic("cat/a,b.yaml", 3, 5, "error", "ref/unknown", "no sensor 'x:y'\nnext 100%", "/s"),
    Diagnostic("cat/b.yaml", 0, 0, "error", "io/unreadable", "cannot read the file", ""),
    Diagnostic("/abs/c.yaml", 7, 0, "warning", "schema/invalid", "odd", "/entries/0"),
]

# The parts of the SARIF 2.1.0 schema (OASIS, sarif-schema-2.1.0.json) that a log of this
# kind must satisfy: that schema is not in the package lists here, so its required
# properties and value constraints for the objects used are restated.
SARIF_REQUIRED = {
    "type": "object",
    "required": ["version", "runs"],
    "properties": {
        "version": {"const": "2.1.0"},
        "runs": {
            "type": "array",
            "items": {
                "type": "object",
                "required": ["tool"],
                "properties": {
                    "tool": {
                        "type": "object",
                        "required": ["driver"],
                        "properties": {
                            "driver": {
                                "type": "object",
                                "required": ["name"],
                                "properties": {
                                    "name": {"type": "string"},
                                    "rules": {
                                        "type": "array",
                                        "items": {"type": "object", "required": ["id"]},
                                    },
                                },
                            }
                        },
                    },
                    "results": {
                        "type": "array",
                        "items": {
                            "type": "object",
                            "required": ["message"],
                            "properties": {
                                "message": {"type": "object", "required": ["text"]},
                                "level": {"enum": ["none", "note", "warning", "error"]},
                                "ruleIndex": {"type": "integer", "minimum": 0},
                                "locations": {
                                    "type": "array",
                                    "items": {
                                        "type": "object",
                                        "properties": {
                                            "physicalLocation": {
                                                "type": "object",
                                                "properties": {
                                                    "region": {
                                                        "type": "object",
                                                        "properties": {
                                                            "startLine": {
                                                                "type": "integer",
                                                                "minimum": 1,
                                                            },
                                                            "startColumn": {
                                                                "type": "integer",
                                                                "minimum": 1,
                                                            },
                                                        },
                                                    }
                                                },
                                            }
                                        },
                                    },
                                },
                            },
                        },
                    },
                },
            },
        },
    },
}


def test_github_commands_escape_what_the_syntax_reserves() -> None:
    lines = REPORTERS["github"](HAND_BUILT, Report(["cat"], 2)).splitlines()
    assert lines == [
        "::error file=cat/a%2Cb.yaml,line=3,col=5,title=ref/unknown::"
        "no sensor 'x:y'%0Anext 100%25 [/s]",
        "::error file=cat/b.yaml,title=io/unreadable::cannot read the file",
        "::warning file=/abs/c.yaml,line=7,col=1,title=schema/invalid::odd [/entries/0]",
    ]


def test_sarif_has_what_the_format_requires() -> None:
    log = sarif_log(HAND_BUILT)
    jsonschema.validate(log, SARIF_REQUIRED)
    run = log["runs"][0]
    rules = run["tool"]["driver"]["rules"]
    assert [r["id"] for r in rules] == ["io/unreadable", "ref/unknown", "schema/invalid"]
    assert all(r["shortDescription"]["text"] == CODES[r["id"]] for r in rules)
    for result, d in zip(run["results"], HAND_BUILT, strict=True):
        assert rules[result["ruleIndex"]]["id"] == result["ruleId"] == d.code
        assert result["level"] == d.severity
    first, second, third = (r["locations"][0]["physicalLocation"] for r in run["results"])
    assert first == {
        "artifactLocation": {"uri": "cat/a,b.yaml"},
        "region": {"startLine": 3, "startColumn": 5},
    }
    assert "region" not in second  # the whole file
    assert third["artifactLocation"]["uri"] == "file:///abs/c.yaml"
    assert run["results"][0]["properties"] == {"jsonPointer": "/s"}


def test_an_empty_report_is_a_valid_log_and_no_github_output() -> None:
    jsonschema.validate(sarif_log([]), SARIF_REQUIRED)
    assert REPORTERS["github"]([], Report([], 0)) == ""


@pytest.mark.parametrize("fmt", ["github", "sarif"])
def test_the_formats_through_the_real_cli(
    fmt: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("my-instance.yaml").write_text(TYPO)
    code, out = run_cli("validate", "my-instance.yaml", "--format", fmt)
    assert code == 1
    if fmt == "github":
        assert out.splitlines()[0].startswith(
            "::error file=my-instance.yaml,line=5,col=5,title=schema/extra-forbidden::"
        )
    else:
        log = json.loads(out)
        jsonschema.validate(log, SARIF_REQUIRED)
        results = log["runs"][0]["results"]
        assert {r["ruleId"] for r in results} >= {"schema/extra-forbidden"}
        typo = next(r for r in results if r["ruleId"] == "schema/extra-forbidden")
        assert typo["locations"][0]["physicalLocation"] == {
            "artifactLocation": {"uri": "my-instance.yaml"},
            "region": {"startLine": 5, "startColumn": 5},
        }
    Path("my-instance.yaml").write_text(TYPO.replace("    titel: my peg\n", ""))
    code, out = run_cli("validate", "my-instance.yaml", "--format", fmt)
    assert code == 0
    assert out == "" if fmt == "github" else json.loads(out)["runs"][0]["results"] == []
