"""The rotational triplet, checked against the paper's Fig. 5 examples."""

from __future__ import annotations

import numpy as np

from apo_kb.contact import ContactSet, analyse, cylinder_contacts, face_contacts


def _sextuplet(points: object, normals: object) -> tuple[int, ...]:
    return analyse(ContactSet.from_arrays(points, normals)).sextuplet


def test_block_pressed_against_one_wall() -> None:
    points, normals = face_contacts([-1, 0, 0], [[1, -1, -1], [1, 1, -1], [1, 1, 1], [1, -1, 1]])
    assert _sextuplet(points, normals) == (2, 1, 0, 0, 0, 1)


def test_round_peg_in_round_hole() -> None:
    points, normals = cylinder_contacts([0, 0, -2], [0, 0, 1], 1.0, 2.0, "full")
    assert _sextuplet(points, normals) == (1, 0, 2, 1, 0, 0)


def test_block_on_a_floor_keeps_the_rotation() -> None:
    points, normals = face_contacts([0, 0, 1], [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1]])
    assert _sextuplet(points, normals) == (2, 1, 0, 1, 0, 0)


def test_one_off_axis_contact_detaches_the_rotation() -> None:
    contacts = ContactSet.from_arrays([[5, 0, 0]], [[0, 1, 0]])
    rotation = analyse(contacts).rotation
    assert rotation.triplet == (0, 1, 0)
    assert rotation.free_sense == 1  # a positive rotation moves (5, 0) towards +y: away


def test_horizontal_peg_constrains_the_rotation() -> None:
    points, normals = cylinder_contacts([-2, 0, 0], [1, 0, 0], 1.0, 4.0, "full")
    assert _sextuplet(points, normals) == (1, 0, 2, 0, 0, 1)


def test_rotation_axis_and_reference_point_matter() -> None:
    """A face through the axis keeps a rotation about that axis; off it, it does not."""
    points, normals = face_contacts([0, 1, 0], [[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]])
    about_y = ContactSet.from_arrays(points, normals, rotation_axis=[0, 1, 0])
    assert analyse(about_y).rotation.triplet == (1, 0, 0)
    shifted = ContactSet.from_arrays(points, normals, reference_point=[5, 0, 0])
    assert analyse(shifted).rotation.triplet == (0, 1, 0)


def test_empty_configuration() -> None:
    assert _sextuplet(np.zeros((0, 3)), np.zeros((0, 3))) == (3, 0, 0, 1, 0, 0)
