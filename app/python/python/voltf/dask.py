"""Statistics of images no single machine reads in time, on a Dask cluster.

    from dask.distributed import Client
    import voltf.dask
    stats = voltf.dask.statistics("https://host/image.zarr", client=Client("scheduler:8786"))

`statistics` splits the image into runs of z slices (whole planes, a multiple of the chunk
depth), and makes one task per run and pass: the first finds the value range, the largest
gradient and the brick ranges; the second counts the 1D and 2D histograms and the boundary sums
in the bins the whole first pass fixes. A task reads its run and one neighbour slice on each
side (the halo central differences need, as `map_overlap` with depth 1 would give), so its
gradients are the whole volume's. The parts add up into what `voltf histogram --streamed`
writes: equal counts, boundary means up to the order of their sums.

An OME-Zarr path or URL is read by voltf itself on each worker (every codec and store voltf
reads); a dask array [z, y, x] is sliced by dask. Any `dask.distributed.Client` works (a
LocalCluster, dask_jobqueue, Kubernetes); without one, dask's default scheduler runs the tasks.
"""

import math

import numpy as np

import dask

from . import _voltf

__all__ = ["statistics"]


def _runs(nz, depth, tasks):
    """Runs of whole slices covering 0..nz: at least `depth` long (a chunk), about `tasks`."""
    length = max(depth, math.ceil(nz / max(tasks, 1) / depth) * depth)
    return [(z, min(z + length, nz)) for z in range(0, nz, length)]


def _merge_ranges(parts):
    out = dict(parts[0])
    out["brick_ranges"] = parts[0]["brick_ranges"].copy()
    for p in parts[1:]:
        out["range"] = [min(out["range"][0], p["range"][0]), max(out["range"][1], p["range"][1])]
        out["nonfinite"] += p["nonfinite"]
        out["max_squared"] = max(out["max_squared"], p["max_squared"])
        b = out["brick_ranges"]
        b[:, 0] = np.minimum(b[:, 0], p["brick_ranges"][:, 0])
        b[:, 1] = np.maximum(b[:, 1], p["brick_ranges"][:, 1])
    return out


def _merge_counts(parts):
    out = {key: value.copy() for key, value in parts[0].items()}
    for p in parts[1:]:
        for key, value in p.items():
            out[key] += value
    return out


def _compute(tasks, client, what):
    """Runs the delayed `tasks` on `client` (with dask's progress bar) or dask's scheduler."""
    if client is None:
        from dask.diagnostics import ProgressBar

        with ProgressBar(out=None):
            return list(dask.compute(*tasks))
    from dask.distributed import progress

    futures = client.compute(tasks)
    progress(futures, notebook=False)
    return client.gather(futures)


def statistics(
    source, *, bins=256, gradient_bins=256, client=None, tasks=None, spacing=None, out=None
):
    """The 1D and 2D histograms, boundary statistics and brick ranges of `source` computed on
    a Dask cluster: the dict `voltf.histogram` returns, plus `nonfinite`, `brick_ranges` and
    `dims` — the numbers `voltf histogram --streamed` writes for the same image.

    source: an OME-Zarr path or URL (`?level=N` picks a level), or a dask array [z, y, x] of
        uint8, uint16, int16 or float32 (`spacing` (x, y, z) gives its voxel spacing, default 1).
    client: a dask.distributed.Client, or None for dask's default scheduler.
    tasks: how many runs of slices to split the image into (default: 4 per worker thread,
        at least one chunk deep each).
    out: also write the statistics as `voltf histogram` does, the file `voltf suggest
        --statistics FILE` reads instead of counting the image again.
    """
    if isinstance(source, str):
        info = _voltf.zarr_info(source)
        nx, ny, nz = info["dims"]
        depth = info["slab_depth"]
        voxel_type = info["voxel_type"]

        def first(z0, z1):
            return dask.delayed(_voltf.zarr_range_part, pure=True)(source, z0, z1)

        def second(z0, z1, whole):
            return dask.delayed(_voltf.zarr_count_part, pure=True)(
                source, z0, z1, whole, bins, gradient_bins
            )

    else:
        array = source
        if array.ndim != 3:
            raise _voltf.VoltfError(f"a volume is a 3D array [z, y, x], not {array.ndim}D")
        nz, ny, nx = array.shape
        voxel_type = {"uint8": "u8", "uint16": "u16", "int16": "i16"}.get(str(array.dtype), "f32")
        depth = int(array.chunks[0][0]) if hasattr(array, "chunks") else 16
        step = tuple(float(s) for s in (spacing or (1.0, 1.0, 1.0)))

        def halo(z0, z1):
            return array[max(z0 - 1, 0) : min(z1 + 1, nz)]

        def first(z0, z1):
            return dask.delayed(_voltf.block_range_part, pure=True)(halo(z0, z1), z0, z1, nz, step)

        def second(z0, z1, whole):
            return dask.delayed(_voltf.block_count_part, pure=True)(
                halo(z0, z1), z0, z1, nz, step, whole, bins, gradient_bins
            )

    if tasks is None:
        threads = sum(client.nthreads().values()) if client is not None else 4
        tasks = 4 * max(threads, 1)
    runs = _runs(nz, max(int(depth), 1), tasks)
    whole = _merge_ranges(_compute([first(z0, z1) for z0, z1 in runs], client, "range"))
    whole_small = {k: v for k, v in whole.items() if k != "brick_ranges"}
    counts = _merge_counts(
        _compute([second(z0, z1, whole_small) for z0, z1 in runs], client, "counts")
    )
    result = _voltf.finish_parts(
        (nx, ny, nz), whole, counts, bins, gradient_bins, voxel_type=voxel_type,
        out=None if out is None else str(out),
    )
    result["dims"] = (nx, ny, nz)
    return result
