"""Sensing task models ("templates") compiled at load into typed objects, and bound to
an instance's dimensions.

A :class:`~apo_kb.models.sensing_task.SensingTaskModel` holds its positions, sizes and
feasible ranges as expression text.  :func:`compile_template` turns one into a
:class:`CompiledTemplate` of the same shape whose expressions are compiled, read by
attribute (a renamed field fails mypy here, not planning at run time);
:meth:`CompiledTemplate.bind` evaluates them at parameter values and checks every value
(its physical range, each range's min against its max, the azimuth's span).  The
planner binds a template with it, and ``validate`` binds each template across its
parameter ranges with it, so what validates binds when planning.

The paper calls these *sensing task models*; the catalogue's kind is
``sensing-task-model``.  "Template" is the short name used in the code and the CLI.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from apo_kb.expressions import Compiled, ExpressionDomainError
from apo_kb.models.sensing_task import Feature, SensingTaskModel, span_problem, value_problem

__all__ = [
    "RANGES",
    "BindingProblem",
    "BoundFeature",
    "BoundTemplate",
    "CompiledExpression",
    "CompiledFeature",
    "CompiledRange",
    "CompiledTemplate",
    "compile_template",
]

RANGES = ("theta_deg", "standoff_mm", "elevation_deg")
"""The feasible position set's ranges, in the order they are bound."""


@dataclass(frozen=True)
class CompiledExpression:
    """One compiled expression of a template and where it is in the entry."""

    pointer: str
    """JSON pointer of the expression inside the template's entry."""

    compiled: Compiled
    """The compiled expression."""


@dataclass(frozen=True)
class CompiledRange:
    """A feasible range: its two bounds, compiled."""

    min: CompiledExpression
    """Lower bound."""

    max: CompiledExpression
    """Upper bound."""

    @property
    def pointer(self) -> str:
        """JSON pointer of the range (the bounds' parent)."""
        return self.min.pointer.rpartition("/")[0]


@dataclass(frozen=True)
class CompiledFeature:
    """A template's feature with its position and size compiled."""

    model: Feature
    """The feature as written (id, slot, primitive, direction or normal)."""

    at_mm: tuple[CompiledExpression, CompiledExpression, CompiledExpression]
    """Its centre's coordinates in the task frame."""

    size_mm: CompiledExpression
    """Its size."""


@dataclass(frozen=True)
class CompiledTemplate:
    """A sensing task model with every expression compiled, in the model's shape."""

    model: SensingTaskModel
    """The template as written."""

    features: tuple[CompiledFeature, ...]
    """Its features."""

    ranges: dict[str, CompiledRange]
    """The feasible ranges by name (:data:`RANGES`)."""

    scan_length_mm: CompiledExpression
    """The scan's length."""

    rotation_lever_mm: CompiledExpression | None
    """The rotation's lever (None when the rotation is not observed)."""

    scan_pitch_mm: CompiledExpression | None = None
    """The largest step between the scan's lines the features need (None: not given)."""

    def bind(self, values: Mapping[str, float]) -> BoundTemplate | list[BindingProblem]:
        """The template's values at the parameter ``values``, or every problem found: an
        expression without a value there (``expr/domain``), a value beyond its physical
        range (``sensing/bound-range``), a range whose min exceeds its max
        (``sensing/empty-feasible-set``), an azimuth range wider than allowed
        (``sensing/bound-range``).  Problems are in the template's order."""
        problems: list[BindingProblem] = []

        def value(e: CompiledExpression) -> float | None:
            try:
                v = e.compiled.evaluate(values)
            except ExpressionDomainError as error:
                problems.append(BindingProblem("expr/domain", e.pointer, str(error)))
                return None
            problem = value_problem(e.pointer, v)
            if problem:
                message = f"{e.compiled.text!r} gives {problem}"
                problems.append(BindingProblem("sensing/bound-range", e.pointer, message))
                return None
            return v

        features = []
        for f in self.features:
            x, y, z = (value(e) for e in f.at_mm)
            size = value(f.size_mm)
            if x is not None and y is not None and z is not None and size is not None:
                features.append(BoundFeature(f.model, (x, y, z), size))
        ranges: dict[str, tuple[float, float]] = {}
        for name in RANGES:
            r = self.ranges[name]
            low, high = value(r.min), value(r.max)
            if low is None or high is None:
                continue
            if low > high:
                message = f"{name} is empty: min {low:g} > max {high:g}"
                problems.append(BindingProblem("sensing/empty-feasible-set", r.pointer, message))
            elif name == "theta_deg" and (problem := span_problem(low, high)):
                problems.append(BindingProblem("sensing/bound-range", r.pointer, problem))
            else:
                ranges[name] = (low, high)
        scan = value(self.scan_length_mm)
        lever = None if self.rotation_lever_mm is None else value(self.rotation_lever_mm)
        pitch = None if self.scan_pitch_mm is None else value(self.scan_pitch_mm)
        if problems:
            return problems
        assert scan is not None
        return BoundTemplate(features, ranges, scan, lever, pitch)


