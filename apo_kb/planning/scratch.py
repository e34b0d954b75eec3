"""From scratch: candidate features from the final contacts, and which of them to observe.

Without a template, the same information is derived directly (the paper's
section 4.2): the DOFs to observe from the contact analysis, candidate features
from the face contacts of the final state, and feasible sensor positions by
visibility and detectability (all azimuths are tried; the candidate checks
decide).

Candidate features of each contact of the final configuration:

* a planar contact on a side face (a wall of a hole or slot): the wall's top
  edge, a straight edge in the horizontal plane, on the environment; and the
  object's touching face, a planar face, on the manipulated object;
* a planar contact on a horizontal face: the environment face and the object's
  face, planar faces;
* a cylindrical contact: the hole's rim (a circular edge) on the environment
  and the peg's cylindrical face; for a shaft inside the object, the reverse.  The
  contact's radius is the manipulated object's cylinder (as ``task derive`` writes it);
  the environment's is the instance's ``clearance_mm`` wider (a hole) or narrower (a
  shaft);
* a point contact (a tooth flank): a short straight edge through the point along
  the flank, on both objects.

The manipulated object's features are lifted by the height of the contacts: the
object is observed just before mating, above its final place.

Which objects to observe: the environment always; the manipulated object when
its positional uncertainty (the robot's) is at least :data:`OBSERVE_RATIO` of
the environment's — otherwise the paper's reasoning for the screwdriver applies:
the bolt's uncertainty is much larger, so only the bolt is measured.  On each
observed object the smallest set of features that measures the DOFs is chosen.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from apo_kb.contact_sets import expand_contact
from apo_kb.instance import Instance, PlanningError
from apo_kb.kb import KnowledgeBase
from apo_kb.models.contact_configuration import CylinderContact, FaceContact, PointContact
from apo_kb.models.features import FeatureKind
from apo_kb.models.sensor import Sensor
from apo_kb.planning.instantiate import Feasible
from apo_kb.sensor_geometry.features import VERTICAL, PlannedFeature, measured, smallest_spanning
from apo_kb.serving import primitive_for, what_is_missing

__all__ = ["OBSERVE_RATIO", "candidate_features", "observed_slots", "scratch_feasible", "select"]

OBSERVE_RATIO = 0.25
"""The manipulated object is observed when the robot's positional sigma is at least this
fraction of the environment object's."""


def _feature(
    kb: KnowledgeBase,
    sensor: Sensor,
    name: str,
    slot: str,
    kind: FeatureKind,
    centre: object,
    size: float,
    direction: object = None,
    normal: object = None,
) -> PlannedFeature | None:
    primitive = primitive_for(kb, kind, sensor)
    if primitive is None:
        return None  # the sensor has no primitive for this kind of feature
    d = None if direction is None else np.asarray(direction, dtype=float)
    n = None if normal is None else np.asarray(normal, dtype=float)
    kwargs = {"direction": d, "plane_normal": n} if kind != "cylindrical_face" else {"axis": n}
    directions, rotation = measured(primitive.value.measures, **kwargs)  # type: ignore[arg-type]
    return PlannedFeature(
        name,
        slot,
        kind,
        primitive.value.id,
        directions,
        rotation,
        np.asarray(centre, dtype=float),
        float(size),
        d,
        None if n is None else n / np.linalg.norm(n),
        primitive.value.min_points,
    )


def _lifted(features: list[PlannedFeature | None], manip: str, lift: float) -> list[PlannedFeature]:
    """Move the manipulated object's features up by ``lift``: before mating, the object waits
    just above its final place (the paper's section 6.1)."""
    out = []
    for f in features:
        if f is None:
            continue
        if f.slot == manip and lift > 0:
            f = replace(f, centre=f.centre + np.array([0.0, 0.0, lift]))
        out.append(f)
    return out


