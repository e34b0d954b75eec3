"""Catalogue files written by apo_kb (derived configurations, draft task models and
instances) in the style of the bundled ones: the schema line first, vectors and short
mappings on one line, fields that keep their default left out.

Example:
    >>> from apo_kb.models.contact_configuration import ContactConfiguration
    >>> c = ContactConfiguration(schema_version=1, kind="contact-configuration", id="free")
    >>> print(catalog_file(c), end="")
    # yaml-language-server: $schema=../../schemas/contact-configuration/v1.json
    schema_version: 1
    kind: contact-configuration
    id: free
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml
from pydantic import BaseModel

if TYPE_CHECKING:
    from apo_kb.derivation.task import DerivedTask
    from apo_kb.models.scene import Scene

__all__ = ["catalog_file", "derived_task_files", "entries_file"]


class _Dumper(yaml.SafeDumper):
    """Block style, but a list of numbers or a mapping of scalars on one line."""


def _flow_when_flat(dumper: yaml.SafeDumper, data: Any) -> yaml.Node:
    flat = all(not isinstance(v, list | dict) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flat)


def _mapping(dumper: yaml.SafeDumper, data: dict[str, Any]) -> yaml.Node:
    flat = len(data) <= 4 and all(not isinstance(v, list | dict) for v in data.values())
    return dumper.represent_mapping("tag:yaml.org,2002:map", data.items(), flow_style=flat)


class _Block(dict[str, Any]):
    """A mapping written in block style however small (the file's top level)."""


def _block(dumper: yaml.SafeDumper, data: _Block) -> yaml.Node:
    return dumper.represent_mapping("tag:yaml.org,2002:map", data.items(), flow_style=False)


_Dumper.add_representer(list, _flow_when_flat)
_Dumper.add_representer(dict, _mapping)
_Dumper.add_representer(_Block, _block)


def _header(kind: str, comment: str) -> str:
    lines = [f"# yaml-language-server: $schema=../../schemas/{kind}/v1.json"]
    lines += [f"# {line}" if line else "#" for line in comment.splitlines()]
    return "\n".join(lines) + "\n"


def _dump(record: dict[str, Any]) -> str:
    return str(
        yaml.dump(_Block(record), Dumper=_Dumper, sort_keys=False, width=92, allow_unicode=True)
    )


def _record(model: BaseModel) -> dict[str, Any]:
    data: dict[str, Any] = model.model_dump(mode="json", exclude_defaults=True)
    return data


def catalog_file(model: BaseModel, comment: str = "") -> str:
    """A single-entry catalogue file (a ``contact-configuration``) for ``model``, with
    ``comment`` lines after the schema line."""
    record = _record(model)
    kind = str(model.model_dump()["kind"])  # every file model has a kind
    head = {"schema_version": record.pop("schema_version", 1), "kind": record.pop("kind", kind)}
    return _header(kind, comment) + _dump({**head, **record})


def entries_file(kind: str, entries: Sequence[BaseModel], comment: str = "") -> str:
    """A catalogue file of ``kind`` holding ``entries``."""
    record = {"schema_version": 1, "kind": kind, "entries": [_record(e) for e in entries]}
    return _header(kind, comment) + _dump(record)


def derived_task_files(task: DerivedTask, folder: Path) -> dict[str, str]:
    """The files of ``apo-kb task derive -o FOLDER``: the scene before the motion, the task
    instance and, when no catalogue task model matched, the draft task model and its two
    configurations, by path in ``folder``.  The scene's mesh paths are rewritten to lead
    from ``folder/scenes/`` to the same files."""
    why = (
        "Derived by apo-kb task derive from the geometry: a draft to review before it joins\n"
        "a catalogue."
    )
    scene = _relocated(task.scene, task.mesh_folder or Path.cwd(), folder / "scenes")
    files = {
        f"scenes/{scene.id}.yaml": entries_file("scene", [scene], why),
        f"instances/{task.instance.id}.yaml": entries_file("task-instance", [task.instance], why),
    }
    if task.task_model is not None:
        files[f"tasks/{task.task_model.id}.yaml"] = entries_file(
            "task-model", [task.task_model], why
        )
        for config_id, configuration in task.configurations.items():
            files[f"configurations/{config_id}.yaml"] = catalog_file(configuration, why)
    return files


def _relocated(scene: Scene, source: Path, target: Path) -> Scene:
    """The scene with its mesh paths, relative to ``source``, made relative to ``target``."""
    objects = []
    for obj in scene.objects:
        if obj.shape.type == "mesh":
            where = (source / obj.shape.path).resolve()
            relative = Path(os.path.relpath(where, target.resolve())).as_posix()
            obj = obj.model_copy(update={"shape": obj.shape.model_copy(update={"path": relative})})
        objects.append(obj)
    return scene.model_copy(update={"objects": objects})
