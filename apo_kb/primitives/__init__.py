"""The kinds of feature (the paper's sensing primitives), one class each.

Each kind (:class:`~apo_kb.primitives.base.Primitive`) says where a scan's laser planes
cross a feature of its kind, how far its object's errors move it, how likely a scan
gives its fit enough points, which edge points are its and how it is fitted.  The
planner (``planning/``) and the simulated execution (``sensing/``) ask the kind of each
feature through :func:`kind_of` and never compare kind names.

To add a kind: a module here with a subclass of
:class:`~apo_kb.primitives.base.Surface` or :class:`~apo_kb.primitives.base.Edge`,
listed in :data:`PRIMITIVES`; its name in ``models/features.py`` (``FeatureKind``); and
its entry in ``catalog/primitives/`` (docs/architecture.md, "Where to add").
"""

from __future__ import annotations

from collections.abc import Sequence

from apo_kb.models.sensor import Noise
from apo_kb.models.task_instance import Uncertainty
from apo_kb.primitives.base import Primitive, ScanFrame
from apo_kb.primitives.circular_edge import CircularEdge
from apo_kb.primitives.cylindrical_face import CylindricalFace
from apo_kb.primitives.planar_face import PlanarFace
from apo_kb.primitives.straight_edge import StraightEdge
from apo_kb.sensor_geometry.features import PlannedFeature, object_errors, on_face_tolerance
from apo_kb.sensor_geometry.pose import Pose
from apo_kb.sensor_geometry.samples import Samples

__all__ = [
    "PRIMITIVES",
    "Primitive",
    "face_tolerances",
    "feature_reaches",
    "kind_of",
    "samples",
]

PRIMITIVES: dict[str, Primitive] = {
    kind.name: kind for kind in (PlanarFace(), StraightEdge(), CircularEdge(), CylindricalFace())
}
"""Every kind of feature by its name (``FeatureKind``)."""


def kind_of(f: PlannedFeature) -> Primitive:
    """The kind of feature ``f`` is.

    Example:
        >>> import numpy as np
        >>> f = PlannedFeature("f", "peg", "planar_face", "planar_face",
        ...     np.array([[0.0, 0, 1]]), False, np.zeros(3), 2.0)
        >>> kind_of(f).name, kind_of(f).is_edge
        ('planar_face', False)
    """
    return PRIMITIVES[f.kind]


def samples(
    f: PlannedFeature, p: Pose, window: float = 0.0, trim: float = 0.0, margin: float = 0.0
) -> Samples:
    """Where the scan at ``p`` measures feature ``f`` (see
    :class:`~apo_kb.sensor_geometry.samples.Samples`); a planar face only on its
    :func:`~apo_kb.sensor_geometry.features.face_patch` for ``window`` and ``margin``, a
    straight edge only on its :func:`~apo_kb.sensor_geometry.features.edge_span` for
    ``trim``."""
    return kind_of(f).samples(ScanFrame.of(f, p), p, window, trim, margin)


def face_tolerances(
    features: Sequence[PlannedFeature],
    manipulated: str,
    u: Uncertainty,
    rotation: bool,
    lever_mm: float | None,
    noise: Noise,
) -> dict[str, float]:
    """Edge feature id → how far from its face's plane a point may lie and still be the
    face's (:func:`~apo_kb.sensor_geometry.features.on_face_tolerance`, with its object's
    vertical error, :func:`~apo_kb.sensor_geometry.features.object_errors`)."""
    out = {}
    for f in features:
        if kind_of(f).is_edge:
            _, z, _ = object_errors(f.slot == manipulated, u, rotation, lever_mm)
            out[f.id] = on_face_tolerance(noise, z)
    return out


def feature_reaches(
    features: Sequence[PlannedFeature],
    manipulated: str,
    u: Uncertainty,
    rotation: bool,
    lever_mm: float | None,
) -> dict[str, float]:
    """Feature id → how far its object's errors
    (:func:`~apo_kb.sensor_geometry.features.object_errors`) may move it, as its kind
    counts it (:meth:`~apo_kb.primitives.base.Primitive.reach`: a straight edge's ends
    along it, any other feature's farthest point)."""
    out = {}
    for f in features:
        errors = object_errors(f.slot == manipulated, u, rotation, lever_mm)
        out[f.id] = kind_of(f).reach(f, errors)
    return out
