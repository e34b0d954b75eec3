"""Contact analysis of one configuration: the sextuplet with its subspaces.

Example:
    >>> import numpy as np
    >>> contacts = ContactSet.from_arrays([[0, 0, 0]], [[0, 0, 1]])
    >>> analyse(contacts).sextuplet
    (2, 1, 0, 1, 0, 0)
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from apo_kb.contact.cone import Cones, TranslationAnalysis
from apo_kb.contact.rotation import RotationAnalysis, Rotations, rotation_rate_batch
from apo_kb.contact.vectors import (
    DegenerateGeometryError,
    as_directions,
    as_points,
    exact_integer_batch,
    shaped_rows,
)
from apo_kb.tolerance import TOL

__all__ = [
    "BATCH_ELEMENTS",
    "AnalysisBatch",
    "ContactAnalysis",
    "ContactSet",
    "analyse",
    "analyse_batch",
]

FloatArray = NDArray[np.float64]
Sextuplet = tuple[int, int, int, int, int, int]


@dataclass(frozen=True, eq=False)
class ContactSet:
    """Point contacts between the manipulated object and its environment, checked.

    Build it with :meth:`from_arrays`, which rejects degenerate geometry.
    """

    points: FloatArray
    """``(k, 3)`` contact points."""

    normals: FloatArray
    """``(k, 3)`` environment normals, pointing towards the manipulated object."""

    rotation_axis: FloatArray
    """Axis of the one allowed rotation (default vertical)."""

    reference_point: FloatArray
    """The manipulated object's reference point, on the rotation axis."""

    @classmethod
    def from_arrays(
        cls,
        points: ArrayLike,
        normals: ArrayLike,
        rotation_axis: ArrayLike = (0.0, 0.0, 1.0),
        reference_point: ArrayLike = (0.0, 0.0, 0.0),
    ) -> ContactSet:
        """Check and build a contact set.

        Raises:
            DegenerateGeometryError: non-finite points, zero or non-finite
                normals or axis, or different numbers of points and normals.
        """
        p = as_points(points)
        n = as_directions(normals)
        if len(p) != len(n):
            raise DegenerateGeometryError(f"{len(p)} points but {len(n)} normals")
        axis = as_directions(np.asarray(rotation_axis, dtype=np.float64).reshape(1, 3), "axis")
        ref = as_points(np.asarray(reference_point, dtype=np.float64).reshape(1, 3), "reference")
        return cls(p, n, axis[0], ref[0])

    def __len__(self) -> int:
        return len(self.points)


@dataclass(frozen=True, eq=False)
class ContactAnalysis:
    """The DOF sextuplet of a contact state, with the translational subspaces."""

    translation: TranslationAnalysis
    """Translational triplet, subspaces and region."""

    rotation: RotationAnalysis
    """Rotational triplet about the configuration's axis."""

    @property
    def sextuplet(self) -> Sextuplet:
        """The translational triplet followed by the rotational one."""
        t, r = self.translation.triplet, self.rotation.triplet
        return (t[0], t[1], t[2], r[0], r[1], r[2])

    @property
    def exact(self) -> bool:
        """Whether every decision was made in exact arithmetic."""
        return self.translation.exact and self.rotation.exact

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (the ``apo-kb analyse`` record)."""
        t = self.translation
        return {
            "translation": {
                "triplet": list(t.triplet),
                "region": t.region,
                "maintaining": _rows(t.maintaining),
                "detaching": _rows(t.detaching),
                "constraining": _rows(t.constraining),
            },
            "rotation": {"triplet": list(self.rotation.triplet), "kind": self.rotation.kind},
            "sextuplet": list(self.sextuplet),
            "exact": self.exact,
        }


def _rows(basis: FloatArray) -> list[list[float]]:
    return [[float(round(x, 15)) + 0.0 for x in row] for row in basis]


BATCH_ELEMENTS = 1 << 21
"""About how many numbers one array of a batch may hold: configurations of ``k`` contacts
are analysed at most ``BATCH_ELEMENTS // k**3`` at a time (the products of ``k`` normals
with their ``k (k - 1)`` candidate rays are the largest array), so that memory stays near
16 MB per array however many configurations come in."""


def analyse(contacts: ContactSet) -> ContactAnalysis:
    """Compute the sextuplet and the subspaces of a checked contact set."""
    return _analyse_arrays(
        contacts.points[None],
        contacts.normals[None],
        contacts.rotation_axis,
        contacts.reference_point,
    ).item(0)


@dataclass(frozen=True, eq=False)
class _Group:
    """The analyses of one chunk of a batch's configurations with the same contact count."""

    translation: Cones
    """Their translational parts."""

    rotation: Rotations
    """Their rotational parts."""

    def item(self, row: int) -> ContactAnalysis:
        return ContactAnalysis(self.translation.item(row), self.rotation.item(row))


def _analyse_arrays(
    points: FloatArray, normals: FloatArray, axis: FloatArray, reference: FloatArray
) -> _Group:
    """Analyse ``(b, k, 3)`` checked points and normals about one axis and reference point."""
    rows, ok = exact_integer_batch(normals, TOL.exact_max_rotation)
    cones = Cones.of(normals, rows)
    rates, eps, exact = rotation_rate_batch(points, normals, axis, reference, rows, ok)
    return _Group(cones, Rotations.of(rates, eps, exact))


