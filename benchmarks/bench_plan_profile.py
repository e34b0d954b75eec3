"""The time a template plan spends in named functions, in two checkouts of apo_kb, under
``cProfile``, measured alternately in fresh processes.

Where a change adds a millisecond to a plan of about a hundred, the wall clock of this
machine is too noisy to see it (``bench_plan_versions.py`` ranged 57–110 ms for the same
plans), so the profile counts the functions' own cumulative time.  Each run plans every
bundled operation of its checkout's catalogue once as a warm-up (scene geometry built),
then twice under the profiler, and prints each function's cumulative seconds and the
plans' total; the runs alternate between the checkouts, and the medians' ratio (head over
base) is printed last:

    git worktree add /tmp/base 3a5cb37
    python benchmarks/bench_plan_profile.py /tmp/base . --functions _shadows_beside --runs 3
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

_CHILD = """
import cProfile, json, pstats, sys
sys.path.insert(0, {root!r})  # the checkout's own apo_kb, not the installed one
from apo_kb.api import load_catalog, plan
kb = load_catalog()
ids = sorted(kb.instances)
for i in ids:
    plan(kb, i)
profile = cProfile.Profile()
profile.enable()
for _ in range(2):
    for i in ids:
        plan(kb, i)
profile.disable()
stats = pstats.Stats(profile).stats  # type: ignore[attr-defined]
wanted = {functions!r}
out = {{name: 0.0 for name in wanted}}
total = 0.0
for (path, _, name), (_, _, _, cumulative, _) in stats.items():
    if name in out:
        out[name] = max(out[name], cumulative)
    if name == "plan" and path.endswith("api.py"):
        total = cumulative
out["all plans"] = total
print(json.dumps(out))
"""


def _run(root: Path, functions: list[str]) -> dict[str, float]:
    code = _CHILD.format(root=str(root), functions=functions)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    result: dict[str, float] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("base", type=Path, help="the checkout before the change")
    parser.add_argument("head", type=Path, help="the checkout after it")
    parser.add_argument("--functions", nargs="+", required=True, help="function names")
    parser.add_argument("--runs", type=int, default=3, help="runs of each checkout")
    args = parser.parse_args(argv)
    roots = {"base": args.base.resolve(), "head": args.head.resolve()}
    results: dict[str, list[dict[str, float]]] = {"base": [], "head": []}
    for _ in range(args.runs):
        for name, root in roots.items():
            out = _run(root, args.functions)
            results[name].append(out)
            cells = ", ".join(f"{k} {v:.3f} s" for k, v in out.items())
            print(f"{name} ({root}): {cells}", flush=True)
    for key in [*args.functions, "all plans"]:
        base = statistics.median(r[key] for r in results["base"])
        head = statistics.median(r[key] for r in results["head"])
        # (a function the base does not have, or never calls, has no ratio)
        ratio = f"{head / base:.2f}x" if base > 0 else "not in the base"
        print(f"{key}: median {base:.3f} s -> {head:.3f} s ({ratio})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
