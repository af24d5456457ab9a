"""A C-space computed on a Dask cluster, into a Zarr store.

>>> from dask.distributed import Client, LocalCluster
>>> import cspace.distributed
>>> client = Client(LocalCluster(n_workers=2, threads_per_worker=1))   # or Client("tcp://scheduler:8786")
>>> meta = cspace.distributed.compute("dt/task.toml", "dt.zarr", client)
>>> c = cspace.load("dt.zarr")                 # or zarr.open("dt.zarr")["occupancy"], dask.array.from_zarr

The store's units (slabs of pair factors, then chunks of the occupancy) are submitted as
Dask tasks; each is a pure function of the task's inputs and the unit's name, writes whole
chunks and then a marker, so Dask may retry it, rerun it on another worker after a worker is
lost, or run it twice: the bytes are the same. Units already done (by an earlier run, by
`cspace compute --shard`) are skipped. Every worker must see the task's files and the
store at the same paths (a shared file system). Progress shows in Dask's dashboard and, with
``progress=True``, as a line on stderr.
"""
import os
import sys

from ._cspace import Scene

__all__ = ["compute"]

# Per worker process: the scenes loaded (sampling point clouds and building trees is the
# expensive part of a unit's start), by task and package paths.
_scenes = {}


def _scene(task, package_paths):
    key = (os.path.abspath(task), tuple(package_paths or ()))
    if key not in _scenes:
        _scenes[key] = Scene.load(task, package_paths=package_paths)
    return _scenes[key]


def _run_unit(task, store, unit, method, solid, certify_motion, occupancy_only, package_paths):
    """One unit on a worker: True when it ran, False when it was done already."""
    scene = _scene(task, package_paths)
    return scene.run_unit(store, unit, method=method, solid=solid, certify_motion=certify_motion,
                          occupancy_only=occupancy_only)


def _wait(client, futures, label, progress):
    from dask.distributed import as_completed

    done = 0
    for future in as_completed(futures):
        future.result()
        done += 1
        if progress:
            print(f"\r{label}: {done}/{len(futures)} units", end="", file=sys.stderr, flush=True)
    if progress and futures:
        print(file=sys.stderr)


def compute(task, store, client, *, method="point-cloud", solid=False, certify_motion=False,
            occupancy_only=False, chunks=None, package_paths=None, retries=3, progress=True):
    """Computes the C-space of ``task`` into the Zarr store ``store`` on ``client``'s cluster
    and returns its metadata (a dict). ``method``, ``solid``, ``certify_motion`` and
    ``occupancy_only`` as for ``Scene.compute``; ``chunks`` the occupancy's chunk shape;
    ``retries`` how often Dask retries a unit that raised. Resumes a store left unfinished by
    any earlier run."""
    task = os.path.abspath(os.fspath(task))
    store = os.path.abspath(os.fspath(store))
    scene = _scene(task, package_paths)
    factors, occupancy = scene.store_units(
        store, method=method, solid=solid, certify_motion=certify_motion, chunks=chunks,
        occupancy_only=occupancy_only)
    args = (method, solid, certify_motion, occupancy_only, package_paths)
    for label, units in (("factors", factors), ("occupancy", occupancy)):
        futures = [
            client.submit(_run_unit, task, store, unit, *args, key=f"cspace-{unit}-{abs(hash(store)):x}",
                          retries=retries, pure=False)
            for unit in units
        ]
        _wait(client, futures, label, progress)
    return scene.finish_store(store, method=method, solid=solid, certify_motion=certify_motion,
                              occupancy_only=occupancy_only)
