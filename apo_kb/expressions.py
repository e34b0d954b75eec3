"""Arithmetic expressions over named parameters: parsed and checked at load, evaluated safely.

Templates give bounds such as ``"180 - 2 * asin(r / (r + standoff))"``.  An
expression is parsed with Python's :mod:`ast` into a tree of a few allowed node
kinds, checked once (every name a parameter or constant, every function known
and called with the right number of arguments, no strings, comparisons,
attributes or subscripts), and evaluated by walking that tree: never with
``eval``.

Trigonometry is in degrees, as everywhere in the catalogue: ``sin(30) = 0.5``,
``asin(0.5) = 30``.

Example:
    >>> compiled, problems = compile_expression("2 * asin(r / d)", {"r", "d"})
    >>> problems, round(compiled.evaluate({"r": 1.0, "d": 2.0}), 6)
    ([], 60.0)
    >>> compile_expression("2 * radius", {"r"})[1][0].message
    "unknown name 'radius' (parameters: r)"
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Final

from apo_kb.diagnostics import did_you_mean
from apo_kb.exceptions import ApoKbError

__all__ = [
    "CONSTANTS",
    "FUNCTIONS",
    "Compiled",
    "ExpressionDomainError",
    "ExpressionProblem",
    "compile_expression",
]

Function = Callable[..., float]

FUNCTIONS: Final[dict[str, tuple[int, int | None, Function]]] = {
    "sin": (1, 1, lambda x: math.sin(math.radians(x))),
    "cos": (1, 1, lambda x: math.cos(math.radians(x))),
    "tan": (1, 1, lambda x: math.tan(math.radians(x))),
    "asin": (1, 1, lambda x: math.degrees(math.asin(x))),
    "acos": (1, 1, lambda x: math.degrees(math.acos(x))),
    "atan": (1, 1, lambda x: math.degrees(math.atan(x))),
    "atan2": (2, 2, lambda y, x: math.degrees(math.atan2(y, x))),
    "sqrt": (1, 1, math.sqrt),
    "abs": (1, 1, abs),
    "min": (2, None, min),
    "max": (2, None, max),
}
"""Functions allowed in expressions: name → (fewest arguments, most or None, function)."""

CONSTANTS: Final[dict[str, float]] = {"pi": math.pi}
"""Names with a fixed value."""

_BINARY: Final[dict[type[ast.operator], Callable[[float, float], float]]] = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: _power(a, b),
}


def _power(base: float, exponent: float) -> float:
    result = base**exponent
    if isinstance(result, complex):
        raise ValueError(f"{base} ** {exponent} is not a real number")
    return float(result)


class ExpressionDomainError(ApoKbError, ValueError):
    """An expression has no value for the given parameters (division by zero, asin(2), ...)."""


@dataclass(frozen=True)
class ExpressionProblem:
    """What is wrong with an expression, and where in its text."""

    code: str
    """Diagnostic code (``expr/...``)."""

    message: str
    """What is wrong."""

    offset: int
    """0-based character offset in the expression text."""


@dataclass(frozen=True)
class Compiled:
    """A checked expression, ready to evaluate."""

    text: str
    """The expression as written."""

    tree: ast.expr
    """Its checked syntax tree."""

    names: frozenset[str]
    """Parameter names it uses."""

    def evaluate(self, values: Mapping[str, float]) -> float:
        """Value for the given parameter values.

        Raises:
            ExpressionDomainError: when the expression has no finite value there.
            KeyError: when a parameter it uses has no value.
        """
        try:
            result = _evaluate(self.tree, values)
        except (ZeroDivisionError, ValueError, OverflowError) as error:
            raise ExpressionDomainError(f"{self.text!r} has no value here: {error}") from error
        if not math.isfinite(result) or isinstance(result, complex):
            raise ExpressionDomainError(f"{self.text!r} is not finite here")
        return float(result)


def compile_expression(
    text: str, parameters: set[str] | frozenset[str]
) -> tuple[Compiled | None, list[ExpressionProblem]]:
    """Parse and check ``text``; the names it may use are ``parameters`` and the constants."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as error:
        offset = max((error.offset or 1) - 1, 0) + (len(text) - len(text.lstrip()))
        return None, [ExpressionProblem("expr/syntax", f"not an expression: {error.msg}", offset)]
    problems: list[ExpressionProblem] = []
    used: set[str] = set()
    lead = len(text) - len(text.lstrip())
    _check(tree.body, parameters, problems, used, lead)
    if problems:
        return None, problems
    return Compiled(text, tree.body, frozenset(used)), []


def _check(
    node: ast.AST,
    parameters: set[str] | frozenset[str],
    problems: list[ExpressionProblem],
    used: set[str],
    lead: int,
) -> None:
    offset = getattr(node, "col_offset", 0) + lead

    def problem(code: str, message: str) -> None:
        problems.append(ExpressionProblem(code, message, offset))

    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, int | float):
            problem("expr/type", f"{node.value!r} is not a number")
    elif isinstance(node, ast.Name):
        if node.id in parameters:
            used.add(node.id)
        elif node.id not in CONSTANTS:
            known = ", ".join(sorted(parameters)) or "none"
            hint = did_you_mean(node.id, sorted(parameters | set(CONSTANTS)))
            problem("expr/unknown-name", f"unknown name {node.id!r} (parameters: {known}){hint}")
    elif isinstance(node, ast.BinOp):
        if type(node.op) not in _BINARY:
            problem("expr/unsupported", f"operator {type(node.op).__name__} is not allowed")
        _check(node.left, parameters, problems, used, lead)
        _check(node.right, parameters, problems, used, lead)
    elif isinstance(node, ast.UnaryOp):
        if not isinstance(node.op, ast.USub | ast.UAdd):
            problem("expr/unsupported", f"operator {type(node.op).__name__} is not allowed")
        _check(node.operand, parameters, problems, used, lead)
    elif isinstance(node, ast.Call):
        name = node.func.id if isinstance(node.func, ast.Name) else None
        if name not in FUNCTIONS:
            hint = did_you_mean(str(name), sorted(FUNCTIONS)) if name else ""
            problem(
                "expr/unknown-name", f"unknown function {name or ast.unparse(node.func)!r}{hint}"
            )
        elif node.keywords:
            problem("expr/unsupported", f"{name}() takes no keyword arguments")
        else:
            low, high, _ = FUNCTIONS[name]
            count = len(node.args)
            if count < low or (high is not None and count > high):
                if high == low:
                    want = f"{low} argument{'s' if low > 1 else ''}"
                else:
                    want = f"{low} or more arguments" if high is None else f"{low}-{high} arguments"
                problem("expr/arity", f"{name}() takes {want}, got {count}")
        for arg in node.args:
            _check(arg, parameters, problems, used, lead)
    else:
        problem("expr/unsupported", f"{type(node).__name__} is not allowed in an expression")


def _evaluate(node: ast.expr, values: Mapping[str, float]) -> float:
    if isinstance(node, ast.Constant):
        value = node.value
        assert isinstance(value, int | float)  # _check admits numbers only
        return float(value)
    if isinstance(node, ast.Name):
        return CONSTANTS[node.id] if node.id in CONSTANTS else float(values[node.id])
    if isinstance(node, ast.BinOp):
        return _BINARY[type(node.op)](_evaluate(node.left, values), _evaluate(node.right, values))
    if isinstance(node, ast.UnaryOp):
        value = _evaluate(node.operand, values)
        return -value if isinstance(node.op, ast.USub) else value
    assert isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
    return float(FUNCTIONS[node.func.id][2](*(_evaluate(a, values) for a in node.args)))
