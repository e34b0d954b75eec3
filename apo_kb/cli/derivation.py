"""``apo-kb contacts`` and ``apo-kb task derive``: contacts and draft task models from a
scene's geometry (:func:`apo_kb.api.derive_contacts`, :func:`apo_kb.api.derive_task`)."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TextIO, TypeVar

from apo_kb.cli.common import EXIT_FINDINGS, EXIT_OK, emit_diagnostics, load_kb, report_error
from apo_kb.diagnostics import has_errors
from apo_kb.exceptions import ApoKbError, InvalidInputError
from apo_kb.kb import KnowledgeBase
from apo_kb.outputs import Inputs, OutputError, OutputSet, folder_refusal, write_new_folder
from apo_kb.report.structured import structured_text

__all__ = ["cmd_contacts", "cmd_task_derive", "vector"]

T = TypeVar("T")


def vector(text: str) -> list[float]:
    """``X,Y,Z`` as three finite numbers (an argparse type: a bad value exits 2)."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected three numbers X,Y,Z, got {text!r}")
    return values


def _derived(command: str, run: Callable[[], T], out: TextIO) -> T | None:
    """``run()``, or None after reporting why it could not derive: a scene file's
    diagnostics on ``out``, any other input problem as one line on stderr."""
    try:
        return run()
    except InvalidInputError as error:
        emit_diagnostics(error.diagnostics, out)
    except ApoKbError as error:
        report_error(f"{command}: {error}")
    return None


def _inputs(kb: KnowledgeBase, args: argparse.Namespace) -> Inputs:
    """What the run reads: the catalogue, and the scene file (its meshes are read through
    it, and a folder of drafts must not replace it)."""
    scene = Path(args.scene_source)
    return kb.inputs() | Inputs.of(files=[scene] if scene.exists() else [])


def cmd_contacts(args: argparse.Namespace, out: TextIO) -> int:
    """Derive the contact configuration of a scene's object from its shapes and meshes."""
    from apo_kb.api import derive_contacts
    from apo_kb.derivation.states import analysed
    from apo_kb.report.catalog_yaml import catalog_file

    kb = load_kb(args)
    if has_errors(kb.diagnostics):
        emit_diagnostics(kb.diagnostics, out)
        return EXIT_FINDINGS
    with OutputSet(_inputs(kb, args)) as outputs:
        target = outputs.open(args.out)
        found = _derived(
            "contacts",
            lambda: derive_contacts(
                args.scene_source,
                args.object,
                entry=args.scene,
                carries=args.carries,
                tolerance_mm=args.tolerance_mm,
                reference_point=args.reference_point,
                rotation_axis=args.rotation_axis,
                kb=kb,
                mesh_roots=args.mesh_root,
            ),
            out,
        )
        if found is None:
            return EXIT_FINDINGS
        analysis = _derived("contacts", lambda: analysed(found.configuration), out)
        if analysis is None:
            return EXIT_FINDINGS
        for note in found.notes:
            print(f"apo-kb: contacts: {note}", file=sys.stderr)
        configuration = found.configuration
        if args.id:
            configuration = configuration.model_copy(update={"id": args.id})
        tolerance = found.tolerance_mm
        comment = (
            f"Derived by apo-kb contacts: {args.object} in {args.scene or args.scene_source}, "
            f"gap tolerance {tolerance:g} mm.\n"
            f"Sextuplet {tuple(analysis.sextuplet)}; gaps (mm) {found.gaps_mm}."
        )
        text = catalog_file(configuration, comment)
        if target is not None:
            target.commit(text)
            print(
                f"wrote {args.out}: {len(configuration.contacts)} contacts, sextuplet "
                f"{tuple(analysis.sextuplet)}",
                file=sys.stderr,
            )
        if args.format == "json":
            record = {**found.to_dict(), "analysis": analysis.to_dict()}
            print(structured_text(record, "json", indent=1), file=out)
        elif target is None:
            print(text, end="", file=out)
    return EXIT_OK


def cmd_task_derive(args: argparse.Namespace, out: TextIO) -> int:
    """Derive the contact states, transitions and a draft task model and instance from a
    scene as assembled and the approach direction."""
    from apo_kb.api import derive_task
    from apo_kb.derivation.task import DEFAULT_UNCERTAINTY
    from apo_kb.models.task_instance import Uncertainty
    from apo_kb.report.catalog_yaml import derived_task_files
    from apo_kb.report.text import derived_task_text

    kb = load_kb(args)
    if has_errors(kb.diagnostics):
        emit_diagnostics(kb.diagnostics, out)
        return EXIT_FINDINGS
    inputs = _inputs(kb, args)
    refusal = folder_refusal(Path(args.out), inputs) if args.out else None
    if refusal is not None:  # refused before the work, as every output is
        raise OutputError(f"{args.out}: refused: {refusal}; nothing was written")
    given = {
        "object_position_sigma_mm": args.object_sigma_mm,
        "robot_position_sigma_mm": args.robot_sigma_mm,
        "object_rotation_sigma_deg": args.rotation_sigma_deg,
    }
    given = {k: v for k, v in given.items() if v is not None}
    uncertainty = (
        Uncertainty.model_validate({**DEFAULT_UNCERTAINTY.model_dump(), **given}) if given else None
    )
    task = _derived(
        "task derive",
        lambda: derive_task(
            args.scene_source,
            args.object,
            approach=args.approach,
            entry=args.scene,
            kb=kb,
            mesh_roots=args.mesh_root,
            carries=args.carries,
            tolerance_mm=args.tolerance_mm,
            task_id=args.id,
            family=args.shape_family,
            sensor=args.sensor,
            back_off_mm=args.back_off_mm,
            clearance_mm=args.clearance_mm,
            uncertainty=uncertainty,
        ),
        out,
    )
    if task is None:
        return EXIT_FINDINGS
    files = derived_task_files(task, Path(args.out or "."))
    if args.out:
        write_new_folder(Path(args.out), files, inputs)
    if args.format == "json":
        record = {**task.to_dict(), "files": sorted(files) if args.out else []}
        print(structured_text(record, "json", indent=1), file=out)
    else:
        print(derived_task_text(task, args.out, sorted(files)), file=out)
    return EXIT_OK
