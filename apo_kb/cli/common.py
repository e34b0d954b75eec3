"""What every ``apo-kb`` subcommand shares: the exit codes, one-line errors, loading the
catalogue the flags name (and refusing one with errors), and output files that are
committed only when a run succeeds.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TextIO

from apo_kb.api import load_catalog
from apo_kb.diagnostics import Diagnostic, did_you_mean, has_errors, printable
from apo_kb.exceptions import ApoKbError
from apo_kb.kb import KnowledgeBase, default_catalog
from apo_kb.outputs import FileOutput, OutputSet

__all__ = [
    "EXIT_FINDINGS",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "EXIT_USAGE",
    "Files",
    "UsageError",
    "catalog_flags",
    "catalog_paths",
    "checked_catalog",
    "commit",
    "emit_diagnostics",
    "load_instances",
    "load_kb",
    "report_error",
    "usage",
    "with_bundled",
    "with_outputs",
    "workers",
]

EXIT_OK, EXIT_FINDINGS, EXIT_USAGE, EXIT_INTERNAL = 0, 1, 2, 3
EXIT_INTERRUPTED = 130  # the shell's convention for SIGINT (128 + 2)


class UsageError(ApoKbError):
    """A command line that cannot run as given (exit 2, one line on stderr)."""


def emit_diagnostics(diagnostics: list[Diagnostic], out: TextIO) -> None:
    """The diagnostics as text, one per line."""
    for d in diagnostics:
        print(d, file=out)  # str(d) escapes control characters


@contextmanager
def workers(args: argparse.Namespace) -> Iterator[tuple[int, Any]]:
    """The worker processes of ``--jobs`` (default one per core) and the Dask client of
    ``--dask`` (None without it), the cluster started once for the whole command."""
    from apo_kb.parallel import default_jobs

    jobs = args.jobs or default_jobs()
    if not args.dask:
        yield jobs, None
        return
    from apo_kb.cluster import dask_client

    with dask_client(args.dask, jobs) as client:
        yield jobs, client


def report_error(message: str) -> None:
    """One line on stderr, control characters escaped (paths and ids come from the user)."""
    print(f"apo-kb: {printable(message)}", file=sys.stderr)


def usage(command: str, message: str) -> int:
    """A usage error: one line on stderr, exit 2."""
    report_error(f"{command}: {message}")
    return EXIT_USAGE


def catalog_paths(args: argparse.Namespace, *more: Path) -> list[Path]:
    """Every ``--catalog`` path and ``more`` (without the bundled catalogue).

    Raises:
        UsageError: ``--no-bundled`` leaves nothing to load.
    """
    paths = [*map(Path, args.catalog), *more]
    if args.no_bundled and not paths:
        raise UsageError("--no-bundled leaves nothing to load: name a catalogue with --catalog")
    return paths


def load_kb(args: argparse.Namespace, *more: Path) -> KnowledgeBase:
    """The bundled catalogue (unless ``--no-bundled``) with every ``--catalog`` and ``more``."""
    return load_catalog(
        *catalog_paths(args, *more),
        bundled=not args.no_bundled,
        mesh_roots=getattr(args, "mesh_root", []),
    )


def with_bundled(args: argparse.Namespace, paths: list[Path]) -> list[Path]:
    """``paths`` after the bundled catalogue, unless ``--no-bundled``."""
    return paths if args.no_bundled else [default_catalog(), *paths]


def catalog_flags(args: argparse.Namespace) -> list[str]:
    """The options that load the same catalogue again (for commands shown to the reader)."""
    flags = ["--no-bundled"] if args.no_bundled else []
    for path in args.catalog:
        flags += ["--catalog", str(path)]
    for path in getattr(args, "mesh_root", []):
        flags += ["--mesh-root", str(path)]
    return flags


def checked_catalog(args: argparse.Namespace, out: TextIO) -> KnowledgeBase | None:
    """The catalogue of the command, or None after printing its load errors."""
    kb = load_kb(args)
    if has_errors(kb.diagnostics):
        emit_diagnostics(kb.diagnostics, out)
        report_error("the catalogue has errors; fix them first (apo-kb validate)")
        return None
    return kb


def load_instances(
    args: argparse.Namespace, out: TextIO, command: str
) -> tuple[KnowledgeBase, list[str]] | int:
    """Load the catalogue plus any task-instance files named on the command line.

    Returns the knowledge base and the task-instance ids to work on (those named; else
    those of the instance files and ``--catalog`` paths named; else every one), or an
    exit status after reporting catalogue diagnostics or unknown ids.
    """
    extra = [Path(i) for i in args.instances if i.endswith((".yaml", ".yml"))]
    kb = load_kb(args, *extra)
    diagnostics = kb.validate()
    if has_errors(diagnostics):
        emit_diagnostics(diagnostics, out)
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


Files = tuple[FileOutput | None, FileOutput | None]
"""The ``-o`` and ``--svg`` outputs of a command (None where not asked for)."""


def with_outputs(kb: KnowledgeBase, args: argparse.Namespace, run: Callable[[Files], int]) -> int:
    """Open ``-o`` and ``--svg`` before the work (refusals first); whatever ``run`` does not
    commit is discarded, also on an error or Ctrl-C."""
    with OutputSet(kb.inputs()) as outputs:
        return run((outputs.open(args.out), outputs.open(args.svg)))


def commit(output: FileOutput, text: str, succeeded: bool, out: TextIO) -> None:
    """Write an output; after a failed run an existing file is kept (nothing is lost)."""
    if not output.commit(text, succeeded=succeeded):
        print(
            f"{printable(str(output.target))}: kept as it was (the run did not succeed)", file=out
        )
