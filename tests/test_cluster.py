"""Work on a Dask cluster (issue 15, item 3): the same results as in one process, through
the library and the CLI, and a clear error when Dask is missing or its scheduler silent.

The cluster is a ``distributed.LocalCluster`` of two worker processes (spawned, not
forked), so everything the work needs really is pickled, sent and rebuilt there.
"""

from __future__ import annotations

import json
import pickle
import sys
from collections.abc import Iterator

import numpy as np
import pytest

import apo_kb
from apo_kb import cluster
from apo_kb.cluster import ClusterError, dask_client, dask_map
from apo_kb.kb import KnowledgeBase
from apo_kb.sensor_geometry.scene import RayCaster, scene_geometry
from tests.conftest import run_cli

distributed = pytest.importorskip("distributed", reason="the dask extra is part of dev")


@pytest.fixture(scope="module")
def kb() -> KnowledgeBase:
    return apo_kb.load_catalog()


@pytest.fixture(scope="module")
def client() -> Iterator[object]:
    with dask_client(cluster.LOCAL, jobs=2) as c:
        yield c


def _square(x: int) -> int:
    return x * x


def test_dask_map_keeps_the_items_order(client: object) -> None:
    assert list(dask_map(_square, list(range(23)), client)) == [x * x for x in range(23)]
    assert list(dask_map(_square, [], client)) == []


def test_trials_on_the_cluster_give_the_report_of_one_process(
    kb: KnowledgeBase, client: object
) -> None:
    """Byte for byte: the workers rebuild the ray casters from the pickled meshes, and each
    trial draws from its own generator."""
    strategy = apo_kb.plan(kb, "block_into_hole_w20")
    one = apo_kb.simulate(kb, strategy, trials=10, seed=4, candidates=2)
    there = apo_kb.simulate(kb, strategy, trials=10, seed=4, candidates=2, dask=client)
    assert json.dumps(there.to_dict()) == json.dumps(one.to_dict())


def test_plans_on_the_cluster_are_the_plans_of_one_process(
    kb: KnowledgeBase, client: object
) -> None:
    ids = sorted(kb.instances)
    here = apo_kb.plan_all(kb, ids)
    there = apo_kb.plan_all(kb, ids, dask=client)
    assert [type(s) for s in there] == [type(s) for s in here]
    assert [s.to_dict() for s in there] == [s.to_dict() for s in here]  # type: ignore[union-attr]
    assert all(s.geometry is None for s in there)  # type: ignore[union-attr]


def test_the_cli_runs_on_a_scheduler_named_by_its_address(client: object) -> None:
    address = client.scheduler.address  # type: ignore[attr-defined]
    argv = ["simulate", "peg_in_hole_r5", "--trials", "6", "--candidates", "2"]
    code, here = run_cli(*argv, "--format", "json", "--jobs", "1")
    code_there, there = run_cli(*argv, "--format", "json", "--dask", address)
    assert (code, code_there) == (0, 0)
    assert there == here
    code, here = run_cli("plan", "--format", "json", "--jobs", "1")
    code_there, there = run_cli("plan", "--format", "json", "--dask", address)
    assert code_there == code and there == here


def test_a_silent_scheduler_is_a_one_line_error(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 1)
    code, out = run_cli("plan", "peg_in_hole_r5", "--dask", "tcp://127.0.0.1:9")
    err = capsys.readouterr().err
    assert code == 2, err
    assert "cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'" in err
    assert "Traceback" not in err and out == ""


def test_without_dask_installed_the_error_says_how_to_install_it(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(ClusterError, match=r"pip install 'apo-kb\[dask\]'"):
        list(dask_map(_square, [1, 2], cluster.LOCAL))
    code, _ = run_cli("simulate", "peg_in_hole_r5", "--trials", "2", "--dask", "local")
    assert code == 2
    assert "apo-kb[dask]" in capsys.readouterr().err


def test_ray_casters_and_scene_geometry_pickle_and_hit_the_same(kb: KnowledgeBase) -> None:
    geometry = scene_geometry(kb, kb.instances["peg_in_hole_r5"].value.scene).build()
    rng = np.random.default_rng(0)
    origins = rng.uniform(-30, 30, (500, 3)) + np.array([0.0, 0.0, 120.0])
    directions = rng.normal(size=(500, 3)) + np.array([0.0, 0.0, -3.0])
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    copy = pickle.loads(pickle.dumps(geometry))
    assert "_caster" not in copy.__dict__ and "collision" not in copy.__dict__
    expected, owners = geometry.first_hits(origins, directions)
    distances, copied_owners = copy.first_hits(origins, directions)
    assert np.isfinite(expected).sum() > 100  # the rays do reach the parts
    assert np.array_equal(distances, expected) and copied_owners == owners
    caster = RayCaster(geometry.combined[0], geometry.engine)
    again = pickle.loads(pickle.dumps(caster))
    assert np.array_equal(again.first(origins, directions)[0], expected)
