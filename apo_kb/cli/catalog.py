"""``apo-kb validate``, ``schema export`` and ``docs``: the catalogue checked, its JSON
Schemas, and its HTML site."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import TextIO

from apo_kb.cli.common import (
    EXIT_FINDINGS,
    EXIT_OK,
    catalog_flags,
    catalog_paths,
    load_kb,
    usage,
    with_bundled,
)
from apo_kb.diagnostics import has_errors, printable
from apo_kb.reporters import REPORTERS, Report

__all__ = ["cmd_docs", "cmd_schema", "cmd_validate"]


def cmd_validate(args: argparse.Namespace, out: TextIO) -> int:
    """Validate catalogue files or folders: schema, geometry and cross-entry rules."""
    checked = [Path(p) for p in args.paths]
    kb = load_kb(args, *checked)
    diagnostics = kb.validate(only=checked)
    named = [str(p) for p in checked or with_bundled(args, catalog_paths(args))]
    text = REPORTERS[args.format](diagnostics, Report(named, len(kb.documents)))
    if text:
        print(text, file=out)
    if args.format == "text":
        errors = sum(1 for d in diagnostics if d.severity == "error")
        print(f"{len(kb.documents)} files, {errors} errors", file=sys.stderr)
    return EXIT_FINDINGS if has_errors(diagnostics) else EXIT_OK


def cmd_schema(args: argparse.Namespace, out: TextIO) -> int:
    """Export the JSON Schemas of the file kinds (or check them for drift)."""
    from apo_kb.schemas import check_schemas, default_schema_dir, write_schemas

    folder = Path(args.out) if args.out else default_schema_dir()
    if not args.check and not args.out and not folder.is_symlink():
        # only a source checkout links apo_kb/schemas to its top-level schemas/
        return usage(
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


def cmd_docs(args: argparse.Namespace, out: TextIO) -> int:
    """Build the static HTML catalogue (pages, figures, validation report, schemas)."""
    from apo_kb.docgen import build_site

    paths = with_bundled(args, catalog_paths(args))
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
