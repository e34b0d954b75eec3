"""Start-up of ``apo-kb validate FILE``, as a pre-commit hook runs it, against importing
numpy, pydantic and yaml (the least any run of it needs), alternately in the same run.

Each measurement is a new process, timed from outside.  A third command, ``apo-kb
plan peg_in_hole_r5``, shows what importing the geometry stack adds when it is needed.

    python benchmarks/bench_startup.py            # --repeats N (default 15)
    git worktree add /tmp/base 89d959f            # optionally, an older checkout too:
    python benchmarks/bench_startup.py --base /tmp/base

The checkout's own bytecode is compiled first, as installing a wheel does (this machine
sets PYTHONDONTWRITEBYTECODE, so an editable checkout would otherwise compile its modules
on every start).
"""

from __future__ import annotations

import argparse
import compileall
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

COMMANDS = {
    "import numpy, pydantic, yaml": [sys.executable, "-c", "import numpy, pydantic, yaml"],
    "apo-kb validate catalog/tasks/task-models.yaml": [
        sys.executable, "-m", "apo_kb.cli", "validate", "catalog/tasks/task-models.yaml",
    ],
    "apo-kb plan peg_in_hole_r5": [sys.executable, "-m", "apo_kb.cli", "plan", "peg_in_hole_r5"],
}  # fmt: skip


def _seconds(argv: list[str], cwd: Path) -> float:
    start = time.perf_counter()
    subprocess.run(argv, cwd=cwd, capture_output=True)  # findings exit 1: timed all the same
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--base", type=Path, help="also time this checkout's validate")
    args = parser.parse_args()
    commands = {name: (argv, ROOT) for name, argv in COMMANDS.items()}
    compileall.compile_dir(ROOT / "apo_kb", quiet=1)
    if args.base:
        compileall.compile_dir(args.base / "apo_kb", quiet=1)
        argv = COMMANDS["apo-kb validate catalog/tasks/task-models.yaml"]
        commands[f"the same, at {args.base}"] = (argv, args.base.resolve())  # its apo_kb
    times: dict[str, list[float]] = {name: [] for name in commands}
    for argv, cwd in commands.values():  # warm the file cache once
        _seconds(argv, cwd)
    for _ in range(args.repeats):
        for name, (argv, cwd) in commands.items():
            times[name].append(_seconds(argv, cwd))
    base = statistics.median(times["import numpy, pydantic, yaml"])
    print(f"{'command':<52} {'median s':>9} {'min s':>7} {'ratio':>6}")
    for name, values in times.items():
        median = statistics.median(values)
        print(f"{name:<52} {median:9.3f} {min(values):7.3f} {median / base:6.2f}")


if __name__ == "__main__":
    main()
