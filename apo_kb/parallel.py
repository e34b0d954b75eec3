"""Work shared among forked worker processes, with the results in the order of the work.

The work function is not sent to the workers: they inherit it by forking, with
everything it refers to (a scene's ray caster, a knowledge base), so only the items and
the results cross between processes and must pickle.  Where processes cannot be forked
(not on Linux or macOS), the work runs in this process.

The work must not build Embree scenes in the workers: Embree builds with TBB's worker
threads, and a forked worker inherits TBB's locks in whatever state those threads held
them at the fork, so a build there can wait forever (seen as a hang in the test suite,
2026-12-17).  Callers build what the work needs before they map
(:meth:`~apo_kb.sensor_geometry.scene.SceneGeometry.build`,
:meth:`~apo_kb.sensing.lrf.SimulatedLRF.build`); a ray caster builds its scene when it is
made (:class:`~apo_kb.sensor_geometry.scene.RayCaster`), and queries use no TBB threads.
"""

from __future__ import annotations

import itertools
import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from apo_kb.cluster import Dask

__all__ = ["PIECES_PER_JOB", "default_jobs", "forked_map", "pieces", "shared_map"]

T = TypeVar("T")
R = TypeVar("R")

PIECES_PER_JOB = 4
"""Pieces each worker's share of the items is cut into, so that results come back while
the work runs and a slow piece does not hold the others up."""

_WORK: Callable[[Any], Any] | None = None
"""The work of the map in progress, for the forked workers."""


def default_jobs() -> int:
    """The worker processes a run uses by default: one per core this process may use."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


def shared_map(
    work: Callable[[T], R], items: Sequence[T], jobs: int = 1, dask: Dask | None = None
) -> Iterator[R]:
    """``work(item)`` for every item, in the items' order: on the workers of the Dask
    cluster ``dask`` (:func:`apo_kb.cluster.dask_map`; ``jobs`` workers for a local one)
    when it is given, otherwise in ``jobs`` forked processes (:func:`forked_map`)."""
    if dask is None:
        return forked_map(work, items, jobs)
    from apo_kb.cluster import dask_map

    return dask_map(work, items, dask, jobs)


def pieces(items: Sequence[T], count: int) -> list[list[T]]:
    """``items`` cut into ``count`` consecutive pieces whose sizes differ by at most one.

    Example:
        >>> pieces([1, 2, 3, 4, 5], 2)
        [[1, 2, 3], [4, 5]]
    """
    size, extra = divmod(len(items), count)
    bounds = [k * size + min(k, extra) for k in range(count + 1)]
    return [list(items[a:b]) for a, b in itertools.pairwise(bounds)]


def forked_map(work: Callable[[T], R], items: Sequence[T], jobs: int = 1) -> Iterator[R]:
    """``work(item)`` for every item, in the items' order, in ``jobs`` forked worker
    processes (in this process when ``jobs`` is 1, when there is one item, or where
    processes cannot be forked)."""
    count = min(jobs * PIECES_PER_JOB, len(items))
    if jobs <= 1 or count <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        yield from map(work, items)
        return
    global _WORK
    if _WORK is not None:  # a map inside a worker's work: run it here
        yield from map(work, items)
        return
    chunks = pieces(items, count)
    _WORK = work
    try:
        context = multiprocessing.get_context("fork")
        with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
            for results in pool.map(_run_chunk, chunks):
                yield from results
    finally:
        _WORK = None


def _run_chunk(items: list[Any]) -> list[Any]:
    assert _WORK is not None, "a worker was started without its work"
    return [_WORK(item) for item in items]
