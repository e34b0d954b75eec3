"""``apo-kb plan``: sensing strategies of task instances, and ``--sweep`` over one dimension."""

from __future__ import annotations

import argparse
from typing import TextIO

from apo_kb.cli.common import (
    EXIT_FINDINGS,
    EXIT_OK,
    Files,
    commit,
    load_instances,
    usage,
    with_outputs,
    workers,
)
from apo_kb.diagnostics import did_you_mean
from apo_kb.kb import KnowledgeBase
from apo_kb.report.structured import plans_record, structured_text
from apo_kb.report.text import plan_table, plan_text, sweep_table

__all__ = ["cmd_plan"]


def cmd_plan(args: argparse.Namespace, out: TextIO) -> int:
    """Plan sensing strategies for instantiated task models (default: every bundled one)."""
    loaded = load_instances(args, out, "plan")
    if isinstance(loaded, int):
        return loaded
    kb, ids = loaded
    if args.sweep:
        return _sweep(kb, ids, args.sweep, out)
    if args.svg and len(ids) != 1:
        return usage("plan", f"--svg draws one instance; {len(ids)} were named")
    if args.out and args.format == "text":
        return usage("plan", "-o writes json or yaml; add --format json or --format yaml")
    return with_outputs(kb, args, lambda files: _plan_all(kb, ids, args, out, files))


def _plan_all(
    kb: KnowledgeBase, ids: list[str], args: argparse.Namespace, out: TextIO, files: Files
) -> int:
    from apo_kb.api import plan_all
    from apo_kb.instance import PlanningError
    from apo_kb.report.svg import strategy_svg

    result, svg = files

    if svg:  # a figure needs the geometry, which stays where it was planned
        args.jobs, args.dask = 1, None
    with workers(args) as (jobs, dask):
        results = plan_all(
            kb,
            ids,
            jobs=jobs,
            dask=dask,
            scratch=args.scratch,
            sensor=args.sensor,
            evaluator=args.evaluate,
        )
    strategies, status, records = [], EXIT_OK, []
    for instance_id, s in zip(ids, results, strict=True):
        if isinstance(s, PlanningError):
            print(f"{instance_id}: cannot plan: {s}", file=out)
            records.append({"instance": instance_id, "error": str(s)})
            status = EXIT_FINDINGS
            continue
        strategies.append(s)
        records.append(s.to_dict())
        if s.chosen is None:
            status = EXIT_FINDINGS
        if svg:
            commit(svg, strategy_svg(s), s.chosen is not None, out)
    if args.format == "text":
        one = len(ids) == 1 and strategies
        print(plan_text(strategies[0]) if one else plan_table(strategies), file=out)
        return status
    text = structured_text(plans_record(records), args.format, indent=1)
    if result:
        commit(result, text, status == EXIT_OK, out)
    else:
        print(text, file=out)
    return status


def _sweep(kb: KnowledgeBase, ids: list[str], spec: str, out: TextIO) -> int:
    """Feasible azimuths as one dimension varies (the paper's Fig. 8: theta against r)."""
    from apo_kb.api import sweep

    name, _, values = spec.partition("=")
    try:
        numbers = [float(v) for v in values.split(",") if v]
    except ValueError:
        return usage("plan", f"--sweep takes NAME=V1,V2,..., got {spec!r}")
    if len(ids) != 1 or not name or not numbers:
        return usage("plan", "--sweep needs one instance and NAME=V1,V2,...")
    dimensions = list(kb.instances[ids[0]].value.dimensions)
    if name not in dimensions:
        return usage(
            "plan",
            f"--sweep: instance {ids[0]!r} has no dimension {name!r} "
            f"(it has {', '.join(dimensions) or 'none'}){did_you_mean(name, dimensions)}",
        )
    print(sweep_table(name, sweep(kb, ids[0], name, numbers)), file=out)
    return EXIT_OK
