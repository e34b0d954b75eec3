"""The ``apo-kb`` subcommands: each reads its arguments, calls the library and prints its
result (text from :mod:`apo_kb.report.text`, or JSON), with the exit codes of
:mod:`apo_kb.cli`.

Why one module of about 500 lines: eight subcommands share the helpers that read the
catalogue flags, load the catalogue once and refuse a catalogue with errors, and that
commit output files only when a run succeeds.  One module per subcommand is the next
step of issue 11's output layer, once the JSON branches move there too.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from apo_kb.api import analyse, classify, load_catalog
from apo_kb.diagnostics import Diagnostic, did_you_mean, has_errors, printable
from apo_kb.exceptions import ApoKbError, InvalidInputError
from apo_kb.kb import KnowledgeBase, default_catalog
from apo_kb.outputs import FileOutput, OutputSet
from apo_kb.report.text import (
    analysis_text,
    classification_text,
    plan_row,
    plan_text,
    simulation_table,
    transition_table_text,
)
from apo_kb.reporters import REPORTERS, Report

__all__ = [
    "EXIT_FINDINGS",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "EXIT_USAGE",
    "UsageError",
    "catalog_flags",
    "cmd_analyse",
    "cmd_classify",
    "cmd_docs",
    "cmd_plan",
    "cmd_schema",
    "cmd_simulate",
    "cmd_transitions",
    "cmd_validate",
    "report_error",
]

EXIT_OK, EXIT_FINDINGS, EXIT_USAGE, EXIT_INTERNAL = 0, 1, 2, 3


class UsageError(ApoKbError):
    """A command line that cannot run as given (exit 2, one line on stderr)."""


EXIT_INTERRUPTED = 130  # the shell's convention for SIGINT (128 + 2)


def _emit_diagnostics(diagnostics: list[Diagnostic], out: TextIO) -> None:
    for d in diagnostics:
        print(d, file=out)  # str(d) escapes control characters


def report_error(message: str) -> None:
    """One line on stderr, control characters escaped (paths and ids come from the user)."""
    print(f"apo-kb: {printable(message)}", file=sys.stderr)


# --- analyse -----------------------------------------------------------------------------


def cmd_analyse(args: argparse.Namespace, out: TextIO) -> int:
    """Analyse contact-configuration files: sextuplet, subspaces, region."""
    status = EXIT_OK
    for path in args.files:
        try:
            result = analyse(path)
        except InvalidInputError as error:
            status = EXIT_FINDINGS
            if args.format == "json":
                record = {"path": path, "diagnostics": [d.to_dict() for d in error.diagnostics]}
                print(json.dumps(record), file=out)
            else:
                _emit_diagnostics(error.diagnostics, out)
            continue
        if args.format == "json":
            print(json.dumps({"path": path, **result.to_dict()}), file=out)
        else:
            print(analysis_text(path, result), file=out)
    return status


# --- classify ----------------------------------------------------------------------------


def cmd_classify(args: argparse.Namespace, out: TextIO) -> int:
    """Apply the vision rule to a transition between two configuration files."""
    problems, analyses = [], []
    for path in (args.initial, args.final):
        try:
            analyses.append(analyse(path))
        except InvalidInputError as error:
            problems += error.diagnostics
    if problems:
        if args.format == "json":
            print(json.dumps({"diagnostics": [d.to_dict() for d in problems]}), file=out)
        else:
            _emit_diagnostics(problems, out)
        return EXIT_FINDINGS
    kb = _catalog(args, out)
    if kb is None:
        return EXIT_FINDINGS
    result = classify(analyses[0], analyses[1], kb=kb)
    if args.format == "json":
        print(json.dumps(result.to_dict()), file=out)
        return EXIT_OK
    print(classification_text(result.need, result.group), file=out)
    return EXIT_OK


# --- transitions -------------------------------------------------------------------------


def _paper_counts(kb: KnowledgeBase, extended: bool) -> dict[str, int | None]:
    from apo_kb.facts import paper_reference

    ref = paper_reference(kb)
    if ref is None:
        return {}
    counts = ref.value.extended if extended else ref.value.polyhedral
    return counts.model_dump()


def cmd_transitions(args: argparse.Namespace, out: TextIO) -> int:
    """Enumerate the possible transitions, classify them, print the table."""
    from apo_kb.facts import group_names
    from apo_kb.transitions.enumerate import RULE_SETS, enumerate_transitions
    from apo_kb.transitions.graph import transition_table
    from apo_kb.transitions.vocabulary import extended_vocabulary, polyhedral_vocabulary

    if args.rich and not args.extended:
        return _usage("transitions", "--rich goes with --extended")
    vocab = (
        extended_vocabulary(args.arc, rich=args.rich) if args.extended else polyhedral_vocabulary()
    )
    kb = _catalog(args, out)
    if kb is None:
        return EXIT_FINDINGS
    with OutputSet(kb.inputs()) as outputs:
        graphml, node_link = outputs.open(args.graphml), outputs.open(args.node_link)
        print(f"enumerating {vocab.name} transitions ...", file=sys.stderr)
        names = group_names(kb)
        table = transition_table(enumerate_transitions(vocab, RULE_SETS[args.rules]), names)
        paper = _paper_counts(kb, args.extended)
        if args.format == "json":
            print(json.dumps({**table.to_dict(names), "paper": paper}), file=out)
        else:
            print(transition_table_text(table, names, paper), file=out)
        if graphml:
            graphml.commit(table.graphml())
        if node_link:
            node_link.commit(table.node_link() + "\n")
    return EXIT_OK


def _usage(command: str, message: str) -> int:
    """A usage error: one line on stderr, exit 2."""
    report_error(f"{command}: {message}")
    return EXIT_USAGE


def _catalog_paths(args: argparse.Namespace, *more: Path) -> list[Path]:
    """Every ``--catalog`` path and ``more`` (without the bundled catalogue).

    Raises:
        UsageError: ``--no-bundled`` leaves nothing to load.
    """
    paths = [*map(Path, args.catalog), *more]
    if args.no_bundled and not paths:
        raise UsageError("--no-bundled leaves nothing to load: name a catalogue with --catalog")
    return paths


def _load_kb(args: argparse.Namespace, *more: Path) -> KnowledgeBase:
    """The bundled catalogue (unless ``--no-bundled``) with every ``--catalog`` and ``more``."""
    return load_catalog(
        *_catalog_paths(args, *more),
        bundled=not args.no_bundled,
        mesh_roots=getattr(args, "mesh_root", []),
    )


def _with_bundled(args: argparse.Namespace, paths: list[Path]) -> list[Path]:
    return paths if args.no_bundled else [default_catalog(), *paths]


def catalog_flags(args: argparse.Namespace) -> list[str]:
    """The options that load the same catalogue again (for commands shown to the reader)."""
    flags = ["--no-bundled"] if args.no_bundled else []
    for path in args.catalog:
        flags += ["--catalog", str(path)]
    for path in getattr(args, "mesh_root", []):
        flags += ["--mesh-root", str(path)]
    return flags


def _catalog(args: argparse.Namespace, out: TextIO) -> KnowledgeBase | None:
    """The catalogue of the command, or None after printing its load errors."""
    kb = _load_kb(args)
    if has_errors(kb.diagnostics):
        _emit_diagnostics(kb.diagnostics, out)
        report_error("the catalogue has errors; fix them first (apo-kb validate)")
        return None
    return kb


# --- validate ----------------------------------------------------------------------------


def cmd_validate(args: argparse.Namespace, out: TextIO) -> int:
    """Validate catalogue files or folders: schema, geometry and cross-entry rules."""
    checked = [Path(p) for p in args.paths]
    kb = _load_kb(args, *checked)
    diagnostics = kb.validate(only=checked)
    named = [str(p) for p in checked or _with_bundled(args, _catalog_paths(args))]
    text = REPORTERS[args.format](diagnostics, Report(named, len(kb.documents)))
    if text:
        print(text, file=out)
    if args.format == "text":
        errors = sum(1 for d in diagnostics if d.severity == "error")
        print(f"{len(kb.documents)} files, {errors} errors", file=sys.stderr)
    return EXIT_FINDINGS if has_errors(diagnostics) else EXIT_OK


# --- schema ----------------------------------------------------------------------------


def cmd_schema(args: argparse.Namespace, out: TextIO) -> int:
    """Export the JSON Schemas of the file kinds (or check them for drift)."""
    from apo_kb.schemas import check_schemas, default_schema_dir, write_schemas

    folder = Path(args.out) if args.out else default_schema_dir()
    if not args.check and not args.out and not folder.is_symlink():
        # only a source checkout links apo_kb/schemas to its top-level schemas/
        return _usage(
            "schema export",
            "the bundled schemas belong to the installed package; "
            "write them elsewhere with --out DIR",
        )
    if args.check:
        drifted = check_schemas(folder)
        for path in drifted:
            print(f"{path}: out of date; run 'apo-kb schema export'", file=out)
        return EXIT_FINDINGS if drifted else EXIT_OK
    for path in write_schemas(folder):
        print(f"wrote {path}", file=out)
    return EXIT_OK


# --- plan ------------------------------------------------------------------------------


def _load_operations(
    args: argparse.Namespace, out: TextIO, command: str
) -> tuple[KnowledgeBase, list[str]] | int:
    """Load the catalogue plus any task-instance files named on the command line.

    Returns the knowledge base and the task-instance ids to work on (those named; else
    those of the instance files and ``--catalog`` paths named; else every one), or an
    exit status after reporting catalogue diagnostics or unknown ids.
    """
    extra = [Path(i) for i in args.instances if i.endswith((".yaml", ".yml"))]
    kb = _load_kb(args, *extra)
    diagnostics = kb.validate()
    if has_errors(diagnostics):
        _emit_diagnostics(diagnostics, out)
        report_error(f"the catalogue has errors; fix them before running {command}")
        return EXIT_FINDINGS
    ids = [i for i in args.instances if not i.endswith((".yaml", ".yml"))]
    ids += kb.instances_in(extra)
    if not ids and args.catalog:
        ids = kb.instances_in([Path(p) for p in args.catalog])
    ids = list(dict.fromkeys(ids)) or sorted(kb.instances)  # each once, in the order named
    unknown = [i for i in ids if i not in kb.instances]
    for i in unknown:
        report_error(
            f"{command}: no task-instance has id {i!r}{did_you_mean(i, list(kb.instances))}"
        )
    return EXIT_FINDINGS if unknown else (kb, ids)


def cmd_plan(args: argparse.Namespace, out: TextIO) -> int:
    """Plan sensing strategies for instantiated task models (default: every bundled one)."""
    loaded = _load_operations(args, out, "plan")
    if isinstance(loaded, int):
        return loaded
    kb, ids = loaded
    if args.sweep:
        return _sweep(kb, ids, args.sweep, out)
    if args.svg and len(ids) != 1:
        return _usage("plan", f"--svg draws one instance; {len(ids)} were named")
    if args.out and args.format == "text":
        return _usage("plan", "-o writes json or yaml; add --format json or --format yaml")
    return _with_outputs(kb, args, lambda files: _plan_all(kb, ids, args, out, files))


_Files = tuple[FileOutput | None, FileOutput | None]
"""The ``-o`` and ``--svg`` outputs of a command (None where not asked for)."""


def _with_outputs(kb: KnowledgeBase, args: argparse.Namespace, run: Callable[[_Files], int]) -> int:
    """Open ``-o`` and ``--svg`` before the work (refusals first); whatever ``run`` does not
    commit is discarded, also on an error or Ctrl-C."""
    with OutputSet(kb.inputs()) as outputs:
        return run((outputs.open(args.out), outputs.open(args.svg)))


def _plan_all(
    kb: KnowledgeBase, ids: list[str], args: argparse.Namespace, out: TextIO, files: _Files
) -> int:
    import yaml

    from apo_kb.api import plan
    from apo_kb.planning.instantiate import PlanningError
    from apo_kb.report.svg import strategy_svg

    result, svg = files

    strategies, status, records = [], EXIT_OK, []
    for instance_id in ids:
        try:
            s = plan(
                kb, instance_id, scratch=args.scratch, sensor=args.sensor, evaluator=args.evaluate
            )
        except PlanningError as error:
            print(f"{instance_id}: cannot plan: {error}", file=out)
            records.append({"operation": instance_id, "error": str(error)})
            status = EXIT_FINDINGS
            continue
        strategies.append(s)
        records.append(s.to_dict())
        if s.chosen is None:
            status = EXIT_FINDINGS
        if svg:
            _commit(svg, strategy_svg(s), s.chosen is not None, out)
    if args.format == "text":
        if len(ids) == 1 and strategies:
            print(plan_text(strategies[0]), file=out)
        else:
            print(
                f"{'operation':<24} {'group':<6} {'path':<9} {'features':<22} {'theta':>7} "
                f"{'elev':>5} {'feasible':>9} {'P':>8}",
                file=out,
            )
            for s in strategies:
                print(plan_row(s), file=out)
    else:
        payload = records[0] if len(records) == 1 else {"strategies": records}
        text = (
            json.dumps(payload, indent=1)
            if args.format == "json"
            else yaml.safe_dump(payload, sort_keys=False)
        )
        if result:
            _commit(result, text, status == EXIT_OK, out)
        else:
            print(text, file=out)
    return status


def _sweep(kb: KnowledgeBase, ids: list[str], spec: str, out: TextIO) -> int:
    """Feasible azimuths as one dimension varies (the paper's Fig. 8: theta against r)."""
    from apo_kb.planning.candidates import THETA_STEP_DEG
    from apo_kb.planning.instantiate import PlanningError
    from apo_kb.planning.strategy import plan, theta_intervals

    name, _, values = spec.partition("=")
    try:
        numbers = [float(v) for v in values.split(",") if v]
    except ValueError:
        return _usage("plan", f"--sweep takes NAME=V1,V2,..., got {spec!r}")
    if len(ids) != 1 or not name or not numbers:
        return _usage("plan", "--sweep needs one instance and NAME=V1,V2,...")
    dimensions = list(kb.instances[ids[0]].value.dimensions)
    if name not in dimensions:
        return _usage(
            "plan",
            f"--sweep: instance {ids[0]!r} has no dimension {name!r} "
            f"(it has {', '.join(dimensions) or 'none'}){did_you_mean(name, dimensions)}",
        )
    print(
        f"{name:>12}  template theta range      feasible theta (collision-free, visible)", file=out
    )
    for value in numbers:
        try:
            s = plan(kb, ids[0], dimensions={name: value})
        except PlanningError as error:
            print(f"{value:>12g}  cannot plan: {error}", file=out)
            continue
        low, high = s.feasible.theta_deg
        free = ", ".join(f"[{a:g}, {b:g}]" for a, b in theta_intervals(s, THETA_STEP_DEG)) or "none"
        print(f"{value:>12g}  [{low:7.2f}, {high:7.2f}]        {free}", file=out)
    return EXIT_OK


def _commit(output: FileOutput, text: str, succeeded: bool, out: TextIO) -> None:
    """Write an output; after a failed run an existing file is kept (nothing is lost)."""
    if not output.commit(text, succeeded=succeeded):
        print(
            f"{printable(str(output.target))}: kept as it was (the run did not succeed)", file=out
        )


# --- simulate --------------------------------------------------------------------------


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
    loaded = _load_operations(args, out, "simulate")
    if isinstance(loaded, int):
        return loaded
    kb, ids = loaded
    return _with_outputs(kb, args, lambda files: _simulate_all(kb, ids, args, out, files))


def _simulate_all(
    kb: KnowledgeBase, ids: list[str], args: argparse.Namespace, out: TextIO, files: _Files
) -> int:
    from apo_kb.api import plan, simulate
    from apo_kb.planning.instantiate import PlanningError
    from apo_kb.report.svg import prediction_plot

    result, svg = files
    progress = args.progress if args.progress is not None else sys.stderr.isatty()

    reports, sims, status = [], [], EXIT_OK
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
            )
        except PlanningError as error:
            print(f"{instance_id}: cannot plan: {error}", file=out)
            status = EXIT_FINDINGS
            continue
        sims.append(sim)
        reports.append(sim.to_dict())
    if args.format == "json":
        print(
            json.dumps({"seed": args.seed, "trials": args.trials, "operations": reports}, indent=1),
            file=out,
        )
    else:
        print(simulation_table(reports), file=out)
    if result:
        payload = {"seed": args.seed, "trials": args.trials, "operations": reports}
        _commit(result, json.dumps(payload, indent=1), status == EXIT_OK, out)
    if svg:
        _commit(svg, prediction_plot(sims), status == EXIT_OK and bool(sims), out)
    return status


# --- docs ------------------------------------------------------------------------------


def cmd_docs(args: argparse.Namespace, out: TextIO) -> int:
    """Build the static HTML catalogue (pages, figures, validation report, schemas)."""
    from apo_kb.docgen import build_site

    paths = _with_bundled(args, _catalog_paths(args))
    print(f"building the catalogue site in {printable(args.out)} ...", file=sys.stderr)
    label = ", ".join(["the bundled catalogue"] * (not args.no_bundled) + list(args.catalog))
    result = build_site(
        paths,
        Path(args.out),
        label=label,
        mesh_roots=[Path(p) for p in args.mesh_root],
        command_flags=shlex.join(catalog_flags(args)),
    )
    errors = sum(1 for d in result.diagnostics if d.severity == "error")
    print(
        f"wrote {len(result.files)} files to {result.out}; open {result.out / 'index.html'}",
        file=out,
    )
    if errors:
        print(f"the catalogue has {errors} errors; they are shown in report.html", file=out)
    return EXIT_FINDINGS if errors else EXIT_OK


# --- parser ------------------------------------------------------------------------------
