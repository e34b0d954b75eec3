"""Measuring a feature from one scan: its fit to the points (edge points matched to it, a
face's points on its patch), as rows, values and noise for the belief's update."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from apo_kb.contact.subspace import complement_basis
from apo_kb.models.sensor import Noise
from apo_kb.planning.evaluation import measurement_rows
from apo_kb.sensing.association import edge_distance
from apo_kb.sensing.fitting import CircleFit, fit_circle, fit_line, fit_plane
from apo_kb.sensing.lrf import ScanLine
from apo_kb.sensor_geometry.features import PlannedFeature, face_patch
from apo_kb.tolerance import TOL

__all__ = ["OUTLIER_SIGMAS", "Measured", "block_diagonal", "measure", "point_sigma"]

FloatArray = NDArray[np.float64]

OUTLIER_SIGMAS = 3.0
"""A face's point this many noise deviations off the median level is not the face's."""


def point_sigma(noise: Noise, spacing_mm: float) -> float:
    """A measured point's deviation in any direction, at most: the noise, and for an edge
    point where the edge falls between two rays ``spacing_mm`` apart (0 for a face)."""
    return math.sqrt(noise.sigma_range_mm**2 + noise.sigma_lateral_mm**2 + spacing_mm**2 / 12)


def block_diagonal(blocks: list[FloatArray]) -> FloatArray:
    size = sum(len(b) for b in blocks)
    out = np.zeros((size, size))
    start = 0
    for block in blocks:
        out[start : start + len(block), start : start + len(block)] = block
        start += len(block)
    return out


Measured = tuple[FloatArray, FloatArray, FloatArray]
"""Rows, measured values and their noise covariance, of one feature."""


def _centre(circle: CircleFit, f: PlannedFeature, q: FloatArray, rotation: bool) -> Measured:
    """A fitted circle's centre displacement along the feature's measured directions."""
    d = f.directions[:, :2]
    cov = d @ circle.covariance[:2, :2] @ d.T
    values = d @ (circle.centre - f.centre[:2])
    return measurement_rows(f, q, rotation, f.centre), values, cov + np.eye(len(d)) * TOL.round_off


def _inliers(points: FloatArray, residual: FloatArray, limit: float) -> FloatArray | None:
    """The edge points within ``limit`` of a first fit, for a second one (the others are
    another edge's); None when there is nothing to leave out or too little would stay."""
    keep = residual <= limit
    return points[keep] if 3 <= int(keep.sum()) < len(points) else None


def measure(
    f: PlannedFeature,
    lines: list[ScanLine],
    edges: FloatArray,
    reaches: tuple[float, float],
    q: FloatArray,
    rotation: bool,
    outlier_mm: float,
    edge_outlier_mm: float,
) -> Measured:
    """Rows, measured values and noise of one feature, from its fit to the scan
    (``reaches``: the search window and a small face's
    :func:`~apo_kb.sensor_geometry.features.patch_margin`; a face's points farther
    than ``outlier_mm`` from their median level are left out; an edge's farther than
    ``edge_outlier_mm`` from its first fit are left out of a second one; an edge's points
    are those matched to :func:`expected_events`, which lie on its planned samples, so a
    straight edge's on its :func:`~apo_kb.sensor_geometry.features.edge_span`)."""
    c = f.centre
    window, margin = reaches
    if f.kind == "straight_edge":
        assert f.direction is not None
        chosen = edges[edge_distance(f, edges) <= window]
        line = fit_line(chosen)
        kept = _inliers(chosen, np.abs((chosen[:, :2] - line.point) @ line.normal), edge_outlier_mm)
        line = line if kept is None else fit_line(kept)
        d = line.direction if line.direction @ f.direction[:2] >= 0 else -line.direction
        at = np.array([*line.point, c[2]])  # the fit's centroid: offset and angle independent
        values = [float(m[:2] @ (line.point - c[:2])) for m in f.directions]
        variances = [line.sigma_offset**2] * len(f.directions)
        rows = measurement_rows(f, q, rotation, at)
        if len(rows) > len(values):
            nominal = f.direction[:2] / np.linalg.norm(f.direction[:2])
            values.append(math.atan2(nominal[0] * d[1] - nominal[1] * d[0], float(nominal @ d)))
            variances.append(line.sigma_angle**2)
        return rows, np.array(values), np.diag(np.maximum(variances, TOL.round_off))
    if f.kind == "circular_edge":
        chosen = edges[edge_distance(f, edges) <= window]
        circle = fit_circle(chosen, f.size, c)
        radial = np.linalg.norm(chosen[:, :2] - circle.centre, axis=1)
        kept = _inliers(chosen, np.abs(radial - f.size), edge_outlier_mm)
        return _centre(circle if kept is None else fit_circle(kept, f.size, c), f, q, rotation)
    points = np.concatenate([line.points[line.valid] for line in lines]).reshape(-1, 3)
    assert f.normal is not None
    if f.kind == "planar_face":
        n = f.normal
        rel = points - c
        # the patch, shrunk by the window so that no neighbouring surface of a displaced
        # object falls in it
        half = face_patch(f.size, window, margin) / 2
        in_plane = np.abs(rel @ complement_basis(2, n[None, :]).T).max(axis=1)
        chosen = points[(np.abs(rel @ n) <= window) & (in_plane <= half)]
        # without the points off the face's level (a neighbouring face's): the median is
        # the face's as long as most points are on it
        level = (chosen - c) @ n
        chosen = chosen[np.abs(level - np.median(level)) <= outlier_mm] if len(level) else chosen
        plane = fit_plane(chosen)
        at = chosen.mean(axis=0)  # on the fitted plane: its displacement along the normal
        return (
            measurement_rows(f, q, rotation, at),
            np.array([float(f.directions[0] @ (at - c))]),  # the row's direction, not n's sign
            np.array([[max(plane.sigma_offset**2, TOL.round_off)]]),
        )
    radial = np.linalg.norm(points[:, :2] - c[:2], axis=1)
    chosen = points[
        (np.abs(radial - f.size) <= window) & (np.abs(points[:, 2] - c[2]) <= 0.8 * f.size)
    ]
    return _centre(fit_circle(chosen, f.size, c), f, q, rotation)
