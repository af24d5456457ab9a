"""C-spaces in Zarr stores computed on a Dask cluster (a LocalCluster of 2 worker processes):
the same occupancy bytes as the .npz path, also when a worker is killed mid-run, and a store
zarr-python opens."""
import os
import threading
import time

import numpy as np
import pytest

distributed = pytest.importorskip("dask.distributed")
zarr = pytest.importorskip("zarr")
import cspace  # noqa: E402
from conftest import coarse_example  # noqa: E402
import cspace.distributed  # noqa: E402


COARSE = {"end = 358\nstep = 2": "end = 354\nstep = 6", "end = 60\nstep = 2": "end = 60\nstep = 5"}


@pytest.fixture(scope="module")
def task(tmp_path_factory):
    """The double turret at traverses of 6 degrees and elevations of 5 (60 x 15 x 60 x 15)."""
    return coarse_example(tmp_path_factory.mktemp("example"), COARSE)


@pytest.fixture(scope="module")
def expected(task):
    return cspace.Scene.load(task).compute()


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def test_a_store_computed_on_a_cluster_equals_the_npz(task, expected, client, tmp_path):
    store = tmp_path / "dt.zarr"
    meta = cspace.distributed.compute(task, store, client, chunks=[1, 15, 60, 15], progress=False)
    assert meta["occupied_cells"] == expected.meta["occupied_cells"]
    loaded = cspace.load(store)
    assert np.array_equal(loaded.occupancy, expected.occupancy)
    assert all(np.array_equal(loaded.factors[k], expected.factors[k]) for k in expected.factors)
    # zarr-python opens the store and reads the same array.
    z = zarr.open(str(store), mode="r")
    assert np.array_equal(z["occupancy"][:], expected.occupancy)
    assert z["occupancy"].chunks == (1, 15, 60, 15)
    assert z.attrs["cspace_meta"]["input_hash"] == expected.meta["input_hash"]
    # Submitted again, nothing is left to run and nothing changes.
    before = {p: p.read_bytes() for p in store.rglob("*") if p.is_file()}
    cspace.distributed.compute(task, store, client, chunks=[1, 15, 60, 15], progress=False)
    after = {p: p.read_bytes() for p in store.rglob("*") if p.is_file()}
    assert before == after


def test_an_altered_chunk_is_refused_by_cspace_s_readers_and_dask(task, expected, client,
                                                                   tmp_path):
    store = tmp_path / "dt.zarr"
    cspace.distributed.compute(task, store, client, chunks=[1, 15, 60, 15], progress=False)
    occupancy = cspace.distributed.open(store)
    assert occupancy.chunks[1:] == ((15,), (60,), (15,))
    assert np.array_equal(occupancy.compute(), expected.occupancy)
    factor = next(iter(expected.factors))
    assert np.array_equal(cspace.distributed.open(store, factor).compute(),
                          expected.factors[factor])
    # A chunk rolled by one cell keeps its count of occupied cells: zarr-python and
    # dask.array.from_zarr take it, cspace's readers refuse it by its content hash.
    z = zarr.open(str(store), mode="r+")
    index = next(i for i in range(60) if expected.occupancy[i].any())
    z["occupancy"][index] = np.roll(z["occupancy"][index], 1)
    assert not np.array_equal(z["occupancy"][:], expected.occupancy)
    with pytest.raises(cspace.CSpaceFileError, match="content hash differs"):
        cspace.load(store)
    with pytest.raises(cspace.CSpaceFileError, match="content hash differs"):
        cspace.distributed.open(store).compute()
    # Blocks other than the altered one read as they were.
    assert np.array_equal(cspace.distributed.open(store)[index + 1:].compute(),
                          expected.occupancy[index + 1:])
    for bad, error in [("g1--nothing", cspace.SettingError), ("../x", ValueError)]:
        with pytest.raises(error):
            cspace.distributed.open(store, bad)
    with pytest.raises(cspace.CSpaceFileError):
        cspace.distributed.open(tmp_path / "missing.zarr")


def test_an_occupancy_only_store_computed_on_a_cluster_equals_the_npz(task, expected, client,
                                                                      tmp_path):
    store = tmp_path / "alone.zarr"
    meta = cspace.distributed.compute(task, store, client, chunks=[1, 15, 60, 15],
                                      occupancy_only=True, progress=False)
    assert meta["occupied_cells"] == expected.meta["occupied_cells"]
    assert meta["factors"] == []
    loaded = cspace.load(store)
    assert np.array_equal(loaded.occupancy, expected.occupancy)
    assert loaded.factors == {}
    with pytest.raises(cspace.CSpaceFileError, match="another computation"):
        cspace.distributed.compute(task, store, client, chunks=[1, 15, 60, 15], progress=False)


def test_a_worker_killed_mid_run_changes_nothing(task, expected, client, tmp_path):
    store = tmp_path / "killed.zarr"
    markers = store / ".cspace" / "done"
    killed = []

    def kill_a_worker():
        # Once some units are done, kill one worker's process outright; its nanny starts a
        # new one and the scheduler reruns what it held.
        deadline = time.time() + 60
        while time.time() < deadline:
            if markers.is_dir() and len(os.listdir(markers)) >= 10:
                break
            time.sleep(0.005)
        worker = sorted(client.scheduler_info()["workers"])[0]
        killed.append((worker, len(os.listdir(markers))))
        try:
            client.run(os._exit, 1, workers=[worker])
        except Exception:
            pass  # the worker dies before it answers

    killer = threading.Thread(target=kill_a_worker)
    killer.start()
    meta = cspace.distributed.compute(task, store, client, chunks=[1, 5, 60, 15], progress=False)
    killer.join()
    (worker, done_at_kill), = killed
    units = len(os.listdir(markers))
    assert done_at_kill < units, "the run ended before the worker was killed"
    assert worker not in client.scheduler_info()["workers"], "the worker was not killed"
    assert meta["occupied_cells"] == expected.meta["occupied_cells"]
    assert np.array_equal(cspace.load(store).occupancy, expected.occupancy)


def test_units_run_by_hand_refuse_bad_input(task, tmp_path):
    scene = cspace.Scene.load(task)
    store = tmp_path / "s.zarr"
    factors, occupancy = scene.store_units(store)
    assert factors and occupancy
    with pytest.raises(cspace.SettingError, match="unit"):
        scene.run_unit(store, "factor-999-0")
    with pytest.raises(cspace.CSpaceFileError, match="needs every factor unit"):
        scene.run_unit(store, occupancy[0])
    with pytest.raises(cspace.CSpaceFileError, match="not done"):
        scene.finish_store(store)
    with pytest.raises(cspace.CSpaceFileError, match="another computation"):
        scene.store_units(store, method="surface")
    with pytest.raises(cspace.CSpaceFileError, match="another computation"):
        scene.store_units(store, occupancy_only=True)
    with pytest.raises(cspace.SettingError, match="chunks"):
        scene.store_units(tmp_path / "t.zarr", chunks=[1, 2])
    with pytest.raises(cspace.CSpaceFileError, match="not finished"):
        cspace.load(store)
    assert scene.run_unit(store, factors[0]) is True
    assert scene.run_unit(store, factors[0]) is False
