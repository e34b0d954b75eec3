"""Edge events of a scan: depth discontinuities along each laser line (both sides of each
height step, :func:`edge_events`) and creases (where the line's slope changes,
:func:`crease_events`).  The edge points a feature's fit uses are chosen from these
(``sensing/association.py``); the fits themselves are in :mod:`apo_kb.primitives.fits`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from apo_kb.sensing.lrf import ScanLine
from apo_kb.tolerance import TOL

__all__ = ["EdgeEvents", "crease_events", "edge_events"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class EdgeEvents:
    """Every step along the laser lines, with both of its sides, for model-based matching."""

    points: FloatArray
    """Edge point estimates (rows)."""

    line: NDArray[np.intp]
    """Index of the laser line of each point."""

    ray: NDArray[np.intp]
    """Index, along its line, of the last ray on the point's own surface."""

    side: NDArray[np.intp]
    """+1 when the ray index grows across the step from this point, -1 when it falls, 0 for
    a crease."""


CREASE_DEG = 20.0
"""Turn of a laser line's profile that counts as a crease (a convex or concave corner the
laser sees both sides of, with no step between them)."""

CREASE_RAYS = 3
"""Rays on each side of a crease that its two local lines are fitted to."""


def edge_events(lines: Sequence[ScanLine], min_step_mm: float) -> EdgeEvents:
    """Both sides of every height step and of every run of rays without points (a slot, a
    hole, a shadow), and every crease (:func:`crease_events`).

    Each side's edge lies between its last ray on its own surface and where the neighbouring
    ray across the step would have met that surface; its estimate is the midpoint of the
    two, which removes the bias of taking the last point (half the ray spacing) on average.
    Which events belong to a feature is decided by matching with a predicted scan
    (:func:`apo_kb.sensing.association.expected_events`) and by distance from the feature
    (:func:`apo_kb.sensing.association.edge_distance`).  The lines of a scan share their ray
    directions."""
    if not lines:
        return EdgeEvents(np.zeros((0, 3)), *(np.zeros(0, dtype=np.intp) for _ in range(3)))
    rays = len(lines[0].points)
    # every line's valid rays, in order, as one sequence; pairs never span two lines
    flat = np.concatenate([line.points for line in lines])
    flat_valid = ~np.isnan(flat[:, 0])
    idx = np.flatnonzero(flat_valid)
    ia, ib = idx[:-1], idx[1:]
    same_line = ia // rays == ib // rays
    step = same_line & ((ib - ia > 1) | (np.abs(flat[ia, 2] - flat[ib, 2]) > min_step_mm))
    # both sides of each step, in order: the side before it, then the side after it
    own = np.column_stack([ia[step], ib[step]]).ravel()
    beside = np.column_stack([ia[step] + 1, ib[step] - 1]).ravel()
    sign = np.tile([1, -1], int(step.sum()))
    directions = lines[0].directions
    origins = np.array([line.origin for line in lines])
    line_of_own = own // rays
    point, ray = flat[own], directions[beside % rays]
    keep = np.abs(ray[:, 2]) > 0
    own, point, ray, sign, line_of_own = (
        own[keep],
        point[keep],
        ray[keep],
        sign[keep],
        line_of_own[keep],
    )
    origin = origins[line_of_own]
    meet = origin + ray * ((point[:, 2] - origin[:, 2]) / ray[:, 2])[:, None]
    points, line_of = [0.5 * (point + meet)], [line_of_own.astype(np.intp)]
    ray_of, side_of = [(own % rays).astype(np.intp)], [sign.astype(np.intp)]
    crease_points, crease_lines, crease_rays = crease_events(lines, min_step_mm)
    points.append(crease_points)
    line_of.append(crease_lines)
    ray_of.append(crease_rays)
    side_of.append(np.zeros(len(crease_rays), dtype=np.intp))
    return EdgeEvents(
        np.concatenate([np.zeros((0, 3)), *points]),
        np.concatenate([np.zeros(0, dtype=np.intp), *line_of]),
        np.concatenate([np.zeros(0, dtype=np.intp), *ray_of]),
        np.concatenate([np.zeros(0, dtype=np.intp), *side_of]),
    )


