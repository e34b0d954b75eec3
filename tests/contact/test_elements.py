"""Planar and cylindrical face contacts expanded into point contacts."""

from __future__ import annotations

import pytest

from apo_kb.contact import (
    ContactSet,
    DegenerateGeometryError,
    analyse,
    cylinder_contacts,
    face_contacts,
)


def _triplet(points: object, normals: object) -> tuple[int, int, int]:
    return analyse(ContactSet.from_arrays(points, normals)).translation.triplet


@pytest.mark.parametrize(
    ("case", "arc", "triplet"),
    [
        ("none", "open", (3, 0, 0)),
        ("full", "open", (1, 0, 2)),
        ("half", "open", (1, 2, 0)),
        ("half", "closed", (1, 1, 1)),
    ],
)
def test_the_three_cylinder_cases(case: str, arc: str, triplet: tuple[int, int, int]) -> None:
    points, normals = cylinder_contacts([0, 0, 0], [0, 0, 1], 2.0, 3.0, case, [1, 0, 0], arc=arc)
    assert _triplet(points, normals) == triplet


def test_closed_half_constrains_the_direction_across_the_half() -> None:
    points, normals = cylinder_contacts(
        [0, 0, 0], [0, 0, 1], 2.0, 3.0, "half", [1, 0, 0], arc="closed"
    )
    t = analyse(ContactSet.from_arrays(points, normals)).translation
    assert abs(t.constraining[0] @ [0, 1, 0]) == pytest.approx(1.0)
    assert abs(t.detaching[0] @ [1, 0, 0]) == pytest.approx(1.0)


def test_half_contact_can_move_away_from_its_side() -> None:
    """Normals of a hole touching on the +x side point to -x: the peg may leave towards -x."""
    _, normals = cylinder_contacts([0, 0, 0], [0, 0, 1], 2.0, 3.0, "half", [1, 0, 0])
    assert (normals @ [-1, 0, 0] >= 0).all()


def test_shaft_normals_point_away_from_the_axis() -> None:
    points, normals = cylinder_contacts([0, 0, 0], [0, 0, 1], 2.0, 0.0, "full", surface="shaft")
    assert len(points) == 8
    assert ((points[:, :2] * normals[:, :2]).sum(axis=1) > 0).all()


def test_oblique_axis_full_contact() -> None:
    points, normals = cylinder_contacts([0, 0, 0], [1, 1, 1], 1.0, 2.0, "full")
    t = analyse(ContactSet.from_arrays(points, normals)).translation
    assert t.triplet == (1, 0, 2)
    assert abs(t.maintaining[0] @ [1, 1, 1]) == pytest.approx(3**0.5)


@pytest.mark.parametrize(
    ("polygon", "code"),
    [
        ([[0, 0, 0], [1, 0, 0]], "collinear"),
        ([[0, 0, 0], [0, 0, 0], [1, 1, 0]], "coincident-points"),
        ([[0, 0, 0], [1, 0, 0], [2, 0, 0]], "collinear"),
        ([[0, 0, 0], [1, 0, 0], [1, 1, 0.5]], "non-planar"),
        ([[0, 0, 0], [1, 0, float("nan")], [1, 1, 0]], "non-finite"),
    ],
)
def test_degenerate_polygons(polygon: list, code: str) -> None:
    with pytest.raises(DegenerateGeometryError) as raised:
        face_contacts([0, 0, 1], polygon)
    assert raised.value.code == code


@pytest.mark.parametrize(
    ("kwargs", "code"),
    [
        ({"radius": 0.0}, "bad-size"),
        ({"radius": float("inf")}, "bad-size"),
        ({"length": -1.0}, "bad-size"),
        ({"axis": [0, 0, 0]}, "zero-vector"),
        ({"towards": [0, 0, 1]}, "parallel"),
        ({"towards": None}, "zero-vector"),
    ],
)
def test_degenerate_cylinders(kwargs: dict, code: str) -> None:
    args = {
        "axis_point": [0, 0, 0],
        "axis": [0, 0, 1],
        "radius": 1.0,
        "length": 1.0,
        "case": "half",
        "towards": [1, 0, 0],
        **kwargs,
    }
    with pytest.raises(DegenerateGeometryError) as raised:
        cylinder_contacts(**args)
    assert raised.value.code == code
