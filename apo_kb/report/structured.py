"""Machine-readable output: the JSON and YAML that ``apo-kb --format json|yaml`` prints
and ``-o`` writes.  Each result's ``to_dict()`` is its record; the functions here wrap
records the way the commands print them (issue 11, step 3).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from apo_kb.diagnostics import Diagnostic
    from apo_kb.sensing.outcome import Simulation

__all__ = [
    "FORMATS",
    "diagnostics_record",
    "plans_record",
    "simulations_record",
    "structured_text",
]

FORMATS = ("json", "yaml")
"""The machine-readable formats (``text`` is :mod:`apo_kb.report.text`)."""


def structured_text(record: Any, fmt: str, *, indent: int | None = None) -> str:
    """``record`` as JSON (``indent`` as :func:`json.dumps` takes it; None: one line, as
    JSON Lines) or as YAML (keys in their order)."""
    if fmt == "yaml":
        import yaml

        return str(yaml.safe_dump(record, sort_keys=False))
    return json.dumps(record, indent=indent)


def diagnostics_record(diagnostics: Sequence[Diagnostic], **context: Any) -> dict[str, Any]:
    """The record of a run that stopped at input problems: ``context`` (e.g. the path)
    and the diagnostics."""
    return {**context, "diagnostics": [d.to_dict() for d in diagnostics]}


def plans_record(records: list[dict[str, Any]]) -> dict[str, Any]:
    """What ``plan`` prints: one strategy's record alone, several under ``strategies``.
    A record is a :meth:`~apo_kb.planning.strategy.Strategy.to_dict` or, for a task
    instance that could not be planned, ``{"instance", "error"}``."""
    return records[0] if len(records) == 1 else {"strategies": records}


def simulations_record(seed: int, trials: int, simulations: Sequence[Simulation]) -> dict[str, Any]:
    """What ``simulate`` prints: the seed, the trials and each task instance's report."""
    return {"seed": seed, "trials": trials, "instances": [s.to_dict() for s in simulations]}
