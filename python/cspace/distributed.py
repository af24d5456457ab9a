"""A C-space computed on a Dask cluster, into a Zarr store.

>>> from dask.distributed import Client, LocalCluster
>>> import cspace.distributed
>>> client = Client(LocalCluster(n_workers=2, threads_per_worker=1))   # or Client("tcp://scheduler:8786")
>>> meta = cspace.distributed.compute("dt/task.toml", "dt.zarr", client)
>>> c = cspace.load("dt.zarr")                 # the whole C-space in memory, checked
>>> occupancy = cspace.distributed.open("dt.zarr")   # a Dask array, each block checked as it is read

The store's units (slabs of pair factors, then chunks of the occupancy) are submitted as
Dask tasks; each is a pure function of the task's inputs and the unit's name, writes whole
chunks and then a marker, so Dask may retry it, rerun it on another worker after a worker is
lost, or run it twice: the bytes are the same. Units already done (by an earlier run, by
`cspace compute --shard`) are skipped. Every worker must see the task's files and the
store at the same paths (a shared file system). Progress shows in Dask's dashboard and, with
``progress=True``, as a line on stderr.

``zarr.open`` and ``dask.array.from_zarr`` read a store's chunks as they are, unchecked;
``cspace.load`` and ``cspace.distributed.open`` check every chunk they read against the
count and content hash its unit recorded, and refuse an altered one.
"""
import builtins
import json
import os
import sys

from ._cspace import Scene, read_store_box

__all__ = ["compute", "open"]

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


def _checked_block(store, array, block_info=None):
    location = block_info[None]["array-location"]
    return read_store_box(store, array, [a for a, _ in location], [b for _, b in location])


def open(store, array="occupancy"):
    """The finished store ``store``'s ``array`` ("occupancy", or a factor's pair name such as
    "g1--o5") as a Dask array chunked as the store is, each block read through cspace's
    checked reader: a chunk altered after its unit wrote it (bytes changed, re-encoded with
    the same count of occupied cells, gone) raises ``CSpaceFileError`` when its block is
    computed, where ``dask.array.from_zarr`` would return it as it is."""
    import dask.array as da
    import numpy as np

    store = os.path.abspath(os.fspath(store))
    name = "occupancy" if array == "occupancy" else os.path.join("factor", array)
    if array != "occupancy" and ("/" in array or array.startswith(".")):
        raise ValueError(f"{array!r}: give \"occupancy\" or a factor's pair name such as \"g1--o5\"")
    # The layout comes from the array's own metadata; each block's read checks it against the
    # store's C-space metadata and the units' records.
    metadata = os.path.join(store, name, "zarr.json")
    try:
        with builtins.open(metadata) as f:
            doc = json.load(f)
        shape = [int(n) for n in doc["shape"]]
        chunk = [int(n) for n in doc["chunk_grid"]["configuration"]["chunk_shape"]]
    except FileNotFoundError:
        read_store_box(store, array, [], [])
        raise
    except (ValueError, KeyError, TypeError) as e:
        raise ValueError(f"{metadata}: not Zarr array metadata ({e})") from None
    if len(shape) != len(chunk) or any(c < 1 for c in chunk):
        raise ValueError(f"{metadata}: chunk shape {chunk} does not fit shape {shape}")
    chunks = tuple(tuple(min(c, n - i) for i in range(0, n, c)) for n, c in zip(shape, chunk))
    return da.map_blocks(_checked_block, store, array, chunks=chunks, dtype=np.uint8,
                         meta=np.empty((0,) * len(shape), np.uint8))
