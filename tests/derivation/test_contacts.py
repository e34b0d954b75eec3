"""Contacts derived from scene geometry (issue 13): the bundled configurations reproduced
from the bundled scenes and from the same cells assembled, meshes against parametric
shapes, the tolerance's edge, and refusals."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import trimesh

import apo_kb
from apo_kb.contact_sets import load_configuration
from apo_kb.derivation import ContactDerivationError, derive_contacts
from apo_kb.derivation.states import analysed, same_state
from apo_kb.kb import read_catalog
from apo_kb.models.contact_configuration import CylinderContact, FaceContact, PointContact
from apo_kb.models.scene import Scene
from apo_kb.sensor_geometry.scene import SceneGeometry
from tests.conftest import CONFIGURATIONS

ASSEMBLED = Path(__file__).with_name("assembled.yaml")

BUNDLED_CELLS = [
    ("peg_cell", "peg", (), "peg_free"),
    ("block_cell", "block", (), "free_block"),
    ("wall_cell", "block", (), "block_on_wall"),
    ("screwdriver_cell", "screwdriver", (), "screwdriver_free"),
    ("gear_cell", "gear", (), "gear_on_shaft"),
]
"""Each bundled scene as it is (the parts before the motion) and the hand-written
configuration of that state."""

ASSEMBLED_CELLS = [
    ("peg_assembled", "peg", (), "peg_in_round_hole"),
    ("block_assembled", "block", (), "block_in_rectangular_hole"),
    ("wall_assembled", "block", (), "block_in_rectangular_hole"),
    ("slot_assembled", "block", (), "block_in_slot"),
    ("screwdriver_assembled", "blade", (), "screwdriver_in_bolt_slot"),
    ("bayonet_assembled", "shaft", ("pin",), "bayonet_pin_in_groove"),
]
"""The same cells assembled (tests/derivation/assembled.yaml) and the hand-written
final configurations."""


def _hand_written(name: str) -> Any:
    return apo_kb.analyse(CONFIGURATIONS / f"{name}.yaml")


def _scene(entry: str) -> Scene:
    return read_catalog(ASSEMBLED).scenes[entry].value


@pytest.mark.parametrize(("scene", "obj", "carries", "expected"), BUNDLED_CELLS)
def test_the_bundled_scenes_give_the_hand_written_configurations(
    scene: str, obj: str, carries: tuple[str, ...], expected: str
) -> None:
    found = apo_kb.derive_contacts(scene, obj, carries=carries)
    derived, hand = analysed(found.configuration), _hand_written(expected)
    assert derived.sextuplet == hand.sextuplet
    assert same_state(derived, hand)


@pytest.mark.parametrize(("entry", "obj", "carries", "expected"), ASSEMBLED_CELLS)
def test_the_assembled_cells_give_the_final_configurations(
    entry: str, obj: str, carries: tuple[str, ...], expected: str
) -> None:
    found = apo_kb.derive_contacts(ASSEMBLED, obj, entry=entry, carries=carries)
    derived, hand = analysed(found.configuration), _hand_written(expected)
    assert derived.sextuplet == hand.sextuplet
    assert same_state(derived, hand)


def _polygons(configuration: Any) -> set[tuple[tuple[float, ...], frozenset[tuple[float, ...]]]]:
    return {
        (tuple(c.normal), frozenset(tuple(round(x, 6) for x in v) for v in c.polygon))
        for c in configuration.contacts
        if isinstance(c, FaceContact)
    }


def test_the_rectangular_hole_gives_the_hand_written_polygons() -> None:
    """Where the assembled cell places the block as the hand-written file does (centred
    at the origin, 10 mm in), the derived polygons are the same, vertex for vertex: the
    block's faces clipped to the hole's depth."""
    found = derive_contacts(_scene("block_assembled"), "block")
    hand = load_configuration(CONFIGURATIONS / "block_in_rectangular_hole.yaml", "hand")
    assert hand.model is not None
    assert _polygons(found.configuration) == _polygons(hand.model)
    assert found.gaps_mm == [0.1, 0.1, 0.1, 0.1]
    assert found.partners == ["hole_block"] * 4


def _beside_a_wall(shape: dict[str, Any], position: list[float]) -> Scene:
    """A block of ``shape`` at ``position`` beside a 10 mm wall whose face is at x = 10."""
    return Scene.model_validate(
        {
            "id": "cell",
            "objects": [
                {
                    "id": "wall",
                    "role": "fixture",
                    "shape": {"type": "box", "size_mm": [10, 20, 20]},
                    "pose": {"position_mm": [15, 0, 0]},
                },
                {"id": "block", "role": "part", "shape": shape, "pose": {"position_mm": position}},
            ],
        }
    )


def test_a_face_touched_on_part_of_its_width_gives_that_part() -> None:
    """A block pushed half its width past the end of a wall touches the wall's face on
    the half that is still beside it."""
    scene = _beside_a_wall({"type": "box", "size_mm": [20, 20, 20]}, [0, 10, 0])
    found = derive_contacts(scene, "block")
    (contact,) = found.configuration.contacts
    assert isinstance(contact, FaceContact)
    ys = sorted({v[1] for v in contact.polygon})
    assert ys == [0.0, 10.0]
    assert contact.normal == [-1.0, 0.0, 0.0]


def _peg_in_hole(clearance: float) -> Scene:
    return Scene.model_validate(
        {
            "id": "cell",
            "objects": [
                {
                    "id": "hole",
                    "role": "part",
                    "pose": {"position_mm": [0, 0, -10]},
                    "shape": {
                        "type": "annulus",
                        "inner_radius_mm": 5 + clearance,
                        "outer_radius_mm": 20,
                        "height_mm": 20,
                    },
                },
                {
                    "id": "peg",
                    "role": "part",
                    "pose": {"position_mm": [0, 0, 5]},
                    "shape": {"type": "cylinder", "radius_mm": 5, "height_mm": 20},
                },
            ],
        }
    )


@pytest.mark.parametrize(("clearance", "touching"), [(0.19, True), (0.21, False)])
def test_a_gap_just_outside_the_tolerance_is_no_contact(clearance: float, touching: bool) -> None:
    found = derive_contacts(_peg_in_hole(clearance), "peg", tolerance_mm=0.2)
    assert bool(found.configuration.contacts) is touching
    if touching:
        (contact,) = found.configuration.contacts
        assert isinstance(contact, CylinderContact)
        assert contact.cylinder.contact == "full"
        assert contact.cylinder.length == pytest.approx(5.0)  # the peg is 5 mm in
        assert found.gaps_mm == [pytest.approx(clearance)]


def test_a_shaft_through_a_solid_housing_is_refused() -> None:
    """The bundled bayonet cell models the housing as a solid box: the shaft passes
    through it, so its contacts cannot be derived, and the error says where."""
    with pytest.raises(apo_kb.ApoKbError, match="'shaft' reaches 20 mm into 'housing'"):
        apo_kb.derive_contacts("bayonet_cell", "shaft", carries=["pin"])


def test_a_cylinder_lying_on_a_face_gives_a_line_of_two_points() -> None:
    scene = Scene.model_validate(
        {
            "id": "cell",
            "objects": [
                {
                    "id": "table",
                    "role": "fixture",
                    "shape": {"type": "box", "size_mm": [100, 100, 10]},
                    "pose": {"position_mm": [0, 0, -5]},
                },
                {
                    "id": "roller",
                    "role": "part",
                    "shape": {"type": "cylinder", "radius_mm": 5, "height_mm": 40},
                    "pose": {"position_mm": [0, 0, 5], "rotation_deg": [0, 90, 0]},
                },
            ],
        }
    )
    found = derive_contacts(scene, "roller")
    points = [c for c in found.configuration.contacts if isinstance(c, PointContact)]
    assert len(points) == 2
    assert sorted(round(p.point[0], 6) for p in points) == [-20.0, 20.0]
    assert all(p.normal == [0.0, 0.0, 1.0] and abs(p.point[2]) < 1e-6 for p in points)
    # lying on a table: it may slide in x and y and lift, and turn about the vertical
    assert analysed(found.configuration).sextuplet == (2, 1, 0, 1, 0, 0)


def _half_pipe(inner: float = 5.05, outer: float = 20.0, height: float = 20.0) -> trimesh.Trimesh:
    """A hole's wall on the +x side only: the half of an annulus from -90 to +90 degrees,
    as a closed mesh (64 sections)."""
    angles = np.linspace(-np.pi / 2, np.pi / 2, 65)
    n = len(angles)
    ring = [r * np.column_stack([np.cos(angles), np.sin(angles)]) for r in (inner, outer)]
    flat = np.vstack(ring)  # inner arc 0..n-1, outer arc n..2n-1
    vertices = np.vstack(
        [np.column_stack([flat, np.full(2 * n, z)]) for z in (-height / 2, height / 2)]
    )
    top = 2 * n
    faces = []
    for k in range(n - 1):
        i0, i1, o0, o1 = k, k + 1, n + k, n + k + 1
        faces += [[i0, o1, o0], [i0, i1, o1]]  # bottom, facing down
        faces += [[top + i0, top + o0, top + o1], [top + i0, top + o1, top + i1]]  # top
        faces += [[o0, o1, top + o1], [o0, top + o1, top + o0]]  # outer wall, facing out
        faces += [[i0, top + i1, i1], [i0, top + i0, top + i1]]  # inner wall, facing the axis
    for i, o, flip in ((0, n, False), (n - 1, 2 * n - 1, True)):  # the two cut ends
        quad = [[i, top + o, o], [i, top + i, top + o]]
        faces += [f[::-1] for f in quad] if flip else quad
    mesh = trimesh.Trimesh(vertices, np.array(faces), process=True)
    mesh.fix_normals()  # the hand-wound ends: let trimesh orient every face outwards
    assert mesh.is_watertight and mesh.is_winding_consistent
    return mesh


def test_a_half_cylinder_gives_a_half_contact_towards_it(tmp_path: Path) -> None:
    _half_pipe().export(tmp_path / "half.stl")
    scene = Scene.model_validate(
        {
            "id": "cell",
            "objects": [
                {
                    "id": "half",
                    "role": "fixture",
                    "shape": {"type": "mesh", "path": "half.stl"},
                    "pose": {"position_mm": [0, 0, -10]},
                },
                {
                    "id": "peg",
                    "role": "part",
                    "shape": {"type": "cylinder", "radius_mm": 5, "height_mm": 20},
                    "pose": {"position_mm": [0, 0, 5]},
                },
            ],
        }
    )
    found = derive_contacts(scene, "peg", folder=tmp_path)
    (contact,) = found.configuration.contacts
    assert isinstance(contact, CylinderContact)
    assert contact.cylinder.contact == "half"
    assert contact.cylinder.arc == "closed"
    assert np.allclose(contact.cylinder.towards or [], [1, 0, 0], atol=1e-2)


def _mesh_scene(scene: Scene, folder: Path, rotation: list[float]) -> Scene:
    """The scene with every object's shape written as an STL file rotated by
    ``rotation`` (degrees about x, y, z) in the file, and turned back by its pose."""
    meshes = SceneGeometry(scene).meshes
    objects = []
    for obj in scene.objects:
        mesh = meshes[obj.id].copy()
        mesh.apply_translation(-np.asarray(obj.pose.position_mm))
        turn = trimesh.transformations.euler_matrix(*np.radians(rotation), axes="sxyz")
        mesh.apply_transform(np.linalg.inv(turn))
        mesh.export(folder / f"{obj.id}.stl")
        undo = trimesh.transformations.euler_from_matrix(turn, axes="sxyz")
        objects.append(
            {
                "id": obj.id,
                "role": obj.role,
                "shape": {"type": "mesh", "path": f"{obj.id}.stl"},
                "pose": {
                    "position_mm": obj.pose.position_mm,
                    "rotation_deg": [float(np.degrees(a)) for a in undo],
                },
            }
        )
    return Scene.model_validate({"id": scene.id, "objects": objects})


@pytest.mark.parametrize(("entry", "obj", "carries"), [c[:3] for c in ASSEMBLED_CELLS])
@pytest.mark.parametrize("rotation", [[0.0, 0.0, 0.0], [30.0, -20.0, 75.0]])
def test_meshes_give_the_same_configuration_as_the_parametric_shapes(
    entry: str, obj: str, carries: tuple[str, ...], rotation: list[float], tmp_path: Path
) -> None:
    """Each part written as an STL mesh (float32 coordinates), rotated in its file and
    turned back by its pose, gives the configuration of the parametric shapes."""
    scene = _scene(entry)
    parametric = derive_contacts(scene, obj, carries=carries)
    meshed = derive_contacts(
        _mesh_scene(scene, tmp_path, rotation), obj, carries=carries, folder=tmp_path
    )
    assert same_state(analysed(meshed.configuration), analysed(parametric.configuration))
    assert len(meshed.configuration.contacts) == len(parametric.configuration.contacts)
    assert meshed.gaps_mm == pytest.approx(parametric.gaps_mm, abs=1e-4)


def test_a_rotated_cell_gives_the_rotated_contacts() -> None:
    """Turning the whole assembled block cell by 30 degrees about the vertical turns the
    contact normals with it and keeps the sextuplet."""
    scene = _scene("block_assembled")
    turned = scene.model_copy(
        update={
            "objects": [
                o.model_copy(
                    update={
                        "pose": o.pose.model_copy(
                            update={
                                "position_mm": list(_turn(o.pose.position_mm)),
                                "rotation_deg": [0.0, 0.0, 30.0],
                            }
                        )
                    }
                )
                for o in scene.objects
            ]
        }
    )
    a, b = derive_contacts(scene, "block"), derive_contacts(turned, "block")
    assert analysed(a.configuration).sextuplet == analysed(b.configuration).sextuplet
    normals_a = sorted(tuple(np.round(_turn(c.normal), 6)) for c in a.configuration.contacts)
    normals_b = sorted(tuple(np.round(c.normal, 6)) for c in b.configuration.contacts)
    assert np.allclose(normals_a, normals_b, atol=1e-6)


def _turn(v: list[float]) -> np.ndarray:
    c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


@pytest.mark.parametrize(
    ("spoil", "message"),
    [
        ("open", "is open"),
        ("inverted", "pointing inwards"),
        ("duplicated", "repeats"),
    ],
)
def test_a_defective_mesh_is_refused_with_what_is_wrong(
    spoil: str, message: str, tmp_path: Path
) -> None:
    block = trimesh.creation.box(extents=[20, 20, 20])
    if spoil == "open":
        block = trimesh.Trimesh(block.vertices, block.faces[1:], process=False)
    elif spoil == "inverted":
        block.invert()
    else:
        block = trimesh.Trimesh(
            block.vertices, np.vstack([block.faces, block.faces[:2]]), process=False
        )
    block.export(tmp_path / "block.stl" if spoil != "duplicated" else tmp_path / "block.obj")
    name = "block.stl" if spoil != "duplicated" else "block.obj"
    scene = _beside_a_wall({"type": "mesh", "path": name}, [0, 0, 0])
    with pytest.raises(ContactDerivationError, match=message):
        derive_contacts(scene, "block", folder=tmp_path)


def test_an_unknown_object_names_the_scene_objects() -> None:
    with pytest.raises(apo_kb.ApoKbError, match=r"has no object 'pge'.*peg"):
        apo_kb.derive_contacts("peg_cell", "pge")


def test_a_robot_is_not_the_manipulated_object() -> None:
    with pytest.raises(apo_kb.ApoKbError, match="is a robot"):
        apo_kb.derive_contacts("peg_cell", "gripper")


def _glb_assembly(scene: Scene, path: Path) -> Scene:
    """The scene's parts as the nodes of one GLB file, each placed by its node's transform
    there, and a scene that takes each object from its node (poses at the origin)."""
    meshes = SceneGeometry(scene).meshes
    assembly = trimesh.Scene()
    for obj in scene.objects:
        mesh = meshes[obj.id].copy()
        place = trimesh.transformations.translation_matrix(obj.pose.position_mm)
        mesh.apply_transform(np.linalg.inv(place))
        assembly.add_geometry(mesh, node_name=obj.id, geom_name=f"{obj.id}_mesh", transform=place)
    path.write_bytes(assembly.export(file_type="glb"))
    objects = [
        {
            "id": obj.id,
            "role": obj.role,
            "shape": {"type": "mesh", "path": path.name, "node": obj.id},
            "pose": {"position_mm": [0, 0, 0]},
        }
        for obj in scene.objects
    ]
    return Scene.model_validate({"id": scene.id, "objects": objects})


@pytest.mark.parametrize(("entry", "obj", "carries"), [c[:3] for c in ASSEMBLED_CELLS])
def test_a_glb_assembly_gives_the_configuration_of_its_parts(
    entry: str, obj: str, carries: tuple[str, ...], tmp_path: Path
) -> None:
    """One GLB file holding the assembled cell, a node per part with its pose in the
    node's transform: each scene object names its node."""
    scene = _scene(entry)
    glb = _glb_assembly(scene, tmp_path / "cell.glb")
    parametric = derive_contacts(scene, obj, carries=carries)
    from_glb = derive_contacts(glb, obj, carries=carries, folder=tmp_path)
    assert same_state(analysed(from_glb.configuration), analysed(parametric.configuration))
    assert from_glb.gaps_mm == pytest.approx(parametric.gaps_mm, abs=1e-6)


