"""The docs keep up with the code: every diagnostic code, rule and command is documented."""

from __future__ import annotations

import re

from apo_kb.cli import _parser
from apo_kb.diagnostics import CODES
from apo_kb.rules import RULES
from tests.conftest import ROOT

DOCS = ROOT / "docs"


def test_every_diagnostic_code_is_documented() -> None:
    text = (DOCS / "errors.md").read_text()
    documented = set(re.findall(r"^### `([a-z]+/[a-z-]+)`", text, flags=re.M))
    assert documented == set(CODES)


def test_every_rule_is_documented() -> None:
    text = (DOCS / "errors.md").read_text()
    for rule_id in RULES:
        assert f"`{rule_id}`" in text


def test_every_command_is_documented() -> None:
    text = (DOCS / "cli.md").read_text()
    parser = _parser()
    commands = parser._subparsers._group_actions[0].choices  # type: ignore[union-attr]
    for name in commands:
        assert re.search(rf"^## `apo-kb {name}[` ]", text, flags=re.M), name
