"""YAML loading that keeps the line and column of every value.

PyYAML composes the text into nodes that carry marks; this module builds plain
Python values from those nodes itself, so that

* every value has a JSON pointer and a position (:class:`SourceMap`);
* duplicate keys are errors, not silently overwritten;
* plain scalars follow the YAML 1.2 core schema: only ``true``/``false`` are
  booleans and ``no``, ``on``, ``y`` stay strings, so a YAML 1.1 surprise
  cannot slip into a typed field; ``012`` is the integer 12, ``1:20`` a string;
* problems become :class:`~apo_kb.diagnostics.Diagnostic` objects, collected,
  never exceptions;
* input is bounded (:data:`~apo_kb.limits.LIMITS`): only regular files of at most
  ``file_bytes`` are read (a FIFO or a device is refused before it is opened, so it
  cannot block), nesting, the values aliases expand to and the length of numbers
  are limited, each as a ``limit/*`` diagnostic.

Why one module of about 400 lines: the node walk, the position map and the limits
work on the same composed nodes in one pass; split, every part would need PyYAML's
node internals.

Example:
    >>> doc = load_text("a:\\n  - 1\\n  - no\\n", "x.yaml")
    >>> doc.data, doc.source.position("/a/1")
    ({'a': [1, 'no']}, (3, 5))
"""

from __future__ import annotations

import math
import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from apo_kb.diagnostics import Diagnostic, escape_pointer
from apo_kb.exceptions import ApoKbError
from apo_kb.limits import LIMITS

__all__ = ["Document", "InputRefusedError", "SourceMap", "load_file", "load_text", "read_regular"]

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
        raw = read_regular(Path(path), LIMITS.file_bytes)
    except InputRefusedError as refused:
        return _failed(name, refused.code, refused.message)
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


class InputRefusedError(ApoKbError, ValueError):
    """A path that is not read: not a regular file, or larger than its limit."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code
        """The diagnostic code (``io/not-regular`` or ``limit/file-size``)."""
        self.message = message
        """What is wrong."""


def read_regular(path: Path, limit: int) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes.

    The file is checked with ``stat`` before it is opened (a FIFO would block the open)
    and opened without blocking; at most ``limit + 1`` bytes are read, so a file that
    grows while it is read cannot exhaust memory.

    Raises:
        OSError: when the file cannot be read.
        InputRefusedError: when it is not a regular file or is larger than ``limit``.
    """
    info = path.stat()
    if not stat.S_ISREG(info.st_mode):
        kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
        raise InputRefusedError("io/not-regular", f"cannot read it: it is {kind}")
    if info.st_size > limit:
        raise InputRefusedError("limit/file-size", _too_large(info.st_size, limit))
    handle = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    with os.fdopen(handle, "rb") as stream:
        if not stat.S_ISREG(os.fstat(handle).st_mode):  # replaced since the stat above
            raise InputRefusedError("io/not-regular", "cannot read it: it is not a regular file")
        raw = stream.read(limit + 1)
    if len(raw) > limit:
        raise InputRefusedError("limit/file-size", _too_large(len(raw), limit))
    return raw


def _too_large(size: int, limit: int) -> str:
    return f"the file has {size:,} bytes or more; the limit is {limit:,}"


def _failed(name: str, code: str, message: str) -> Document:
    return Document(None, SourceMap(name), [Diagnostic(name, 0, 0, "error", code, message)])


def load_text(text: str, path: str = "<string>") -> Document:
    """Load one YAML document from text, keeping positions and collecting problems."""
    source = SourceMap(path)
    diagnostics: list[Diagnostic] = []
    too_deep = _too_deep(text)
    if too_deep is not None:
        message = f"the YAML is nested more than {LIMITS.yaml_depth} levels deep"
        line, column = too_deep
        diagnostics.append(Diagnostic(path, line, column, "error", "limit/depth", message))
        return Document(None, source, diagnostics)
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
    except yaml.reader.ReaderError as error:  # a character YAML does not allow
        line, column = _line_column(text, error.position)
        code = f"U+{error.character:04X}" if isinstance(error.character, int) else "a byte"
        message = f"character {code} is not allowed in YAML (control characters must be escaped)"
        diagnostics.append(Diagnostic(path, line, column, "error", "yaml/syntax", message))
        return Document(None, source, diagnostics)
    except yaml.YAMLError as error:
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


_MAYBE_DEEP = re.compile(rf"^[ \t?:\-\[{{]{{{LIMITS.yaml_depth},}}", re.MULTILINE)
"""A line that starts with at least ``yaml_depth`` indentation or indicator characters: the
only way block-style YAML can nest that deep."""


