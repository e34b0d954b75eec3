"""The ``apo-kb`` argument parser: every subcommand, its options and its help."""

from __future__ import annotations

import argparse
from collections.abc import Callable

from apo_kb import __version__
from apo_kb.cli import catalog, contacts, derivation, planning, simulation
from apo_kb.limits import LIMITS
from apo_kb.reporters import REPORTERS

__all__ = ["EVALUATOR_NAMES", "RULE_SET_NAMES", "parser"]

# kept in step with apo_kb.planning.evaluation.EVALUATORS and
# apo_kb.transitions.enumerate.RULE_SETS by tests/test_cli.py, so that --help needs neither
EVALUATOR_NAMES = ("accuracy", "joint-probability", "success-probability")
RULE_SET_NAMES = (
    "one-new-element",
    "physical",
    "stop-and-entry",
    "translations-only",
    "unheld-entries",
)


def _jobs_option(p: argparse.ArgumentParser, shared: str) -> None:
    """``--jobs N`` and ``--dask ADDRESS``: worker processes, or a Dask cluster's workers,
    that share the command's ``shared`` (instances, trials)."""
    p.add_argument(
        "--jobs",
        type=_bounded(*LIMITS_CLI["jobs"]),
        default=None,
        help=f"worker processes that share the {shared} (default: one per core); the output "
        "does not depend on their number",
    )
    p.add_argument(
        "--dask",
        metavar="ADDRESS",
        help=f"share the {shared} among the workers of the Dask scheduler at ADDRESS "
        "(tcp://host:8786), or of a local cluster of --jobs workers with 'local'; needs "
        "pip install 'apo-kb[dask]'; the output is the same",
    )


def _bounded(low: int, high: int) -> Callable[[str], int]:
    """An argparse type: a whole number from ``low`` to ``high``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{value} is outside {low}..{high}")
        return value

    return parse


def _length(text: str) -> float:
    """An argparse type: a length in millimetres, positive and finite, within the limit."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not 0 < value <= LIMITS.length_mm[1]:
        raise argparse.ArgumentTypeError(f"{text} is not a length in (0, {LIMITS.length_mm[1]:g}]")
    return value


