"""Which of the calibration study's operations a change of the model moves: the plans of
two checkouts of apo_kb compared on the generated operations of one seed, without
simulating.

A change of the prediction leaves the simulated rates of a study as they were, so a study
run before it needs only the operations whose chosen pose, runners-up or predictions the
change moves to be run again.  This says which they are.  Each checkout plans, with its
own ``benchmarks/bench_calibration.py``, every operation ``spec(seed, i)`` and gives the
first three feasible candidates (those the study simulates) as ``(elevation, predicted)``;
the two lists are compared per task model:

    git worktree add /tmp/base de30b64
    python benchmarks/bench_predictions.py /tmp/base . --seed 1 --operations 200

It prints, per task model, the operations planned, those whose candidates or predictions
differ, those whose candidates differ (another pose chosen or runners-up in another order)
and the largest change of a prediction, then the indices of the operations that differ.
The two checkouts plan at once, in two processes.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

CANDIDATES = 3
"""Candidates per operation the calibration study simulates (its ``simulate(...,
candidates=3)``)."""


def emit(root: Path, seed: int, operations: int, sensor: str | None) -> None:
    """Print, one JSON line per operation, the checkout's plan of ``spec(seed, i)``: its
    task model and the first feasible candidates, or why it has none."""
    sys.path.insert(0, str(root / "benchmarks"))
    import bench_calibration as study

    from apo_kb.instance import PlanningError
    from apo_kb.planning.strategy import plan
    from apo_kb.rules import check

    for index in range(operations):
        s = study.spec(seed, index)
        line: dict[str, Any] = {"index": index, "archetype": s.archetype}
        kb, operation = study.build(s, sensor)
        if any(d.severity == "error" for d in check(kb)):
            line["unplanned"] = "the catalogue rules fail"
        else:
            try:
                strategy = plan(kb, operation)
            except PlanningError as error:
                line["unplanned"] = str(error)
            else:
                feasible = [c for c in strategy.candidates if c.feasible][:CANDIDATES]
                line["candidates"] = [[c.pose.theta_deg, c.probability] for c in feasible]
        print(json.dumps(line), flush=True)


@dataclass
class ModelDifference:
    """How one task model's operations differ between the two checkouts."""

    operations: int = 0
    """Operations generated for the task model."""

    differ: list[int] = field(default_factory=list)
    """Indices of the operations whose candidates, predictions or planning outcome differ."""

    reordered: int = 0
    """Of them, those whose candidates differ (another chosen pose, or its runners-up in
    another order, or one planned and the other not)."""

    largest: float = 0.0
    """The largest change of a prediction of the same candidate."""


def differences(
    base: Iterable[dict[str, Any]], head: Iterable[dict[str, Any]]
) -> dict[str, ModelDifference]:
    """Per task model, how the plans of ``head`` differ from those of ``base`` (the lines
    :func:`emit` prints, in the same order).

    >>> a = [{"index": 0, "archetype": "peg", "candidates": [[40.0, 0.5], [50.0, 0.4]]}]
    >>> b = [{"index": 0, "archetype": "peg", "candidates": [[40.0, 0.45], [50.0, 0.4]]}]
    >>> d = differences(a, b)["peg"]
    >>> d.differ, d.reordered, round(d.largest, 3)
    ([0], 0, 0.05)
    """
    table: dict[str, ModelDifference] = {}
    for old, new in zip(base, head, strict=True):
        if old["index"] != new["index"] or old["archetype"] != new["archetype"]:
            raise ValueError(f"the checkouts generate different operations at {old['index']}")
        model = table.setdefault(old["archetype"], ModelDifference())
        model.operations += 1
        before, after = old.get("candidates"), new.get("candidates")
        if before == after and old.get("unplanned") == new.get("unplanned"):
            continue
        model.differ.append(old["index"])
        if before is None or after is None or [t for t, _ in before] != [t for t, _ in after]:
            model.reordered += 1
            continue
        for (_, p), (_, q) in zip(before, after, strict=True):
            if p is not None and q is not None:
                model.largest = max(model.largest, abs(p - q))
    return table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("base", type=Path, help="the checkout before the change")
    parser.add_argument("head", type=Path, help="the checkout after it")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--operations", type=int, default=200)
    parser.add_argument("--sensor", default=None, help="a sensor id, as the study's --sensor")
    parser.add_argument("--emit", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.emit:  # a child: plan with the checkout given as base
        emit(args.base.resolve(), args.seed, args.operations, args.sensor)
        return 0
    children = []
    for root in (args.base.resolve(), args.head.resolve()):
        command = [sys.executable, __file__, str(root), str(root), "--emit"]
        command += ["--seed", str(args.seed), "--operations", str(args.operations)]
        if args.sensor:
            command += ["--sensor", args.sensor]
        # the checkout's own apo_kb, ahead of the installed one
        env = {**os.environ, "PYTHONPATH": str(root)}
        children.append(subprocess.Popen(command, stdout=subprocess.PIPE, text=True, env=env))
    outputs = [child.communicate()[0] for child in children]
    if any(child.returncode for child in children):
        print("a checkout failed to plan (its error is above)", file=sys.stderr)
        return 1
    base, head = ([json.loads(line) for line in out.splitlines()] for out in outputs)
    table = differences(base, head)
    print(f"seed {args.seed}: {args.base} -> {args.head}")
    print(f"{'task model':28s} {'ops':>4s} {'differ':>6s} {'reordered':>9s} {'max |dP|':>9s}")
    for name, d in sorted(table.items()):
        print(f"{name:28s} {d.operations:4d} {len(d.differ):6d} {d.reordered:9d} {d.largest:9.4f}")
    for name, d in sorted(table.items()):
        if d.differ:
            print(f"{name}: operations {', '.join(map(str, d.differ))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