@dataclass(frozen=True, eq=False)
class AnalysisBatch:
    """The analyses of many configurations, made at once by :func:`analyse_batch`.

    :attr:`sextuplets` and :attr:`exact` hold every configuration's result as
    arrays; ``batch[i]`` is the :class:`ContactAnalysis` of configuration ``i``,
    with its subspaces, equal to ``analyse`` of that configuration alone.
    """

    sextuplets: NDArray[np.int64]
    """``(n, 6)``: the sextuplet of each configuration, in input order."""

    exact: NDArray[np.bool_]
    """``(n,)``: whether every decision for the configuration was exact."""

    _groups: tuple[_Group, ...]
    """The chunks, each analysed at once."""

    _group_of: NDArray[np.int64]
    """``(n,)``: the chunk of each configuration."""

    _row_of: NDArray[np.int64]
    """``(n,)``: each configuration's row in its chunk."""

    def __len__(self) -> int:
        return len(self._group_of)

    def __getitem__(self, index: int) -> ContactAnalysis:
        return self._groups[int(self._group_of[index])].item(int(self._row_of[index]))

    def __iter__(self) -> Iterator[ContactAnalysis]:
        return (self[i] for i in range(len(self)))


def analyse_batch(
    points: Sequence[ArrayLike],
    normals: Sequence[ArrayLike],
    rotation_axis: ArrayLike = (0.0, 0.0, 1.0),
    reference_point: ArrayLike = (0.0, 0.0, 0.0),
) -> AnalysisBatch:
    """Analyse many configurations at once: the same results as :func:`analyse` one by one.

    Configurations with the same number of contacts are analysed together as
    arrays (in chunks of at most :data:`BATCH_ELEMENTS` numbers), which is much faster
    than one call each when there are many with few contacts each.

    Args:
        points: Per configuration, its ``(k, 3)`` contact points.
        normals: Per configuration, its ``(k, 3)`` environment normals.
        rotation_axis: Axis of the one allowed rotation, shared by all.
        reference_point: The reference point on the axis, shared by all.

    Raises:
        DegenerateGeometryError: as :meth:`ContactSet.from_arrays`, with the
            configuration's position in the message.

    Example:
        >>> batch = analyse_batch([[[0, 0, 0]], []], [[[0, 0, 1]], []])
        >>> batch.sextuplets.tolist()
        [[2, 1, 0, 1, 0, 0], [3, 0, 0, 1, 0, 0]]
    """
    if len(points) != len(normals):
        raise DegenerateGeometryError(
            f"{len(points)} point lists but {len(normals)} normal lists", code="bad-size"
        )
    axis = as_directions(np.asarray(rotation_axis, dtype=np.float64).reshape(1, 3), "axis")[0]
    ref = as_points(np.asarray(reference_point, dtype=np.float64).reshape(1, 3), "reference")[0]
    p_list = [_config_rows(p, "point", i) for i, p in enumerate(points)]
    n_list = [_config_rows(n, "normal", i) for i, n in enumerate(normals)]
    counts = np.array([len(p) for p in p_list], dtype=np.int64)
    for i, (p, n) in enumerate(zip(p_list, n_list, strict=True)):
        if len(p) != len(n):
            raise DegenerateGeometryError(
                f"configuration {i}: {len(p)} points but {len(n)} normals", code="bad-size"
            )
    flat_p = _checked(p_list, counts, as_points, "point")
    flat_n = _checked(n_list, counts, as_directions, "normal")
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]]) if len(counts) else counts
    groups: list[_Group] = []
    group_of = np.zeros(len(counts), dtype=np.int64)
    row_of = np.zeros(len(counts), dtype=np.int64)
    sextuplets = np.zeros((len(counts), 6), dtype=np.int64)
    exact = np.zeros(len(counts), dtype=bool)
    for k in np.unique(counts).tolist():
        same_count = np.flatnonzero(counts == k)
        size = max(1, BATCH_ELEMENTS // max(k**3, 1))
        for start in range(0, len(same_count), size):
            members = same_count[start : start + size]
            rows = starts[members][:, None] + np.arange(k)
            group = _analyse_arrays(flat_p[rows], flat_n[rows], axis, ref)
            sextuplets[members, :3] = group.translation.triplets
            sextuplets[members, 3:] = group.rotation.triplets
            exact[members] = group.translation.exact & group.rotation.exact
            group_of[members] = len(groups)
            row_of[members] = np.arange(len(members))
            groups.append(group)
    return AnalysisBatch(sextuplets, exact, tuple(groups), group_of, row_of)


def _config_rows(values: ArrayLike, what: str, index: int) -> FloatArray:
    """One configuration's points or normals as ``(k, 3)`` floats (checked later, all at once)."""
    try:
        return shaped_rows(values, what)
    except DegenerateGeometryError as error:
        raise _in_configuration(error, index) from error


def _in_configuration(error: DegenerateGeometryError, index: int) -> DegenerateGeometryError:
    """The same error, its message naming configuration ``index``."""
    return DegenerateGeometryError(
        f"configuration {index}: {error}", error.index, code=error.code, field=error.field
    )


def _checked(
    arrays: list[FloatArray],
    counts: NDArray[np.int64],
    check: Callable[[FloatArray, str], FloatArray],
    what: str,
) -> FloatArray:
    """All configurations' rows in one array, checked by ``check`` at once."""
    flat = np.concatenate(arrays) if arrays else np.zeros((0, 3))
    try:
        return check(flat, what)
    except DegenerateGeometryError as error:
        if error.index is None:
            raise
        config = int(np.searchsorted(np.cumsum(counts), error.index, side="right"))
        try:
            check(arrays[config], what)  # the same problem, numbered within its configuration
        except DegenerateGeometryError as own:
            raise _in_configuration(own, config) from None
        raise
