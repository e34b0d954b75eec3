"""Feature kinds and the directions their sensing primitives measure."""

from __future__ import annotations

from typing import Literal

__all__ = ["FeatureKind", "Measures"]

FeatureKind = Literal["straight_edge", "circular_edge", "planar_face", "cylindrical_face"]
"""Geometric features a laser range finder can observe (the paper's four primitives)."""

Measures = Literal["perpendicular_in_plane", "centre_in_plane", "normal_offset", "axis_position"]
"""What a primitive measures, as a function of the feature's geometry:

* ``perpendicular_in_plane``: a straight edge, its position perpendicular to the edge within
  the plane it lies in (one direction, ``plane_normal × direction``);
* ``centre_in_plane``: a circular edge, its centre within its plane (two directions);
* ``normal_offset``: a plane, its offset along the normal (one direction);
* ``axis_position``: a cylinder, its axis position (two directions, perpendicular to the axis).
"""
