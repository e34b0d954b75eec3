"""``apo-kb analyse``, ``classify`` and ``transitions``: contact analysis, the vision rule
and the transition graph."""

from __future__ import annotations

import argparse
import sys
from typing import TextIO

from apo_kb.api import analyse, classify, transition_report
from apo_kb.cli.common import EXIT_FINDINGS, EXIT_OK, checked_catalog, emit_diagnostics, usage
from apo_kb.exceptions import InvalidInputError
from apo_kb.outputs import OutputSet
from apo_kb.report.structured import diagnostics_record, structured_text
from apo_kb.report.text import analysis_text, classification_text, transition_table_text

__all__ = ["cmd_analyse", "cmd_classify", "cmd_transitions"]


def cmd_analyse(args: argparse.Namespace, out: TextIO) -> int:
    """Analyse contact-configuration files: sextuplet, subspaces, region."""
    status = EXIT_OK
    for path in args.files:
        try:
            result = analyse(path)
        except InvalidInputError as error:
            status = EXIT_FINDINGS
            if args.format == "json":
                record = diagnostics_record(error.diagnostics, path=path)
                print(structured_text(record, "json"), file=out)
            else:
                emit_diagnostics(error.diagnostics, out)
            continue
        if args.format == "json":
            print(structured_text({"path": path, **result.to_dict()}, "json"), file=out)
        else:
            print(analysis_text(path, result), file=out)
    return status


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
            print(structured_text(diagnostics_record(problems), "json"), file=out)
        else:
            emit_diagnostics(problems, out)
        return EXIT_FINDINGS
    kb = checked_catalog(args, out)
    if kb is None:
        return EXIT_FINDINGS
    result = classify(analyses[0], analyses[1], kb=kb)
    if args.format == "json":
        print(structured_text(result.to_dict(), "json"), file=out)
    else:
        print(classification_text(result.need, result.group), file=out)
    return EXIT_OK


def cmd_transitions(args: argparse.Namespace, out: TextIO) -> int:
    """Enumerate the possible transitions, classify them, print the table."""
    if args.rich and not args.extended:
        return usage("transitions", "--rich goes with --extended")
    kb = checked_catalog(args, out)
    if kb is None:
        return EXIT_FINDINGS
    with OutputSet(kb.inputs()) as outputs:
        graphml, node_link = outputs.open(args.graphml), outputs.open(args.node_link)
        name = ("extended-rich" if args.rich else "extended") if args.extended else "polyhedral"
        print(f"enumerating {name} transitions ...", file=sys.stderr)
        report = transition_report(
            kb, extended=args.extended, arc=args.arc, rich=args.rich, rules=args.rules
        )
        if args.format == "json":
            print(structured_text(report.to_dict(), "json"), file=out)
        else:
            print(transition_table_text(report.table, report.names, report.paper), file=out)
        if graphml:
            graphml.commit(report.table.graphml())
        if node_link:
            node_link.commit(report.table.node_link() + "\n")
    return EXIT_OK
