"""Work shared among the workers of a Dask cluster, with the results in the order of the
work (``dask.distributed``: the optional extra ``pip install 'apo-kb[dask]'``).

For work that outgrows one machine (calibration studies, sweeps over design variants,
whole assembly lines), :func:`dask_map` does what :func:`~apo_kb.parallel.forked_map`
does, on the workers of a cluster: the work function, with everything it refers to (a
strategy, a simulated sensor, a knowledge base), is pickled and sent to every worker
once (``Client.scatter(..., broadcast=True)``); the items go out in pieces and the
results come back in the items' order.  A ray caster is not pickled: it is built again
from its mesh on the worker that unpickles it
(:meth:`~apo_kb.sensor_geometry.scene.RayCaster.__reduce__`), and gives the same hits.
Each trial draws from a generator seeded by its own numbers, so the results do not
depend on the cluster, its workers or the order they run in.

Every worker needs apo-kb (the same version) and ``dask.distributed`` installed; the
meshes travel inside the pickled work, so the workers need no catalogue files.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, TypeVar

from apo_kb.exceptions import ApoKbError

__all__ = ["LOCAL", "ClusterError", "Dask", "dask_client", "dask_map"]

T = TypeVar("T")
R = TypeVar("R")

Dask = Any
"""Where work runs on Dask: a scheduler's address (``tcp://host:8786``), :data:`LOCAL`, or
a ``distributed.Client`` the caller made (and closes)."""

LOCAL = "local"
"""The address that asks for a ``LocalCluster`` on this machine, one single-threaded worker
process per job."""

CONNECT_TIMEOUT_S = 10
"""How long to wait for a scheduler's address to answer."""


class ClusterError(ApoKbError):
    """Dask is not installed, or its scheduler cannot be reached."""


def _distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise ClusterError(
            "running on Dask needs dask.distributed: pip install 'apo-kb[dask]'"
        ) from None
    return distributed


@contextmanager
def dask_client(dask: Dask, jobs: int = 1) -> Iterator[Any]:
    """A ``distributed.Client`` for ``dask``: the caller's own client as it is; for
    :data:`LOCAL`, a new ``LocalCluster`` of ``jobs`` single-threaded worker processes,
    closed on exit; otherwise a client connected to the scheduler at that address.

    Raises:
        ClusterError: dask.distributed is not installed, or the scheduler does not answer.
    """
    if not isinstance(dask, str):
        yield dask
        return
    distributed = _distributed()
    if dask == LOCAL:
        with (
            distributed.LocalCluster(
                n_workers=max(jobs, 1),
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
            ) as cluster,
            distributed.Client(cluster) as client,
        ):
            yield client
        return
    try:
        client = distributed.Client(dask, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError, ValueError) as error:
        raise ClusterError(f"cannot reach the Dask scheduler at {dask!r}: {error}") from None
    with client:
        yield client


def dask_map(work: Callable[[T], R], items: Sequence[T], dask: Dask, jobs: int = 1) -> Iterator[R]:
    """``work(item)`` for every item, in the items' order, on the workers of ``dask``
    (:func:`dask_client`; ``jobs``: the workers of a local cluster).  The work is sent to
    each worker once; the items in :data:`~apo_kb.parallel.PIECES_PER_JOB` pieces per
    worker.

    Raises:
        ClusterError: dask.distributed is not installed, or the scheduler does not answer.
    """
    from apo_kb.parallel import PIECES_PER_JOB, pieces

    if not items:
        return
    with dask_client(dask, jobs) as client:
        workers = max(len(client.scheduler_info().get("workers", {})), 1)
        chunks = pieces(items, min(workers * PIECES_PER_JOB, len(items)))
        shared = client.scatter(work, broadcast=True, hash=False)
        futures = client.map(_run_chunk, chunks, work=shared, pure=False)
        try:
            for future in futures:
                yield from future.result()
        finally:
            client.cancel([*futures, shared])


def _run_chunk(items: list[Any], work: Callable[[Any], Any]) -> list[Any]:
    return [work(item) for item in items]