def crease_events(
    lines: Sequence[ScanLine], min_step_mm: float
) -> tuple[FloatArray, NDArray[np.intp], NDArray[np.intp]]:
    """Creases of the laser lines: where lines fitted to the ``CREASE_RAYS`` points on either
    side of a point (within the laser plane; neighbouring rays, with no gap or step among
    them) turn by more than ``CREASE_DEG`` and by more than at the neighbouring points; the
    crease is where the two lines meet.  Returns the crease points, the line and the ray
    of each.  The lines of a scan share their ray directions."""
    k = CREASE_RAYS
    none = (np.zeros((0, 3)), np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp))
    if not lines or len(lines[0].directions) < 2 * k + 3:
        return none
    d = lines[0].directions
    slit = d[-1] - d[0]
    slit = slit / np.linalg.norm(slit)
    depth = d[len(d) // 2] - (d[len(d) // 2] @ slit) * slit
    depth = depth / np.linalg.norm(depth)
    origins = np.array([line.origin for line in lines])
    points = np.array([line.points for line in lines])  # (lines, rays, 3), NaN: no point
    valid = ~np.isnan(points[..., 0])
    rel = np.nan_to_num(points - origins[:, None, :])
    a, b = rel @ slit, rel @ depth  # coordinates within each laser plane
    smooth = valid[:, :-1] & valid[:, 1:]
    smooth &= np.abs(np.nan_to_num(np.diff(points[..., 2], axis=1))) <= min_step_mm
    rough = np.concatenate([np.zeros((len(lines), 1)), np.cumsum(~smooth, axis=1)], axis=1)
    rays = len(d)
    centre = np.arange(k, rays - k)
    whole = rough[:, centre + k] == rough[:, centre - k]  # 2k smooth steps around the centre
    # the point between the windows is left out: the corner lies on one side of it or the other
    sums = _running_sums(a, b)
    left = _window_lines(sums, centre - k, k)
    right = _window_lines(sums, centre + 1, k)
    cos_turn = np.abs(left[2] * right[2] + left[3] * right[3])
    turn = np.where(whole, np.degrees(np.arccos(np.clip(cos_turn, 0.0, 1.0))), 0.0)
    peak = np.zeros_like(turn, dtype=bool)
    inner = turn[:, 1:-1]
    peak[:, 1:-1] = (inner > CREASE_DEG) & (inner >= turn[:, :-2]) & (inner >= turn[:, 2:])
    line_of, at = np.nonzero(peak)
    # near a corner several centres see clean windows on both sides, all turning alike:
    # one crease per corner, the first
    keep = np.ones(len(at), dtype=bool)
    for j in range(1, len(at)):
        keep[j] = line_of[j] != line_of[j - 1] or at[j] - at[j - 1] > k
    line_of, at = line_of[keep], at[keep]
    if not len(line_of):
        return none
    p1 = np.column_stack([left[0][line_of, at], left[1][line_of, at]])
    u1 = np.column_stack([left[2][line_of, at], left[3][line_of, at]])
    p2 = np.column_stack([right[0][line_of, at], right[1][line_of, at]])
    u2 = np.column_stack([right[2][line_of, at], right[3][line_of, at]])
    det = u1[:, 0] * (-u2[:, 1]) - (-u2[:, 0]) * u1[:, 1]
    ok = np.abs(det) > TOL.planarity
    diff = p2 - p1
    t = (diff[:, 0] * (-u2[:, 1]) - (-u2[:, 0]) * diff[:, 1]) / np.where(ok, det, 1.0)
    meet = p1 + t[:, None] * u1
    out = origins[line_of] + meet[:, :1] * slit + meet[:, 1:] * depth
    return out[ok], line_of[ok].astype(np.intp), centre[at][ok].astype(np.intp)


def _running_sums(a: FloatArray, b: FloatArray) -> FloatArray:
    """Running sums along each line of ``a``, ``b``, ``a²``, ``b²`` and ``ab``, from 0: shape
    (5, lines, rays + 1)."""
    moments = np.stack([a, b, a * a, b * b, a * b])
    return np.concatenate([np.zeros((5, *a.shape[:1], 1)), np.cumsum(moments, axis=2)], axis=2)


def _window_lines(
    sums: FloatArray, starts: NDArray[np.intp], size: int
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Centroid (a, b) and unit direction (a, b) of the total-least-squares line through
    each window ``[start, start + size)`` of every line, from the running sums."""
    sa, sb, saa, sbb, sab = sums[:, :, starts + size] - sums[:, :, starts]
    ma, mb = sa / size, sb / size
    angle = 0.5 * np.arctan2(
        2 * (sab - size * ma * mb), (saa - size * ma * ma) - (sbb - size * mb * mb)
    )
    return ma, mb, np.cos(angle), np.sin(angle)