def test_an_unknown_node_of_an_assembly_is_named(tmp_path: Path) -> None:
    glb = _glb_assembly(_scene("peg_assembled"), tmp_path / "cell.glb")
    objects = [
        o.model_copy(update={"shape": o.shape.model_copy(update={"node": "pge"})})
        if o.id == "peg"
        else o
        for o in glb.objects
    ]
    with pytest.raises(ContactDerivationError, match=r"has no node 'pge'.*did you mean 'peg'"):
        derive_contacts(glb.model_copy(update={"objects": objects}), "peg", folder=tmp_path)


def test_a_step_assembly_gives_the_hand_written_configuration() -> None:
    """Two STEP files (millimetres, written by OpenCASCADE through gmsh) of the peg 15 mm
    into a 5.05 mm hole through a block, read through cascadio: the same state as the
    hand-written peg_in_round_hole, and the 0.05 mm gap."""
    pytest.importorskip("cascadio")
    scene = Path(__file__).with_name("step") / "cell.yaml"
    found = apo_kb.derive_contacts(scene, "peg")
    (contact,) = found.configuration.contacts
    assert isinstance(contact, CylinderContact)
    assert contact.cylinder.radius == pytest.approx(5.0, abs=1e-6)
    assert contact.cylinder.length == pytest.approx(15.0, abs=1e-6)
    assert found.gaps_mm == [pytest.approx(0.05, abs=1e-6)]
    assert same_state(analysed(found.configuration), _hand_written("peg_in_round_hole"))
    assert apo_kb.load_catalog(scene).validate() == []
