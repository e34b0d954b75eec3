"""YAML loading: positions, duplicate keys, YAML 1.2 scalars, never an exception."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from apo_kb.contact_sets import load_configuration_text
from apo_kb.source import load_text


def test_positions_of_values_and_keys() -> None:
    doc = load_text("a:\n  b: [1, 2]\n  c: x\n", "f.yaml")
    assert doc.source.position("/a/b/1") == (2, 10)
    assert doc.source.key_positions["/a/c"] == (3, 3)
    assert doc.source.position("/a/missing") == (2, 3)


def test_yaml_12_core_scalars() -> None:
    doc = load_text(
        "[yes, no, on, off, y, true, False, ~, null, 012, 0o12, 0x1F, 1e3, .5, .inf, '1', 1:20]"
    )
    assert doc.data[:10] == ["yes", "no", "on", "off", "y", True, False, None, None, 12]
    assert doc.data[10:14] == [10, 31, 1000.0, 0.5]
    assert math.isinf(doc.data[14])
    assert doc.data[15:] == ["1", "1:20"]


def test_duplicate_keys_are_all_reported() -> None:
    doc = load_text("a: 1\nb: 2\na: 3\nb: 4\n", "f.yaml")
    assert [str(d) for d in doc.diagnostics] == [
        "f.yaml:3:1: error yaml/duplicate-key: key 'a' appears twice (first at line 1) [/a]",
        "f.yaml:4:1: error yaml/duplicate-key: key 'b' appears twice (first at line 2) [/b]",
    ]
    assert doc.data == {"a": 1, "b": 2}


def test_recursive_alias() -> None:
    doc = load_text("&a [1, *a]\n", "f.yaml")
    assert [d.code for d in doc.diagnostics] == ["yaml/recursive-alias"]


def test_pointer_escaping() -> None:
    doc = load_text("'a/b': {'c~d': 1}\n")
    assert doc.source.position("/a~1b/c~0d") == (1, 16)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=200))
def test_random_bytes_never_raise(data: bytes) -> None:
    text = data.decode("utf-8", errors="replace")
    loaded = load_configuration_text(text, "g.yaml")
    assert loaded.contacts is not None or loaded.diagnostics


yaml_leaf = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-5, 5),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.sampled_from(["contact-configuration", "point", "normal", "cylinder"]),
)
yaml_tree = st.recursive(
    yaml_leaf,
    lambda children: st.one_of(
        st.lists(children, max_size=4),
        st.dictionaries(
            st.sampled_from(
                [
                    "schema_version",
                    "kind",
                    "contacts",
                    "point",
                    "normal",
                    "polygon",
                    "cylinder",
                    "axis",
                    "radius",
                    "contact",
                    "towards",
                    "x",
                ]
            ),
            children,
            max_size=5,
        ),
    ),
    max_leaves=20,
)


@settings(max_examples=400, deadline=None)
@given(yaml_tree)
def test_random_yaml_trees_never_raise(tree: object) -> None:
    import yaml

    document = {"schema_version": 1, "kind": "contact-configuration", "contacts": tree}
    for data in (tree, document):
        text = yaml.safe_dump(data)
        loaded = load_configuration_text(text, "g.yaml")
        assert loaded.contacts is not None or loaded.diagnostics
