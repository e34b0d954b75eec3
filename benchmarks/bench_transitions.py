"""The whole ``apo-kb transitions --extended --rich`` command, against importing what any
command needs (numpy, pydantic, yaml), and optionally against an older checkout, timed
alternately in the same run; the outputs of the checkouts are compared byte for byte.

Each measurement is a new process, timed from outside, running the checkout's
``apo_kb.cli.main`` as the installed ``apo-kb`` script does.

    python benchmarks/bench_transitions.py               # --repeats N (default 7)
    git worktree add /tmp/base 9c3419f                   # optionally, an older checkout:
    python benchmarks/bench_transitions.py --base /tmp/base

The checkouts' bytecode is compiled first, as installing a wheel does (see
bench_startup.py).  ``--also`` times other arguments too (e.g. ``--also --rules
stop-and-entry``).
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
COMMAND = ["transitions", "--extended", "--rich"]
CLI = (
    "import sys; sys.path.insert(0, sys.argv.pop(1)); from apo_kb.cli import main; sys.exit(main())"
)


def _run(checkout: Path | None, arguments: list[str]) -> tuple[float, bytes]:
    argv = [sys.executable, "-c", "import numpy, pydantic, yaml"]
    if checkout is not None:
        argv = [sys.executable, "-c", CLI, str(checkout), *arguments]
    start = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, cwd=checkout or ROOT)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{argv} failed:\n{done.stderr.decode()}")
    return seconds, done.stdout


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--base", type=Path, help="also time this checkout")
    parser.add_argument("--also", nargs=argparse.REMAINDER, default=[], help="more arguments")
    args = parser.parse_args()
    arguments = [*COMMAND, *args.also]
    checkouts: dict[str, Path | None] = {"import numpy, pydantic, yaml": None, "this": ROOT}
    if args.base:
        checkouts[f"base ({args.base})"] = args.base.resolve()
    for path in checkouts.values():
        if path is not None:
            compileall.compile_dir(path / "apo_kb", quiet=1)
    outputs = {name: _run(path, arguments)[1] for name, path in checkouts.items()}  # warm
    times: dict[str, list[float]] = {name: [] for name in checkouts}
    for _ in range(args.repeats):
        for name, path in checkouts.items():
            times[name].append(_run(path, arguments)[0])
    print(f"apo-kb {' '.join(arguments)}: medians of {args.repeats}, alternating")
    this = statistics.median(times["this"])
    for name, values in times.items():
        median = statistics.median(values)
        print(f"  {name:<40} {median:7.3f} s  (min {min(values):.3f})  {median / this:5.2f}x this")
    differ = [name for name, out in outputs.items() if checkouts[name] and out != outputs["this"]]
    print(f"  outputs differing from this checkout's: {', '.join(differ) or 'none'}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