def _too_deep(text: str) -> tuple[int, int] | None:
    """Where ``text`` first nests deeper than ``LIMITS.yaml_depth``, or None.

    Composers recurse once per level (libyaml's in C, where a deep enough file overflows
    the stack and kills the process), so depth is measured first on the parser's events,
    which need no recursion.  The pass runs only when the text could be that deep at all.
    """
    brackets = text.count("[") + text.count("{")
    if brackets <= LIMITS.yaml_depth and not _MAYBE_DEEP.search(text):
        return None
    depth = 0
    try:
        for event in yaml.parse(text, Loader=_FastLoader):
            if isinstance(event, yaml.CollectionStartEvent):
                depth += 1
                if depth > LIMITS.yaml_depth:
                    mark = event.start_mark
                    return (mark.line + 1, mark.column + 1) if mark else (1, 1)
            elif isinstance(event, yaml.CollectionEndEvent):
                depth -= 1
    except yaml.YAMLError:
        return None  # composing reports the syntax error with its position
    return None


def _line_column(text: str, position: int) -> tuple[int, int]:
    """1-based line and column of character ``position`` of ``text``."""
    before = text[:position]
    return before.count("\n") + 1, position - (before.rfind("\n") + 1) + 1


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
        self.values = 0  # values built so far
        self.aliased = 0  # of those, built again through an alias
        self.built: set[int] = set()  # nodes built at least once
        self.stopped = ""  # the limit code that stopped the build, if any

    def _limit(self, code: str, message: str, pointer: str) -> None:
        if not self.stopped:
            self.stopped = code
            self.diagnostics.append(self.source.diagnostic(code, message, pointer))

    def _at(self, mark: tuple[int, int], code: str, message: str, pointer: str) -> None:
        line, column = mark
        self.diagnostics.append(
            Diagnostic(self.source.path, line, column, "error", code, message, pointer)
        )

    def build(self, node: yaml.Node, pointer: str, active: set[int], depth: int = 0) -> Any:
        if self.stopped:
            return None
        self.source.positions.setdefault(
            pointer, (node.start_mark.line + 1, node.start_mark.column + 1)
        )
        self.values += 1
        if id(node) in self.built:
            self.aliased += 1
        self.built.add(id(node))
        if depth > LIMITS.yaml_depth:
            message = f"the YAML is nested more than {LIMITS.yaml_depth} levels deep"
            self._limit("limit/depth", message, pointer)
            return None
        if self.aliased > LIMITS.alias_values:
            message = f"aliases expand to more than {LIMITS.alias_values:,} values"
            self._limit("limit/alias-expansion", message, pointer)
            return None
        if self.values > LIMITS.yaml_values:
            message = f"the file holds more than {LIMITS.yaml_values:,} values"
            self._limit("limit/values", message, pointer)
            return None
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
            if len(node.value) > LIMITS.number_digits and node.tag == _PLAIN:
                value = _scalar(node, numbers=False)
                if not isinstance(value, str):
                    message = (
                        f"a number of {len(node.value):,} characters; "
                        f"the limit is {LIMITS.number_digits}"
                    )
                    self._at(self.source.position(pointer), "limit/number-length", message, pointer)
                    return None
            return _scalar(node)
        active = active | {id(node)}
        if isinstance(node, yaml.SequenceNode):
            return [
                self.build(item, f"{pointer}/{index}", active, depth + 1)
                for index, item in enumerate(node.value)
            ]
        assert isinstance(node, yaml.MappingNode)
        result: dict[str, Any] = {}
        for key_node, value_node in node.value:
            scalar = isinstance(key_node, yaml.ScalarNode)
            key = _scalar(key_node, numbers=len(key_node.value) <= 40) if scalar else None
            key_mark = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
            if not isinstance(key, str):
                if scalar:
                    message = f"mapping key {key_node.value[:40]!r} is not a string; quote it"
                else:
                    what = "list" if isinstance(key_node, yaml.SequenceNode) else "mapping"
                    message = f"a mapping key must be a plain string, not a {what}"
                self._at(key_mark, "yaml/key-type", message, pointer)
                continue
            child = f"{pointer}/{escape_pointer(key)}"
            if key in result:
                first = self.source.key_positions.get(child, (0, 0))
                message = f"key {key!r} appears twice (first at line {first[0]})"
                self._at(key_mark, "yaml/duplicate-key", message, child)
                continue
            self.source.key_positions[child] = key_mark
            result[key] = self.build(value_node, child, active, depth + 1)
        return result


def _scalar(node: yaml.ScalarNode, numbers: bool = True) -> Any:
    """YAML 1.2 core-schema value of a scalar; quoted and explicitly tagged str stay strings.

    With ``numbers`` false, a plain number is returned as ``0`` instead of being converted
    (to tell that it is one without converting a text of any length).
    """
    text: str = node.value
    if node.tag != _PLAIN:  # quoted, block, or explicitly tagged: a string
        return text
    if text in _NULL:
        return None
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    if not numbers and any(p.match(text) for p in (_INT, _OCT, _HEX, _FLOAT)):
        return 0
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