@dataclass(frozen=True)
class BindingProblem:
    """Why a template has no usable value at some parameter values."""

    code: str
    """The diagnostic code (``expr/domain``, ``sensing/bound-range``,
    ``sensing/empty-feasible-set``)."""

    pointer: str
    """JSON pointer, inside the template's entry, of the expression or range."""

    message: str
    """What is wrong (without the parameter values, which the caller knows)."""


@dataclass(frozen=True)
class BoundFeature:
    """A template's feature at bound parameter values."""

    model: Feature
    """The feature as written."""

    at_mm: tuple[float, float, float]
    """Its centre in the task frame."""

    size_mm: float
    """Its size."""


@dataclass(frozen=True)
class BoundTemplate:
    """A template's values at parameter values: every one in its physical range."""

    features: list[BoundFeature]
    """Its features."""

    ranges: dict[str, tuple[float, float]]
    """The feasible ranges by name (:data:`RANGES`), each non-empty."""

    scan_length_mm: float
    """The scan's length."""

    rotation_lever_mm: float | None
    """The rotation's lever (None when the rotation is not observed)."""

    scan_pitch_mm: float | None = None
    """The largest step between the scan's lines the features need (None: not given)."""


def compile_template(
    template: SensingTaskModel, expressions: Mapping[str, Compiled | None]
) -> CompiledTemplate | None:
    """The template with its expressions compiled.  ``expressions`` holds every expression
    of the entry by JSON pointer, as compiled at load (None where it did not compile: the
    template is then None too, and its diagnostics say why).

    Raises:
        AssertionError: the model's expressions and those read here differ (a field added
            to or renamed in the model without this function following: a bug, found by
            loading any template).
    """
    read: set[str] = set()

    def at(pointer: str) -> CompiledExpression | None:
        assert pointer in expressions, f"{pointer} is not an expression of the template"
        read.add(pointer)
        c = expressions[pointer]
        return None if c is None else CompiledExpression(pointer, c)

    def bounds(pointer: str) -> CompiledRange | None:
        low, high = at(f"{pointer}/min"), at(f"{pointer}/max")
        return None if low is None or high is None else CompiledRange(low, high)

    features = []
    for i, f in enumerate(template.features):
        x, y, z = (at(f"/features/{i}/at_mm/{k}") for k in range(len(f.at_mm)))
        size = at(f"/features/{i}/size_mm")
        if x is not None and y is not None and z is not None and size is not None:
            features.append(CompiledFeature(f, (x, y, z), size))
    ranges = {name: bounds(f"/feasible_positions/{name}") for name in RANGES}
    scan = at("/feasible_positions/scan_length_mm")
    has_lever = template.observe.rotation_lever_mm is not None
    lever = at("/observe/rotation_lever_mm") if has_lever else None
    has_pitch = template.feasible_positions.scan_pitch_mm is not None
    pitch = at("/feasible_positions/scan_pitch_mm") if has_pitch else None
    assert read == set(expressions), f"not read: {sorted(set(expressions) - read)}"
    complete = {name: r for name, r in ranges.items() if r is not None}
    if len(features) < len(template.features) or len(complete) < len(RANGES) or scan is None:
        return None
    if (has_lever and lever is None) or (has_pitch and pitch is None):
        return None
    return CompiledTemplate(template, tuple(features), complete, scan, lever, pitch)
