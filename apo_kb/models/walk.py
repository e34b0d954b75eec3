"""Walk a validated model for fields marked in their annotations (references, expressions)."""

from __future__ import annotations

from collections.abc import Iterator
from types import UnionType
from typing import Annotated, Any, TypeVar, Union, get_args, get_origin

from pydantic import BaseModel

from apo_kb.diagnostics import escape_pointer

__all__ = ["marked_values"]

M = TypeVar("M")


def _marks(annotation: Any, marker: type[M]) -> tuple[list[M], Any]:
    """Markers found on ``annotation`` (through Annotated and Optional), and the inner type."""
    found: list[M] = []
    while True:
        origin = get_origin(annotation)
        if origin is Annotated:
            args = get_args(annotation)
            found += [a for a in args[1:] if isinstance(a, marker)]
            annotation = args[0]
        elif origin in (Union, UnionType):
            members = [a for a in get_args(annotation) if a is not type(None)]
            if len(members) != 1:
                return found, annotation
            annotation = members[0]
        else:
            return found, annotation


def marked_values(
    model: BaseModel, marker: type[M], pointer: str = ""
) -> Iterator[tuple[str, Any, M]]:
    """Yield ``(json_pointer, value, marker)`` for every field value carrying ``marker``.

    Lists and dicts of marked values are walked item by item; nested models
    recursively.

    Example:
        >>> from apo_kb.models.common import RefTo
        >>> from apo_kb.models.primitive import SensingPrimitive
        >>> p = SensingPrimitive(id="e", feature="straight_edge", sensors=["lrf"],
        ...                      measures="perpendicular_in_plane")
        >>> [(ptr, v, m.kind) for ptr, v, m in marked_values(p, RefTo)]
        [('/sensors/0', 'lrf', 'sensor')]
    """
    for name, info in type(model).model_fields.items():
        value = getattr(model, name)
        if value is None:
            continue
        yield from _walk(
            value, info.annotation, marker, f"{pointer}/{escape_pointer(name)}", info.metadata
        )


def _walk(
    value: Any, annotation: Any, marker: type[M], pointer: str, extra: list[Any] | None = None
) -> Iterator[tuple[str, Any, M]]:
    marks, inner = _marks(annotation, marker)
    marks += [m for m in (extra or []) if isinstance(m, marker)]
    if isinstance(value, BaseModel):
        yield from marked_values(value, marker, pointer)
        return
    for mark in marks:
        yield pointer, value, mark
    origin = get_origin(inner)
    if isinstance(value, list) and origin is list:
        (item_type,) = get_args(inner)
        for index, item in enumerate(value):
            yield from _walk(item, item_type, marker, f"{pointer}/{index}")
    elif isinstance(value, dict) and origin is dict:
        _, item_type = get_args(inner)
        for key, item in value.items():
            yield from _walk(item, item_type, marker, f"{pointer}/{escape_pointer(key)}")
