"""The ``apo-kb`` command: thin subcommands over the library.

Results go to stdout, progress and logs to stderr.  Exit codes: 0 clean,
1 findings (diagnostics with errors), 2 usage, 3 internal error.  The parser is in
:mod:`~apo_kb.cli.parser`, what the subcommands share in :mod:`~apo_kb.cli.common`, the
subcommands in :mod:`~apo_kb.cli.contacts` (``analyse``, ``classify``, ``transitions``),
:mod:`~apo_kb.cli.catalog` (``validate``, ``schema``, ``docs``),
:mod:`~apo_kb.cli.planning` (``plan``) and :mod:`~apo_kb.cli.simulation` (``simulate``);
this module runs one.  Each subcommand calls one library function
(:mod:`apo_kb.api`) and prints its result through :mod:`apo_kb.report`.
"""

from __future__ import annotations

import argparse
import sys
import traceback
from collections.abc import Callable, Sequence
from typing import TextIO

from apo_kb.cli.common import (
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    UsageError,
    report_error,
)
from apo_kb.cli.parser import EVALUATOR_NAMES, RULE_SET_NAMES
from apo_kb.cli.parser import parser as _parser
from apo_kb.cluster import ClusterError
from apo_kb.outputs import OutputError

__all__ = ["EVALUATOR_NAMES", "RULE_SET_NAMES", "main"]


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    """Run ``apo-kb`` with ``argv``; return the exit code."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # argparse: --help (0) or usage error (2)
        return int(stop.code or 0)
    func: Callable[[argparse.Namespace, TextIO], int] = args.func
    try:
        return func(args, out or sys.stdout)
    except BrokenPipeError:
        return EXIT_OK
    except KeyboardInterrupt:
        print("apo-kb: interrupted; no output was changed", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (OutputError, UsageError, ClusterError) as error:
        report_error(str(error))
        return EXIT_USAGE
    except Exception:
        print("apo-kb: internal error (please report it with this trace):", file=sys.stderr)
        traceback.print_exc(file=sys.stderr)
        return EXIT_INTERNAL
