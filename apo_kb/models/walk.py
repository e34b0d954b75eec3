"""Walk a validated model for fields marked in their annotations (references, expressions)."""

from __future__ import annotations

import functools
from collections.abc import Hashable, Iterator
from types import UnionType
from typing import Annotated, Any, Literal, TypeVar, Union, cast, get_args, get_origin

from pydantic import BaseModel

from apo_kb.diagnostics import escape_pointer

__all__ = ["marked_values"]

M = TypeVar("M")


def _marks(annotation: Any, marker: type[M]) -> tuple[list[M], Any]:
    """Markers found on ``annotation`` (through Annotated and Optional), and the inner type
    (worked out once per annotation and marker)."""
    try:
        found, inner = _cached_marks(annotation, cast(Hashable, marker))
    except TypeError:  # an annotation that cannot be hashed
        found, inner = _find_marks(annotation, marker)
    return list(found), inner


@functools.lru_cache(maxsize=1024)
def _cached_marks(annotation: Any, marker: Any) -> tuple[tuple[Any, ...], Any]:
    return _find_marks(annotation, marker)


def _find_marks(annotation: Any, marker: type[M]) -> tuple[tuple[M, ...], Any]:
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
                return tuple(found), annotation
            annotation = members[0]
        else:
            return tuple(found), annotation


@functools.lru_cache(maxsize=256)
def _fields(
    model: type[BaseModel], marker: type[Any]
) -> tuple[tuple[str, Any, tuple[Any, ...]], ...]:
    """The fields of ``model`` whose values may carry ``marker`` (name, annotation, the
    field's own metadata), the others left out: a model's fields are walked for every
    entry, and most of them hold plain numbers."""
    return tuple(
        (name, info.annotation, tuple(info.metadata))
        for name, info in model.model_fields.items()
        if any(isinstance(m, marker) for m in info.metadata)
        or _may_carry(info.annotation, marker, frozenset())
    )


def _may_carry(annotation: Any, marker: type[Any], seen: frozenset[Any]) -> bool:
    """Whether a value of ``annotation`` may carry ``marker``: it is marked, or holds a
    model or a type that may (an annotation it cannot tell, such as ``Any``, may)."""
    found, inner = _marks(annotation, marker)
    if found:
        return True
    if isinstance(inner, type) and issubclass(inner, BaseModel):
        if inner in seen:
            return True
        return any(
            any(isinstance(m, marker) for m in info.metadata)
            or _may_carry(info.annotation, marker, seen | {inner})
            for info in inner.model_fields.values()
        )
    if get_origin(inner) is Literal:
        return False
    args = get_args(inner)
    if args:
        return any(_may_carry(a, marker, seen) for a in args if a is not type(None))
    return inner is Any or not isinstance(inner, type)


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
    for name, annotation, metadata in _fields(type(model), cast(Hashable, marker)):
        value = getattr(model, name)
        if value is None:
            continue
        yield from _walk(
            value, annotation, marker, f"{pointer}/{escape_pointer(name)}", list(metadata)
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
