"""Pydantic validation of loaded documents, with errors as positioned diagnostics."""

from __future__ import annotations

from types import UnionType
from typing import Annotated, Any, Final, TypeVar, Union, get_args, get_origin

from pydantic import BaseModel, Tag, ValidationError

from apo_kb.diagnostics import Diagnostic, did_you_mean, escape_pointer
from apo_kb.source import Document

__all__ = ["fields_at", "validate_document"]

M = TypeVar("M", bound=BaseModel)

_TYPE_CODES: Final[dict[str, str]] = {
    "missing": "schema/missing",
    "extra_forbidden": "schema/extra-forbidden",
    "too_short": "schema/too-short",
    "too_long": "schema/too-long",
    "literal_error": "schema/literal",
    "enum": "schema/literal",
    "string_pattern_mismatch": "schema/pattern",
    "string_too_long": "schema/too-long",
    "finite_number": "geometry/non-finite",
    "greater_than": "schema/range",
    "greater_than_equal": "schema/range",
    "less_than": "schema/range",
    "less_than_equal": "schema/range",
    "value_error": "schema/invalid",
    "assertion_error": "schema/invalid",
}
"""Pydantic error types → stable apo_kb codes; type errors of any kind are ``schema/type``."""


def _code(error_type: str) -> str:
    if error_type in _TYPE_CODES:
        return _TYPE_CODES[error_type]
    if error_type == "union_tag_invalid":
        return "schema/literal"
    if error_type.endswith(("_type", "_parsing")):
        return "schema/type"
    return "schema/invalid"


def _is_union_tag(part: str) -> bool:
    """Tags of discriminated unions contain a hyphen; field names are snake_case, never do."""
    return "-" in part


def validate_document(document: Document, model: type[M]) -> tuple[M | None, list[Diagnostic]]:
    """Validate a loaded document against ``model``; every error becomes a diagnostic."""
    try:
        return model.model_validate(document.data), []
    except ValidationError as error:
        return None, [_diagnostic(document, model, e) for e in error.errors(include_url=False)]


def _diagnostic(document: Document, model: type[BaseModel], error: Any) -> Diagnostic:
    loc: tuple[int | str, ...] = tuple(error["loc"])
    # A discriminated union repeats the tag in loc; keep only real keys of the data.
    pointer = _data_pointer(document.data, loc)
    code = _code(error["type"])
    if loc == ("schema_version",) and error["type"] == "literal_error":
        code = "schema/version"
    elif loc == ("kind",) and error["type"] == "literal_error":
        code = "schema/unknown-kind"
    message = str(error["msg"])
    if error["type"] == "extra_forbidden":
        names = fields_at(model, loc[:-1])
        message = f"unknown field {loc[-1]!r}" + did_you_mean(str(loc[-1]), names)
    elif error["type"] == "missing":
        message = f"missing required field {loc[-1]!r}"
    elif error["type"] in ("too_short", "too_long"):
        ctx = error.get("ctx", {})
        bound = ctx.get("min_length" if error["type"] == "too_short" else "max_length")
        word = "at least" if error["type"] == "too_short" else "at most"
        noun = "item" if bound == 1 else "items"
        message = f"expected {word} {bound} {noun}, got {ctx.get('actual_length')}"
    elif error["type"] == "union_tag_invalid":
        ctx = error.get("ctx", {})
        field = str(ctx.get("discriminator", "")).strip("'")
        message = f"{field} {ctx.get('tag')!r} is not one of {ctx.get('expected_tags')}"
        pointer += f"/{escape_pointer(field)}" if field else ""
    elif error["type"] in ("value_error", "assertion_error"):
        message = message.removeprefix("Value error, ").removeprefix("Assertion failed, ")
    elif error["type"] == "model_type" and not loc:
        got = _describe(error.get("input"))
        message = f"the file must be a mapping with schema_version and kind, got {got}"
    elif code == "schema/type":
        message = f"{message}, got {_describe(error.get('input'))}"
    return document.source.diagnostic(
        code, message, pointer, at_key=error["type"] == "extra_forbidden"
    )


def _data_pointer(data: Any, loc: tuple[int | str, ...]) -> str:
    """Pointer of ``loc`` in the data, skipping loc parts that are union tags, not keys."""
    tokens: list[str] = []
    node = data
    for index, part in enumerate(loc):
        following = loc[index + 1] if index + 1 < len(loc) else None
        if (
            isinstance(node, dict)
            and part not in node
            and (following in node or node.get("type") == part)
        ):
            continue  # a discriminated union's tag value, not a key
        if isinstance(node, dict) and isinstance(part, str) and part in node:
            tokens.append(escape_pointer(part))
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            tokens.append(str(part))
            node = node[part]
        elif isinstance(part, str) and _is_union_tag(part):
            continue
        else:
            tokens.append(escape_pointer(part))
            node = None
    return "".join(f"/{t}" for t in tokens)


def fields_at(model: type[BaseModel], loc: tuple[int | str, ...]) -> list[str]:
    """Field names of the model that stands at ``loc`` inside ``model`` ([] if none)."""
    current: Any = model
    for part in loc:
        current = _unwrap(current, part)
        if isinstance(part, int):
            args = get_args(current)
            current = args[0] if get_origin(current) is list and args else None
        elif isinstance(current, type) and issubclass(current, BaseModel):
            if part not in current.model_fields and _literal_type(current) == part:
                continue  # the union member chosen by its tag, not a field
            field = current.model_fields.get(part)
            current = field.annotation if field is not None else None
        if current is None:
            return []
    current = _unwrap(current, None)
    if isinstance(current, type) and issubclass(current, BaseModel):
        return list(current.model_fields)
    return []


def _unwrap(annotation: Any, tag: int | str | None) -> Any:
    """Strip Annotated and Optional; in a tagged union, pick the member named ``tag``."""
    while True:
        origin = get_origin(annotation)
        if origin is Annotated:
            annotation = get_args(annotation)[0]
        elif origin in (Union, UnionType):
            members = [m for m in get_args(annotation) if m is not type(None)]
            tagged = [m for m in members if _tag_of(m) == tag]
            if tagged:
                return get_args(tagged[0])[0]
            literal = [m for m in members if _literal_type(m) == tag]  # discriminator "type"
            if literal:
                return literal[0]
            if len(members) == 1:
                annotation = members[0]
            else:
                return annotation
        else:
            return annotation


def _literal_type(member: Any) -> Any:
    """The value of a model's ``type: Literal[...]`` field, if it has one."""
    if isinstance(member, type) and issubclass(member, BaseModel) and "type" in member.model_fields:
        args = get_args(member.model_fields["type"].annotation)
        return args[0] if len(args) == 1 else None
    return None


def _tag_of(member: Any) -> str | None:
    if get_origin(member) is Annotated:
        for meta in get_args(member)[1:]:
            if isinstance(meta, Tag):
                return meta.tag
    return None


def _describe(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, str):
        return f"the string {value!r}"
    return f"{type(value).__name__} {value!r}"
