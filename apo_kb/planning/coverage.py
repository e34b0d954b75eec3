"""Enough points: the probability that a scan gives each feature's fit the points it needs.

A candidate's checks say where the scan's laser planes cross a feature
(:func:`apo_kb.primitives.samples`), at the feature's expected place and for the planned
ray positions.  Three things the robot does not control move them in each scan, as the
simulated execution draws them (``sensing/simulate.py``):

* **the ray phase**, where the rays fall along the slit
  (:mod:`apo_kb.primitives.counts`);
* **where the rays fall** on a small planar face's patch, at one phase for all the
  scan's lines: its points are those whose rays meet the patch, so neither their own
  errors nor the face's displacement move the count
  (:func:`~apo_kb.primitives.planar_face.patch_counts`);
* **the object's displacement**, which moves where the planes cross a straight edge and
  so whether a crossing near its end stays on it
  (:meth:`~apo_kb.primitives.straight_edge.StraightEdge.shift_sigma`).

A small planar face's fit then leaves out its points off their median level
(:mod:`~apo_kb.primitives.level_rule`), and its own points' noise puts some there; the
count is followed through that rule too.

A circle's crossings stay on it, and a face's points are taken from a patch inside the
face whatever its displacement (:func:`~apo_kb.sensor_geometry.features.face_patch`), so
neither count depends on the displacement; what does is whether a plane near a circle's
tangent crosses it at all, which the prediction works out both ways
(:meth:`~apo_kb.primitives.circular_edge.CircularEdge.presence`).  Each kind of feature
counts its own points
(:meth:`~apo_kb.primitives.base.Primitive.enough`); this module puts the three
together.

The prediction multiplies the insertion's probability by these probabilities
(:func:`apo_kb.planning.evaluation.predict`).  Without them, a pose whose feature had
exactly its ``min_points`` was predicted as if the fit could not fail.
"""

from __future__ import annotations

from apo_kb.primitives import kind_of
from apo_kb.primitives.base import Errors
from apo_kb.primitives.level_rule import LevelRule
from apo_kb.sensor_geometry.features import PlannedFeature
from apo_kb.sensor_geometry.pose import Pose
from apo_kb.sensor_geometry.samples import Samples

__all__ = ["enough_points"]


def enough_points(
    f: PlannedFeature, passing: Samples, p: Pose, errors: Errors, rule: LevelRule | None = None
) -> float:
    """The probability that the scan at ``p`` gives ``f`` at least its ``min_points``
    points, from its passing samples, when its object is off by ``errors``, and that the
    median-level ``rule`` of a face's fit leaves them (None: it leaves every point)."""
    return kind_of(f).enough(f, passing, p, errors, rule)
