"""``apo-kb simulate``: Monte Carlo execution of the planned strategies."""

from __future__ import annotations

import argparse
import sys
from typing import TextIO

from apo_kb.cli.common import (
    EXIT_FINDINGS,
    EXIT_OK,
    Files,
    commit,
    load_instances,
    with_outputs,
    workers,
)
from apo_kb.kb import KnowledgeBase
from apo_kb.report.structured import simulations_record, structured_text
from apo_kb.report.text import simulation_table

__all__ = ["cmd_simulate"]


def _progress(done: int, total: int) -> None:
    """A progress bar on stderr (only where stderr is a terminal, unless --progress)."""
    if done == total or done % 10 == 0:
        width = 30
        filled = int(width * done / max(total, 1))
        print(
            f"\r  [{'#' * filled}{'.' * (width - filled)}] {done}/{total} trials",
            end="",
            file=sys.stderr,
            flush=True,
        )
        if done == total:
            print(file=sys.stderr)


def cmd_simulate(args: argparse.Namespace, out: TextIO) -> int:
    """Simulate execution: Monte Carlo trials of the planned strategies (predicted vs observed)."""
    loaded = load_instances(args, out, "simulate")
    if isinstance(loaded, int):
        return loaded
    kb, ids = loaded
    return with_outputs(kb, args, lambda files: _simulate_all(kb, ids, args, out, files))


def _simulate_all(
    kb: KnowledgeBase, ids: list[str], args: argparse.Namespace, out: TextIO, files: Files
) -> int:
    from apo_kb.api import plan, simulate
    from apo_kb.instance import PlanningError
    from apo_kb.report.svg import prediction_plot

    result, svg = files
    progress = args.progress if args.progress is not None else sys.stderr.isatty()

    sims, status = [], EXIT_OK
    with workers(args) as (jobs, dask):
        for instance_id in ids:
            print(f"simulating {instance_id} ...", file=sys.stderr)
            try:
                sim = simulate(
                    kb,
                    plan(kb, instance_id, scratch=args.scratch, sensor=args.sensor),
                    trials=args.trials,
                    seed=args.seed,
                    max_observations=args.max_observations,
                    candidates=args.candidates,
                    progress=_progress if progress else None,
                    ray_phase=not args.fixed_ray_phase,
                    jobs=jobs,
                    first_trial=args.first_trial,
                    dask=dask,
                )
            except PlanningError as error:
                print(f"{instance_id}: cannot plan: {error}", file=out)
                status = EXIT_FINDINGS
                continue
            sims.append(sim)
    text = structured_text(simulations_record(args.seed, args.trials, sims), "json", indent=1)
    print(text if args.format == "json" else simulation_table(sims), file=out)
    if result:
        commit(result, text, status == EXIT_OK, out)
    if svg:
        commit(svg, prediction_plot(sims), status == EXIT_OK and bool(sims), out)
    return status