def _sigma(text: str) -> float:
    """An argparse type: a standard deviation, finite and not negative."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not 0 <= value <= LIMITS.length_mm[1]:
        raise argparse.ArgumentTypeError(
            f"{text} is not a deviation in [0, {LIMITS.length_mm[1]:g}]"
        )
    return value


def _derivation_options(p: argparse.ArgumentParser) -> None:
    """What ``contacts`` and ``task derive`` share: the scene, the object, the tolerance."""
    p.add_argument(
        "scene_source",
        metavar="SCENE",
        help="a scene file (YAML), or the id of a scene of the catalogue",
    )
    p.add_argument("--object", required=True, metavar="ID", help="the manipulated object")
    p.add_argument(
        "--scene", metavar="ENTRY", help="which scene of the file (when it holds several)"
    )
    p.add_argument(
        "--carries",
        action="append",
        default=[],
        metavar="ID",
        help="an object fixed to the manipulated one, which moves with it (repeatable)",
    )
    p.add_argument(
        "--tolerance-mm",
        type=_length,
        default=None,
        metavar="T",
        help="surfaces facing each other at most T apart touch (default 0.2; set it above "
        "the fit's clearance and below the gaps that are not contacts)",
    )
    p.add_argument(
        "--id", metavar="ID", help="id of the configuration (contacts) or of the task (derive)"
    )


LIMITS_CLI: dict[str, tuple[int, int]] = {
    "trials": (1, LIMITS.trials),
    "seed": (0, LIMITS.seed),
    "max_observations": (1, LIMITS.max_observations),
    "candidates": (1, LIMITS.simulated_candidates),
    "jobs": (1, LIMITS.jobs),
    "first_trial": (0, LIMITS.trials),
}
"""Ranges of the numeric options (argparse rejects anything outside with exit 2)."""


def parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="apo-kb", description="Task-oriented visual sensing strategies for robot assembly."
    )
    parser.add_argument("--version", action="version", version=f"apo-kb {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    fmt = argparse.ArgumentParser(add_help=False)
    fmt.add_argument("--format", choices=("text", "json"), default="text", help="output format")
    cat = argparse.ArgumentParser(add_help=False)
    cat.add_argument(
        "--catalog",
        action="append",
        default=[],
        metavar="PATH",
        help="a catalogue folder or file, added to the bundled catalogue (repeatable)",
    )
    cat.add_argument(
        "--no-bundled",
        action="store_true",
        help="leave the bundled catalogue out (then --catalog names the whole catalogue)",
    )
    meshes = argparse.ArgumentParser(add_help=False)
    meshes.add_argument(
        "--mesh-root",
        action="append",
        default=[],
        metavar="DIR",
        help="also allow scene meshes inside DIR (repeatable; default: only inside the catalogue)",
    )

    p = sub.add_parser("analyse", parents=[fmt], help=contacts.cmd_analyse.__doc__)
    p.add_argument("files", nargs="+", metavar="FILE", help="contact-configuration YAML files")
    p.set_defaults(func=contacts.cmd_analyse)

    p = sub.add_parser("classify", parents=[fmt, cat], help=contacts.cmd_classify.__doc__)
    p.add_argument("initial", metavar="INITIAL", help="initial contact-configuration file")
    p.add_argument("final", metavar="FINAL", help="final contact-configuration file")
    p.set_defaults(func=contacts.cmd_classify)

    p = sub.add_parser("transitions", parents=[fmt, cat], help=contacts.cmd_transitions.__doc__)
    p.add_argument(
        "--extended",
        action="store_true",
        help="planar and cylindrical surfaces with one rotation (default: polyhedral, translation)",
    )
    p.add_argument(
        "--rules",
        choices=RULE_SET_NAMES,
        default="physical",
        help="enumeration rule set (default: physical)",
    )
    p.add_argument(
        "--arc",
        choices=("open", "closed"),
        default="open",
        help="half cylinder contact model for --extended (default: open)",
    )
    p.add_argument(
        "--rich",
        action="store_true",
        help="with --extended: side faces may also touch on one half (slower)",
    )
    p.add_argument("--graphml", metavar="FILE", help="also write the graph as GraphML")
    p.add_argument("--node-link", metavar="FILE", help="also write the graph as node-link JSON")
    p.set_defaults(func=contacts.cmd_transitions)

    p = sub.add_parser("schema", help=catalog.cmd_schema.__doc__)
    schema_sub = p.add_subparsers(dest="action", required=True)
    e = schema_sub.add_parser("export", help="write schemas/<kind>/v1.json for every kind")
    e.add_argument("--check", action="store_true", help="fail on drift instead of writing")
    e.add_argument("--out", metavar="DIR", help="folder to write to (default: schemas/)")
    e.set_defaults(func=catalog.cmd_schema)

    ops = argparse.ArgumentParser(add_help=False)
    ops.add_argument(
        "instances",
        nargs="*",
        metavar="INSTANCE",
        help="task-instance ids, or task-instance YAML files (default: all)",
    )
    ops.add_argument(
        "--scratch", action="store_true", help="plan from scratch, without sensing task models"
    )
    ops.add_argument(
        "--sensor",
        metavar="ID",
        help="plan with this sensor instead of the instance's; 'any': with every sensor of "
        "the catalogue, keeping the best predicted",
    )

    p = sub.add_parser("plan", parents=[ops, cat, meshes], help=planning.cmd_plan.__doc__)
    p.add_argument(
        "--evaluate",
        choices=EVALUATOR_NAMES,
        default="success-probability",
        help="evaluation function (default: success-probability)",
    )
    p.add_argument("--format", choices=("text", "json", "yaml"), default="text")
    p.add_argument("-o", "--out", metavar="FILE", help="write the strategy (json or yaml) here")
    p.add_argument("--svg", metavar="FILE", help="one instance: draw the candidates from above")
    p.add_argument(
        "--sweep",
        metavar="DIM=V1,V2,...",
        help="one instance: the feasible theta as dimension DIM takes each value",
    )
    _jobs_option(p, "instances")
    p.set_defaults(func=planning.cmd_plan)

    p = sub.add_parser("simulate", parents=[ops, cat, meshes], help=simulation.cmd_simulate.__doc__)
    p.add_argument(
        "--trials",
        type=_bounded(*LIMITS_CLI["trials"]),
        default=200,
        help="trials per candidate (default 200)",
    )
    p.add_argument(
        "--seed", type=_bounded(*LIMITS_CLI["seed"]), default=0, help="random seed (default 0)"
    )
    p.add_argument(
        "--max-observations",
        type=_bounded(*LIMITS_CLI["max_observations"]),
        default=3,
        help="observations the loop may make (default 3)",
    )
    p.add_argument(
        "--candidates",
        type=_bounded(*LIMITS_CLI["candidates"]),
        default=3,
        help="the chosen pose and this many minus one runners-up (default 3)",
    )
    _jobs_option(p, "trials")
    p.add_argument(
        "--first-trial",
        type=_bounded(*LIMITS_CLI["first_trial"]),
        default=0,
        help="number the trials from this one (default 0): runs of --trials N with "
        "--first-trial 0, N, 2N, ... add up to one run of all their trials",
    )
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("-o", "--out", metavar="FILE", help="also write the report as JSON")
    p.add_argument("--svg", metavar="FILE", help="plot predicted against observed success")
    p.add_argument(
        "--fixed-ray-phase",
        action="store_true",
        help="cast the rays where the planned pose puts them in every trial (default: each "
        "trial shifts them along the slit by a random fraction of their spacing)",
    )
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="show a progress bar on stderr (default: only when stderr is a terminal)",
    )
    p.set_defaults(func=simulation.cmd_simulate)

    p = sub.add_parser("docs", help=catalog.cmd_docs.__doc__)
    docs_sub = p.add_subparsers(dest="action", required=True)
    b = docs_sub.add_parser("build", parents=[cat, meshes], help="generate the site")
    b.add_argument("-o", "--out", required=True, metavar="DIR", help="output folder")
    b.set_defaults(func=catalog.cmd_docs)

    p = sub.add_parser("contacts", parents=[fmt, cat, meshes], help=derivation.cmd_contacts.__doc__)
    _derivation_options(p)
    p.add_argument(
        "--reference-point",
        type=derivation.vector,
        default=None,
        metavar="X,Y,Z",
        help="the object's reference point (default: its origin, where its pose puts it)",
    )
    p.add_argument(
        "--rotation-axis",
        type=derivation.vector,
        default=[0.0, 0.0, 1.0],
        metavar="X,Y,Z",
        help="axis of the one allowed rotation (default: vertical)",
    )
    p.add_argument("-o", "--out", metavar="FILE", help="write the contact-configuration file here")
    p.set_defaults(func=derivation.cmd_contacts)

    p = sub.add_parser("task", help="task models from geometry")
    task_sub = p.add_subparsers(dest="action", required=True)
    d = task_sub.add_parser(
        "derive", parents=[fmt, cat, meshes], help=derivation.cmd_task_derive.__doc__
    )
    _derivation_options(d)
    d.add_argument(
        "--approach",
        type=derivation.vector,
        required=True,
        metavar="DX,DY,DZ",
        help="direction the object moves in to be assembled (e.g. 0,0,-1: down)",
    )
    d.add_argument(
        "--shape-family",
        choices=("rectangular_block", "cylinder", "blade", "gear", "pinned_shaft"),
        default=None,
        help="the object's typical shape (default: from its shape or mesh)",
    )
    d.add_argument("--sensor", default="lrf", metavar="ID", help="sensor of the instance")
    d.add_argument(
        "--back-off-mm",
        type=_length,
        default=None,
        metavar="D",
        help="how far back along the approach the object starts in the instance's scene "
        "(default: the longest final contact's stretch along the approach and 5 mm more)",
    )
    d.add_argument(
        "--clearance-mm",
        type=_length,
        default=None,
        metavar="C",
        help="the clearance per side (default: from the task model and the dimensions, "
        "else the final contacts' smallest gap)",
    )
    d.add_argument(
        "--object-sigma-mm",
        type=_sigma,
        default=None,
        metavar="S",
        help="the environment object's position error (default 0.1)",
    )
    d.add_argument(
        "--robot-sigma-mm",
        type=_sigma,
        default=None,
        metavar="S",
        help="the robot's position error (default 0.03)",
    )
    d.add_argument(
        "--rotation-sigma-deg",
        type=_sigma,
        default=None,
        metavar="S",
        help="the object's rotation error about the vertical (default 0)",
    )
    d.add_argument(
        "-o",
        "--out",
        metavar="FOLDER",
        help="write the drafts into this new (or empty) folder, as a catalogue folder",
    )
    d.set_defaults(func=derivation.cmd_task_derive)

    p = sub.add_parser("validate", parents=[cat, meshes], help=catalog.cmd_validate.__doc__)
    p.add_argument(
        "paths",
        nargs="*",
        metavar="PATH",
        help="files or folders to check, in the context of the catalogue (added to it; only "
        "their problems are reported; default: check the whole catalogue)",
    )
    p.add_argument(
        "--format",
        choices=sorted(REPORTERS),
        default="text",
        help="text, json, github (workflow annotations) or sarif (SARIF 2.1.0)",
    )
    p.set_defaults(func=catalog.cmd_validate)
    return parser
