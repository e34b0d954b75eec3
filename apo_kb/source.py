"""YAML loading that keeps the line and column of every value.

PyYAML composes the text into nodes that carry marks; this module builds plain
Python values from those nodes itself, so that

* every value has a JSON pointer and a position (:class:`SourceMap`);
* duplicate keys are errors, not silently overwritten;
* plain scalars follow the YAML 1.2 core schema: only ``true``/``false`` are
  booleans and ``no``, ``on``, ``y`` stay strings, so a YAML 1.1 surprise
  cannot slip into a typed field; ``012`` is the integer 12, ``1:20`` a string;
* problems become :class:`~apo_kb.diagnostics.Diagnostic` objects, collected,
  never exceptions.

Example:
    >>> doc = load_text("a:\\n  - 1\\n  - no\\n", "x.yaml")
    >>> doc.data, doc.source.position("/a/1")
    ({'a': [1, 'no']}, (3, 5))
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from apo_kb.diagnostics import Diagnostic, escape_pointer

__all__ = ["Document", "SourceMap", "load_file", "load_text"]

_INT = re.compile(r"[-+]?[0-9]+\Z")
_OCT = re.compile(r"0o[0-7]+\Z")
_HEX = re.compile(r"0x[0-9a-fA-F]+\Z")
_FLOAT = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?\Z")
_INF = re.compile(r"[-+]?\.(inf|Inf|INF)\Z")
_NAN = re.compile(r"\.(nan|NaN|NAN)\Z")
_NULL = {"", "~", "null", "Null", "NULL"}
_TRUE = {"true", "True", "TRUE"}
_FALSE = {"false", "False", "FALSE"}


@dataclass
class SourceMap:
    """Positions (1-based line and column) of the values of one document, by JSON pointer."""

    path: str
    """The file, as the user named it."""

    file: Path | None = None
    """The file on disk, when the text came from one."""

    positions: dict[str, tuple[int, int]] = field(default_factory=dict)
    """JSON pointer → (line, column) of the value (for mapping keys: of the key)."""

    key_positions: dict[str, tuple[int, int]] = field(default_factory=dict)
    """JSON pointer of a mapping entry → (line, column) of its key."""

    text_columns: dict[str, int] = field(default_factory=dict)
    """For one-line scalars: the column of the first character of the text (after a quote)."""

    def text_position(self, pointer: str, offset: int) -> tuple[int, int]:
        """Position of character ``offset`` of the scalar at ``pointer`` (its start if unknown)."""
        line, column = self.position(pointer)
        if pointer in self.text_columns:
            return line, self.text_columns[pointer] + offset
        return line, column

    def position(self, pointer: str) -> tuple[int, int]:
        """Position of the value at ``pointer``, or of its nearest ancestor that exists."""
        probe = pointer
        while True:
            if probe in self.positions:
                return self.positions[probe]
            if not probe:
                return (1, 1)
            probe = probe.rsplit("/", 1)[0]

    def diagnostic(
        self, code: str, message: str, pointer: str = "", *, at_key: bool = False
    ) -> Diagnostic:
        """An error diagnostic at ``pointer`` (the key's position when ``at_key``)."""
        if at_key and pointer in self.key_positions:
            line, column = self.key_positions[pointer]
        else:
            line, column = self.position(pointer)
        return Diagnostic(self.path, line, column, "error", code, message, pointer)


@dataclass
class Document:
    """A loaded YAML document: plain data, positions, and the problems found."""

    data: Any
    """The value, built from plain dicts, lists, str, int, float, bool and None."""

    source: SourceMap
    """Where each value stands in the file."""

    diagnostics: list[Diagnostic]
    """Problems found while reading; when any, ``data`` is what could be read."""


def load_file(path: Path | str, display: str | None = None) -> Document:
    """Read and load one YAML file; unreadable files give a diagnostic, never an exception."""
    name = display if display is not None else str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as error:
        reason = error.strerror or type(error).__name__
        return _failed(name, "io/unreadable", f"cannot read the file: {reason}")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        return _failed(name, "io/encoding", f"not UTF-8 (byte {error.start}): {error.reason}")
    document = load_text(text, name)
    document.source.file = Path(path)
    return document


def _failed(name: str, code: str, message: str) -> Document:
    return Document(None, SourceMap(name), [Diagnostic(name, 0, 0, "error", code, message)])


def load_text(text: str, path: str = "<string>") -> Document:
    """Load one YAML document from text, keeping positions and collecting problems."""
    source = SourceMap(path)
    diagnostics: list[Diagnostic] = []
    try:
        try:
            nodes = list(yaml.compose_all(text, Loader=_FastLoader))
        except yaml.YAMLError:
            nodes = list(yaml.compose_all(text, Loader=_Loader))  # raises with a clearer message
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        line, column = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        problem = error.problem or "malformed YAML"
        context = f" ({error.context})" if error.context else ""
        diagnostics.append(
            Diagnostic(path, line, column, "error", "yaml/syntax", f"{problem}{context}")
        )
        return Document(None, source, diagnostics)
    except yaml.YAMLError as error:  # e.g. a reader error for control characters
        diagnostics.append(Diagnostic(path, 1, 1, "error", "yaml/syntax", str(error)))
        return Document(None, source, diagnostics)
    if not nodes:
        diagnostics.append(Diagnostic(path, 1, 1, "error", "yaml/empty", "the file is empty"))
        return Document(None, source, diagnostics)
    if len(nodes) > 1:
        mark = nodes[1].start_mark
        diagnostics.append(
            Diagnostic(
                path,
                mark.line + 1,
                mark.column + 1,
                "error",
                "yaml/multiple-documents",
                f"{len(nodes)} documents in one file; put each in a file of its own",
            )
        )
    builder = _Builder(source, diagnostics)
    data = builder.build(nodes[0], "", set())
    return Document(data, source, diagnostics)


_PLAIN = "tag:apo-kb,2026:plain"


def _plain_resolve(self: Any, kind: Any, value: Any, implicit: Any) -> Any:
    """Mark untagged plain scalars so that this module resolves them (YAML 1.2)."""
    if kind is yaml.ScalarNode and implicit[0]:
        return _PLAIN
    return yaml.resolver.Resolver.resolve(self, kind, value, implicit)  # type: ignore[no-untyped-call]


class _Loader(yaml.SafeLoader):
    """PyYAML's pure-Python composer: its error messages are the clearer ones."""

    resolve = _plain_resolve


class _FastLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """libyaml's composer when PyYAML has it: about ten times faster, the same marks."""

    resolve = _plain_resolve


class _Builder:
    """Turns composed nodes into plain values, recording positions and problems."""

    def __init__(self, source: SourceMap, diagnostics: list[Diagnostic]) -> None:
        self.source = source
        self.diagnostics = diagnostics

    def _at(self, mark: tuple[int, int], code: str, message: str, pointer: str) -> None:
        line, column = mark
        self.diagnostics.append(
            Diagnostic(self.source.path, line, column, "error", code, message, pointer)
        )

    def build(self, node: yaml.Node, pointer: str, active: set[int]) -> Any:
        self.source.positions.setdefault(
            pointer, (node.start_mark.line + 1, node.start_mark.column + 1)
        )
        if id(node) in active:
            self.diagnostics.append(
                self.source.diagnostic(
                    "yaml/recursive-alias", "an alias refers to a node that contains it", pointer
                )
            )
            return None
        if isinstance(node, yaml.ScalarNode):
            if node.start_mark.line == node.end_mark.line:
                quoted = 1 if node.style in ("'", '"') else 0
                self.source.text_columns[pointer] = node.start_mark.column + 1 + quoted
            return _scalar(node)
        active = active | {id(node)}
        if isinstance(node, yaml.SequenceNode):
            return [
                self.build(item, f"{pointer}/{index}", active)
                for index, item in enumerate(node.value)
            ]
        assert isinstance(node, yaml.MappingNode)
        result: dict[str, Any] = {}
        for key_node, value_node in node.value:
            key = _scalar(key_node) if isinstance(key_node, yaml.ScalarNode) else None
            key_mark = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
            if not isinstance(key, str):
                message = f"mapping key {key_node.value!r} is not a string; quote it"
                self._at(key_mark, "yaml/key-type", message, pointer)
                continue
            child = f"{pointer}/{escape_pointer(key)}"
            if key in result:
                first = self.source.key_positions.get(child, (0, 0))
                message = f"key {key!r} appears twice (first at line {first[0]})"
                self._at(key_mark, "yaml/duplicate-key", message, child)
                continue
            self.source.key_positions[child] = key_mark
            result[key] = self.build(value_node, child, active)
        return result


def _scalar(node: yaml.ScalarNode) -> Any:
    """YAML 1.2 core-schema value of a scalar; quoted and explicitly tagged str stay strings."""
    text: str = node.value
    if node.tag != _PLAIN:  # quoted, block, or explicitly tagged: a string
        return text
    if text in _NULL:
        return None
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    if _INT.match(text):
        return int(text)
    if _OCT.match(text):
        return int(text[2:], 8)
    if _HEX.match(text):
        return int(text[2:], 16)
    if _FLOAT.match(text):
        return float(text)
    if _INF.match(text):
        return -math.inf if text.startswith("-") else math.inf
    if _NAN.match(text):
        return math.nan
    return text
