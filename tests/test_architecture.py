"""The import direction of docs/architecture.md, read from the source (issue 11).

Each package or top-level module of ``apo_kb`` sits in a layer; a module imports only
from its own layer and the layers below.  The imports that still point up are listed in
:data:`KNOWN_UPWARD` with the step of the restructuring that removes each, and the list
must be exact: a new upward import fails, and so does an entry no longer needed.
"""

from __future__ import annotations

import ast

from tests.conftest import ROOT

PACKAGE = ROOT / "apo_kb"

LAYERS: list[set[str]] = [
    {"tolerance", "limits", "diagnostics"},
    {"exceptions", "parallel", "cluster"},
    {"source", "expressions", "outputs", "contact", "variants"},
    {"models"},
    {"templates"},
    {"kb"},
    {"contact_sets", "schemas"},
    {"transitions"},
    {"facts", "instance", "serving"},
    {"sensor_geometry"},
    {"derivation"},
    {"primitives"},
    {"rules"},
    {"planning"},
    {"sensing"},
    {"api", "docgen", "reporters", "report"},
    {"cli", "apo_kb"},
]
"""The layers, lowest first (docs/architecture.md); ``apo_kb`` is the package's
``__init__``, which re-exports the public API."""

KNOWN_UPWARD: dict[tuple[str, str], str] = {
    ("apo_kb.kb", "rules"): "KnowledgeBase.validate runs the rules (late import): step 2",
}
"""(module, unit it imports) → why it still points up, and the step that removes it."""

NOT_THE_CATALOGUE: dict[str, set[str]] = {
    "contact": {"kb", "contact_sets", "models"},
    "transitions": {"kb", "contact_sets"},
}
"""Units that compute on values and must not read the catalogue (``facts`` reads it for
them; for ``transitions``, issue 11, step 2)."""


def _unit(module: str) -> str:
    """The package or top-level module of ``apo_kb`` a dotted module name belongs to."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "apo_kb"


def _imports() -> set[tuple[str, str]]:
    """(importing module, imported unit) for every import of ``apo_kb`` in the package,
    late imports inside functions included; ``from apo_kb import __version__`` reads the
    version only and is left out."""
    found = set()
    for path in PACKAGE.rglob("*.py"):
        module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names: list[str] = []
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                if node.module == "apo_kb" and {a.name for a in node.names} == {"__version__"}:
                    continue
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            for name in names:
                if name == "apo_kb" or name.startswith("apo_kb."):
                    found.add((module, _unit(name)))
    return found


def _layer(unit: str) -> int:
    for index, layer in enumerate(LAYERS):
        if unit in layer:
            return index
    raise AssertionError(f"{unit} is in no layer: add it to LAYERS and docs/architecture.md")


def test_every_unit_of_the_package_has_a_layer() -> None:
    units = {p.stem for p in PACKAGE.glob("*.py")} | {
        p.parent.name for p in PACKAGE.glob("*/__init__.py")
    }
    for unit in units - {"__init__"}:
        _layer(unit)


def test_imports_point_down_the_layers() -> None:
    upward = {
        (module, unit)
        for module, unit in _imports()
        if unit != "apo_kb" and _layer(unit) > _layer(_unit(module))
    }
    assert upward == set(KNOWN_UPWARD), (
        f"new: {sorted(upward - set(KNOWN_UPWARD))}; "
        f"no longer needed: {sorted(set(KNOWN_UPWARD) - upward)}"
    )


def test_only_the_entry_points_import_the_package_root() -> None:
    assert {m for m, unit in _imports() if unit == "apo_kb"} <= {"apo_kb"}


def test_the_sensor_model_does_not_import_the_planner() -> None:
    """Issue 11, step 1: the simulated sensor and the fits build on the sensor-geometry
    layer, not on planning (only the simulated execution runs a plan)."""
    for module, unit in _imports():
        if module in (
            "apo_kb.sensing.lrf",
            "apo_kb.sensing.depth_camera",
            "apo_kb.sensing.bodies",
            "apo_kb.sensing.events",
        ):
            assert unit != "planning", module
        if module.startswith("apo_kb.sensor_geometry"):
            assert _layer(unit) <= _layer("sensor_geometry"), (module, unit)


def test_contact_and_transitions_do_not_read_the_catalogue() -> None:
    imports = _imports()
    for owner, forbidden in NOT_THE_CATALOGUE.items():
        assert not {(m, u) for m, u in imports if _unit(m) == owner and u in forbidden}
