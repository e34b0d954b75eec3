"""From CAD geometry to the task model: contacts from a scene's shapes and meshes, and a
draft task model and instance from a scene as assembled (issue 13).

``surfaces`` splits a mesh into planar faces and cylinders; ``contacts`` pairs the
manipulated object's with its environment's into a contact configuration; ``states``
moves the object back along the approach to find the contact states it passes through;
``dimensions`` measures an instance's dimensions and clearance on the geometry; ``task``
classifies the transitions and writes the drafts.  See docs/derivation.md.
"""

from apo_kb.derivation.contacts import (
    ContactDerivationError,
    DerivedContacts,
    SceneParts,
    derive_contacts,
    scene_parts,
)
from apo_kb.derivation.states import DerivedState, approach_states
from apo_kb.derivation.surfaces import (
    CylindricalFace,
    MeshDefectError,
    PlanarFace,
    Surfaces,
    check_mesh,
    part_surfaces,
)
from apo_kb.derivation.task import (
    DerivedTask,
    DerivedTransition,
    derive_task,
    shape_family,
)

__all__ = [
    "ContactDerivationError",
    "CylindricalFace",
    "DerivedContacts",
    "DerivedState",
    "DerivedTask",
    "DerivedTransition",
    "MeshDefectError",
    "PlanarFace",
    "SceneParts",
    "Surfaces",
    "approach_states",
    "check_mesh",
    "derive_contacts",
    "derive_task",
    "part_surfaces",
    "scene_parts",
    "shape_family",
]
