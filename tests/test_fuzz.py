"""Hypothesis-driven fuzzing of the CLI with random mutations of the bundled catalogue.

A mutation scales a number (a plausible edit), or replaces, deletes or adds values anywhere
in one catalogue file (numbers at the edges of float64, NaN, wrong types, control
characters, deep lists, unknown keys).  For
every mutated catalogue ``apo-kb validate`` must exit 0 or 1 with diagnostics and no
traceback, change no file, stay within its time budget, and keep the process's peak
memory bounded; and a catalogue that validates must plan without a traceback (what
validates, plans).  The budget is fixed (:data:`EXAMPLES` examples, :data:`DEADLINE_MS`
each), and derandomised so that CI runs the same examples every time.
"""

from __future__ import annotations

import contextlib
import copy
import io
import resource
import shutil
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from apo_kb.cli import main
from apo_kb.source import load_file
from tests.conftest import CATALOG

EXAMPLES = 100
"""Mutated catalogues per run."""

DEADLINE_MS = 20_000
"""Time budget of one example (validate, and plan when it validates)."""

MEMORY_GROWTH_KIB = 1_500_000
"""Most the process's peak resident memory may grow over the whole fuzzing run."""

FILES = sorted(p.relative_to(CATALOG) for p in CATALOG.rglob("*.yaml"))

HOSTILE = st.sampled_from(
    [
        0,
        -1,
        1e300,
        -1e300,
        1e-300,
        float("nan"),
        float("inf"),
        2**70,
        "",
        "x" * 2000,
        "\x1b[2J\n",
        "1 / (r - r)",
        None,
        True,
        [],
        {},
        [[[[[[1]]]]]],
        {"unknown_key": 1},
    ]
)


def _paths(data: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    found = [prefix]
    if isinstance(data, dict):
        for key, value in data.items():
            found += _paths(value, (*prefix, key))
    elif isinstance(data, list):
        for index, value in enumerate(data):
            found += _paths(value, (*prefix, index))
    return found


def _at(data: Any, path: tuple[Any, ...]) -> Any:
    for part in path:
        data = data[part]
    return data


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


@st.composite
def mutated(draw: st.DrawFn) -> tuple[Path, str]:
    """One catalogue file with one to three mutations, as YAML text."""
    relative = draw(st.sampled_from(FILES))
    # apo_kb's own YAML 1.2 loader: PyYAML's safe_load would read the key `on:` as True
    data = copy.deepcopy(load_file(CATALOG / relative).data)
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(data) if p]
        if not paths:
            break
        numbers = [p for p in paths if _is_number(_at(data, p))]
        if numbers and draw(st.booleans()):  # a plausible edit of a number: reaches planning
            path = draw(st.sampled_from(numbers))
            parent = _at(data, path[:-1])
            factor = draw(st.sampled_from([0.5, 0.9, 1.1, 2, 10, 1000, -1]))
            parent[path[-1]] = parent[path[-1]] * factor
            continue
        path = draw(st.sampled_from(paths))
        parent = _at(data, path[:-1])
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if action == "replace":
            parent[path[-1]] = draw(HOSTILE)
        elif action == "delete":
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[draw(st.sampled_from(["nosuch", "id", "\x07"]))] = draw(HOSTILE)
        else:
            parent.append(draw(HOSTILE))
    return relative, yaml.safe_dump(data, allow_unicode=False)


def _run(argv: list[str]) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(argv, out)
    return code, out.getvalue() + err.getvalue()


def _snapshot(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()
    }


_START_KIB = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


@settings(
    max_examples=EXAMPLES,
    deadline=DEADLINE_MS,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(case=mutated())
def test_a_mutated_catalogue_gets_diagnostics_never_a_crash(
    case: tuple[Path, str], tmp_path_factory: Any
) -> None:
    relative, text = case
    root = tmp_path_factory.mktemp("fuzz")
    catalog = root / "cat"
    shutil.copytree(CATALOG, catalog)
    (catalog / relative).write_text(text, encoding="utf-8")
    before = _snapshot(root)
    code, output = _run(["validate", "--no-bundled", str(catalog)])
    assert "Traceback" not in output and "internal error" not in output, output
    assert code in (0, 1), output
    if code == 0:  # what validates, plans
        code, output = _run(["plan", "--catalog", str(catalog)])
        assert "Traceback" not in output and "internal error" not in output, output
        assert code in (0, 1), output
    assert _snapshot(root) == before
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - _START_KIB
    assert grown < MEMORY_GROWTH_KIB, f"peak memory grew by {grown} KiB"
