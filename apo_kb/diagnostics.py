"""Diagnostics: every problem in user input, with its position and a stable code.

A diagnostic prints as ``path:line:col: severity code: message [json-pointer]``.
Codes are a contract: each is registered in :data:`CODES` with a one-line
meaning, documented in ``docs/errors.md`` (a test keeps the two in step), and
never renamed.

Example:
    >>> d = Diagnostic("a.yaml", 3, 5, "error", "yaml/duplicate-key", "key 'x' again", "/x")
    >>> str(d)
    "a.yaml:3:5: error yaml/duplicate-key: key 'x' again [/x]"
"""

from __future__ import annotations

import difflib
import unicodedata
from dataclasses import asdict, dataclass
from typing import Any, Final, Literal

__all__ = [
    "CODES",
    "Diagnostic",
    "Severity",
    "did_you_mean",
    "escape_pointer",
    "has_errors",
    "printable",
]

Severity = Literal["error", "warning"]

CODES: Final[dict[str, str]] = {
    # reading files
    "io/unreadable": "the file cannot be read (missing, a directory, no permission)",
    "io/encoding": "the file is not valid UTF-8",
    "io/not-regular": "the path is not a regular file (a FIFO, a device, a socket, a folder)",
    "io/outside-catalog": "a path (a link, a mesh) leads outside the catalogue's folders",
    # input limits (apo_kb.limits)
    "limit/file-size": "a file is larger than the limit",
    "limit/depth": "YAML nested deeper than the limit",
    "limit/alias-expansion": "YAML aliases expand to more values than the limit",
    "limit/values": "a YAML file holds more values than the limit",
    "limit/number-length": "a number written with more characters than the limit",
    "limit/contacts": "a configuration expands to more point contacts than the limit",
    # YAML
    "yaml/syntax": "the text is not well-formed YAML",
    "yaml/duplicate-key": "a mapping has the same key twice",
    "yaml/key-type": "a mapping key is not a plain string",
    "yaml/multiple-documents": "a file holds more than one YAML document",
    "yaml/recursive-alias": "an alias refers to a node that contains it",
    "yaml/empty": "the file holds no YAML document",
    # structure (pydantic error types, kept stable here)
    "schema/missing": "a required field is absent",
    "schema/extra-forbidden": "a field that the model does not have (often a typo)",
    "schema/type": "a value of the wrong type (number, string, list, mapping, boolean)",
    "schema/too-short": "a list with fewer items than required",
    "schema/too-long": "a list with more items than allowed",
    "schema/literal": "a value outside the allowed set of words",
    "schema/range": "a number outside its allowed range",
    "schema/pattern": "a string that does not match the required pattern (ids are snake_case)",
    "schema/invalid": "a value that fails a model-level check; the message says which",
    "schema/unknown-kind": "the envelope's kind is not one apo_kb knows",
    "schema/version": "the envelope's schema_version is not supported",
    # geometry
    "geometry/non-finite": "a coordinate is NaN or infinite",
    "geometry/zero-vector": "a normal, axis or direction of length zero",
    "geometry/coincident-points": "two consecutive polygon vertices coincide",
    "geometry/collinear": "a contact polygon has no area",
    "geometry/non-planar": "a contact polygon is not planar or not perpendicular to its normal",
    "geometry/parallel": "a direction that must not be parallel to an axis is",
    "geometry/bad-size": "a radius or length that must be positive is not",
    # the catalogue as a whole
    "catalog/empty": "the catalogue folder holds no YAML file",
    "ref/unknown": "a reference to an id that no entry of that kind has",
    "ref/duplicate-id": "two entries of one kind have the same id",
    "ref/missing-id": "a catalogue entry without an id",
    "sensing/unserved-sensor": "a sensor that no primitive serves for some feature kind",
    "ref/unknown-extends": "a sensor extends an id that no sensor has",
    "ref/extends-cycle": "sensors that extend each other in a ring",
    # expressions in templates
    "expr/syntax": "an expression that does not parse",
    "expr/unknown-name": "an expression uses an unknown name or function",
    "expr/arity": "a function called with the wrong number of arguments",
    "expr/unsupported": "an operation expressions do not allow (comparison, attribute, ...)",
    "expr/type": "a constant that is not a number (a string, a boolean)",
    "expr/domain": "an expression has no value for some parameter values in their range",
    # sensing knowledge
    "sensing/rank": "a sensing task model's features cannot measure all its DOFs to observe",
    "sensing/unobservable": "a sensing primitive's sensor cannot observe its feature kind",
    "sensing/feature-geometry": "a feature lacks the geometry its primitive needs",
    "sensing/unknown-slot": "a feature or binding names a slot the task model does not have",
    "sensing/sextuplet-mismatch": "a declared sextuplet change is not what the engine derives",
    "sensing/observe-mismatch": "declared DOFs to observe are not what the vision rule gives",
    "sensing/empty-feasible-set": "a template's feasible set is empty for some parameters in range",
    "sensing/bound-range": "a template expression gives a value outside its physical range "
    "(azimuth span over 360°, elevation beyond ±90°, a length not positive or over 1e6 mm)",
    "sensing/missing-dimension": "an instance lacks a dimension that its template needs",
    "sensing/template-mismatch": "the template an instance names does not match its operation",
    "sensing/out-of-range": "an instance's dimension is outside its template's parameter range",
    "sensing/group-mismatch": "a template's group is not the derived group of its task models",
    "sensing/scan-pitch-unused": "a depth camera's template gives scan_pitch_mm, which only "
    "a slit laser's scan uses",
    "scene/unknown-object": "a binding names an object the scene does not have",
    "scene/mesh-units": "a mesh matches the instance's dimensions only in other units (metres, "
    "inches)",
    # the fit of an instance
    "fit/interference": "an instance's dimensions give no positive clearance (interference fit)",
    "fit/clearance-mismatch": "an instance's clearance_mm is not the one its dimensions give",
    "fit/dimension-mismatch": "a scene shape's size is not the instance dimension it measures",
    "scene/mesh-missing": "a scene's mesh file does not exist",
    "scene/mesh-invalid": "a scene's mesh file is not a usable mesh (unreadable, empty, NaN, "
    "bad face indices, too large)",
    "scene/duplicate-object": "two objects of one scene have the same id",
    # the engine's checks of catalogue data
    "state/mismatch": "a contact state's example does not have the triplet or region it declares",
    "state/missing": "a contact state of the ten is absent from the catalogue",
    "state/duplicate": "two catalogue entries declare the same contact state",
    "paper/group-mismatch": "a Fig. 5 group's example pair does not give its printed sextuplets",
    "paper/group-ambiguous": "two Fig. 5 groups' examples fall into the same derived group",
}
"""Every diagnostic code apo_kb emits, with its meaning."""


