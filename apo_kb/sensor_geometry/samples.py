"""Where a scan measures a feature: its samples, one per laser plane's crossing of an edge
and several along each crossing of a face (what the planner checks and counts).  Each
kind of feature places its own (:func:`apo_kb.primitives.samples`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Samples", "no_samples", "with_normal"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Samples:
    """Where a scan from one pose measures a feature: one row per sample.

    Every sample lies where one of the scan's laser planes crosses the feature: an edge
    crossing is one edge point; a face's crossing (a segment of a plane's patch, a curve on
    a cylinder) is sampled evenly, each sample standing for its share of the rays there.
    """

    points: FloatArray
    """Sample points on the feature (rows)."""

    normals: FloatArray
    """Surface normal at each sample (for the incidence)."""

    measures: FloatArray
    """Unit direction each sample measures: across a straight edge, radial on a circle or
    cylinder, the normal of a plane."""

    origins: FloatArray
    """Where the ray that measures each sample starts: the laser origin of its scan line
    (a depth camera's centre)."""

    weight: FloatArray
    """Measured points each sample stands for."""

    line: NDArray[np.intp]
    """Index of the scan line (a depth image's row) that measures each sample
    (:attr:`~apo_kb.sensor_geometry.pose.Pose.scan`)."""

    patch_mm: float = 0.0
    """The side of the square a planar face's samples lie on
    (:func:`~apo_kb.sensor_geometry.features.face_patch`; 0: not a face's patch)."""

    ray_counts: NDArray[np.intp] | None = None
    """For a planar face's patch: how many of the scan's rays meet it at each of the
    phases of :func:`~apo_kb.primitives.planar_face.patch_rays` and reach it from the
    sensor's two viewpoints (None: not worked out)."""

    ray_phases: FloatArray | None = None
    """The share of all phases that each phase of :attr:`ray_counts` stands for
    (:attr:`~apo_kb.primitives.planar_face.PatchRays.weights`)."""

    def subset(self, keep: NDArray[np.bool_]) -> Samples:
        """The samples where ``keep`` holds."""
        return Samples(
            self.points[keep],
            self.normals[keep],
            self.measures[keep],
            self.origins[keep],
            self.weight[keep],
            self.line[keep],
            self.patch_mm,
            self.ray_counts,
            self.ray_phases,
        )


def with_normal(
    points: FloatArray,
    measures: FloatArray,
    lines: NDArray[np.intp],
    rays_from: FloatArray,
    normal: FloatArray,
    weight: FloatArray | None = None,
) -> Samples:
    """Samples with one surface normal on the scan ``lines`` (whose rays start at
    ``rays_from``, by line; weight 1 each unless given)."""
    n = len(points)
    return Samples(
        points.reshape(-1, 3),
        np.tile(normal, (n, 1)),
        measures.reshape(-1, 3),
        rays_from[lines].reshape(-1, 3),
        np.ones(n) if weight is None else weight,
        np.asarray(lines, dtype=np.intp).ravel(),
    )


def no_samples() -> Samples:
    """No samples: the scan does not cross the feature."""
    empty = np.zeros((0, 3))
    return Samples(empty, empty, empty, empty, np.zeros(0), np.zeros(0, dtype=np.intp))