def candidate_features(kb: KnowledgeBase, op: Instance) -> list[PlannedFeature]:
    """Candidate features of the final contacts, in contact order (the manipulated object's
    lifted just above its final place by the height of the contacts).

    Raises:
        PlanningError: a shaft contact whose radius the instance's clearance leaves none of.
    """
    final = kb.configurations[op.task.transition.final].value
    env, manip = op.environment, op.manipulated
    sensor = kb.sensors[op.sensor].value
    found: list[PlannedFeature | None] = []
    for i, contact in enumerate(final.contacts):
        if isinstance(contact, FaceContact):
            n = np.asarray(contact.normal, dtype=float)
            n = n / np.linalg.norm(n)
            vertices = np.asarray(contact.polygon, dtype=float)
            centre, size = vertices.mean(axis=0), float(np.ptp(vertices, axis=0).max())
            if abs(n[2]) < 0.5:  # a side wall: its top edge, and the object's face
                top = vertices[np.isclose(vertices[:, 2], vertices[:, 2].max())]
                edge = np.cross(VERTICAL, n)
                edge = edge / np.linalg.norm(edge)
                length = float(np.ptp(top @ edge)) if len(top) > 1 else size
                found.append(
                    _feature(
                        kb,
                        sensor,
                        f"edge{i}",
                        env,
                        "straight_edge",
                        top.mean(axis=0),
                        length,
                        edge,
                        VERTICAL,
                    )
                )
            else:
                found.append(
                    _feature(kb, sensor, f"face{i}", env, "planar_face", centre, size, normal=n)
                )
            found.append(
                _feature(kb, sensor, f"face{i}m", manip, "planar_face", centre, size, normal=-n)
            )
        elif isinstance(contact, CylinderContact):
            c = contact.cylinder
            axis = np.asarray(c.axis, dtype=float) / np.linalg.norm(c.axis)
            top = np.asarray(c.axis_point, dtype=float) + c.length * axis
            mid = np.asarray(c.axis_point, dtype=float) + 0.5 * c.length * axis
            # the radius is the manipulated object's cylinder (a peg's, or its bore's); the
            # other is the clearance wider (a hole) or narrower (a shaft)
            gap = op.entry.clearance_mm
            if c.surface == "hole":  # the rim is the hole's, the face the peg's
                rim_slot, rim_r, face_slot, face_r = env, c.radius + gap, manip, c.radius
            else:  # the rim is the object's bore, the face the shaft's
                rim_slot, rim_r, face_slot, face_r = manip, c.radius, env, c.radius - gap
            if face_r <= 0:
                raise PlanningError(
                    f"contact {i}: a shaft of radius {c.radius:g} mm less the clearance "
                    f"{gap:g} mm leaves no shaft"
                )
            found.append(
                _feature(kb, sensor, f"rim{i}", rim_slot, "circular_edge", top, rim_r, normal=axis)
            )
            found.append(
                _feature(
                    kb, sensor, f"cyl{i}", face_slot, "cylindrical_face", mid, face_r, normal=axis
                )
            )
        elif isinstance(contact, PointContact):
            points, normals = expand_contact(contact)
            n = normals[0] / np.linalg.norm(normals[0])
            along = np.cross(VERTICAL, n)
            if np.linalg.norm(along) == 0:
                continue  # a horizontal contact point gives no edge to follow
            along = along / np.linalg.norm(along)
            for slot, suffix in ((env, ""), (manip, "m")):
                found.append(
                    _feature(
                        kb,
                        sensor,
                        f"flank{i}{suffix}",
                        slot,
                        "straight_edge",
                        points[0],
                        4.0,
                        along,
                        VERTICAL,
                    )
                )
    heights = []
    for contact in final.contacts:
        points, _ = expand_contact(contact)
        if len(points):
            heights.append(float(np.ptp(points[:, 2])))
    return _lifted(found, manip, max(heights, default=0.0))


def observed_slots(op: Instance) -> list[str]:
    """The slots whose features are measured (see :data:`OBSERVE_RATIO`)."""
    u = op.entry.uncertainty
    slots = [op.environment]
    if u.robot_position_sigma_mm >= OBSERVE_RATIO * u.object_position_sigma_mm:
        slots.append(op.manipulated)
    return slots


def select(kb: KnowledgeBase, op: Instance) -> list[PlannedFeature]:
    """The smallest measuring feature set on each observed object, from the final contacts.

    Raises:
        PlanningError: when the final contacts give no features that measure the DOFs.
    """
    observe = op.need.observe_translation
    rotation = op.need.observe_rotation
    candidates = candidate_features(kb, op)
    chosen: list[PlannedFeature] = []
    for slot in observed_slots(op):
        mine = [f for f in candidates if f.slot == slot]
        subset = smallest_spanning(mine, observe, rotation)
        if subset is None:
            missing = what_is_missing(kb, kb.sensors[op.sensor].value, op.task.id)
            raise PlanningError(
                f"the final contacts give no features on {slot!r} that measure the DOFs to "
                f"observe ({len(mine)} candidates)" + (f": {missing}" if missing else "")
            )
        chosen += subset
    return chosen


def scratch_feasible(kb: KnowledgeBase, op: Instance, features: list[PlannedFeature]) -> Feasible:
    """Feasible positions without a template: every azimuth, the sensor's whole range."""
    sensor = kb.sensors[op.sensor].value
    extent = max((f.size for f in features), default=10.0)
    low, high = sensor.range.min_distance_mm, sensor.range.max_distance_mm
    return Feasible((-180.0, 175.0), (low, high), (30.0, 60.0), 2.0 * extent)