@dataclass(frozen=True)
class Diagnostic:
    """One finding about user input."""

    path: str
    """File the finding is in (as given on the command line)."""

    line: int
    """1-based line; 0 when the finding is about the whole file."""

    column: int
    """1-based column; 0 when the finding is about the whole file."""

    severity: Severity
    """``error`` (the input is rejected) or ``warning``."""

    code: str
    """Stable code, one of :data:`CODES`."""

    message: str
    """What is wrong, in words, with a hint where one helps."""

    pointer: str = ""
    """JSON pointer (RFC 6901) of the offending value inside the file."""

    def __post_init__(self) -> None:
        if self.code not in CODES:
            raise ValueError(f"unregistered diagnostic code {self.code!r}")

    def __str__(self) -> str:
        where = f"{printable(self.path)}:{self.line}:{self.column}"
        tail = f" [{printable(self.pointer)}]" if self.pointer else ""
        return f"{where}: {self.severity} {self.code}: {printable(self.message)}{tail}"

    def to_dict(self) -> dict[str, Any]:
        """The diagnostic as JSON-ready data."""
        return asdict(self)


_UNPRINTABLE = {"Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp"}
"""Unicode categories escaped on output: controls, format (bidi overrides), surrogates,
private and unassigned characters, line and paragraph separators."""


def printable(text: str) -> str:
    """``text`` with every character that could move the cursor, erase, forge a new line or
    reorder the text escaped as ``\\n``, ``\\x1b``, ``\\u202e`` (user text reaches terminals).

    Example:
        >>> printable("x]\\nok\\x1b[2J")
        'x]\\\\nok\\\\x1b[2J'
    """
    if text.isprintable():
        return text
    return "".join(
        ch if unicodedata.category(ch) not in _UNPRINTABLE else ch.encode("unicode_escape").decode()
        for ch in text
    )


def has_errors(diagnostics: list[Diagnostic]) -> bool:
    """Whether any diagnostic is an error."""
    return any(d.severity == "error" for d in diagnostics)


def did_you_mean(word: str, names: list[str]) -> str:
    """A "did you mean" hint for ``word`` among ``names``, or "".

    Example:
        >>> did_you_mean("nromal", ["normal", "point"])
        "; did you mean 'normal'?"
    """
    close = difflib.get_close_matches(word, names, n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def escape_pointer(token: str | int) -> str:
    """Escape one JSON-pointer reference token (RFC 6901).

    Example:
        >>> escape_pointer("a/b~c")
        'a~1b~0c'
    """
    return str(token).replace("~", "~0").replace("/", "~1")
