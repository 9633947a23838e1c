"""Benchmark: the statistics of a 1 GiB OME-Zarr (1024 × 1024 × 512 uint16, chunks of
32 × 256 × 256 written raw, zarr v2) by `voltf histogram --streamed` (one process, rayon on every
core) and by `voltf.dask.statistics` on a LocalCluster of 1 and of 2 worker processes (one thread
each), all on the same machine; prints one line per run and checks that the counts agree.

    python3 docs/bench/dask_statistics.py [FOLDER]     # FOLDER default /tmp/voltf-bench

Needs the package with its Dask extra (`pip install "./app/python[dask]"`) and the CLI
(`cargo build --release`; VOLTF_BIN overrides target/release/voltf).
"""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
SHAPE = (512, 1024, 1024)
CHUNKS = (32, 256, 256)


def write_image(folder):
    image = folder / "big.zarr"
    if (image / "0" / ".zarray").exists():
        return image
    (image / "0").mkdir(parents=True, exist_ok=True)
    (image / ".zgroup").write_text(json.dumps({"zarr_format": 2}))
    axes = [{"name": a, "type": "space", "unit": "micrometer"} for a in "zyx"]
    datasets = [{"path": "0", "coordinateTransformations": [{"type": "scale", "scale": [2.0, 1.0, 1.0]}]}]
    (image / ".zattrs").write_text(json.dumps({"multiscales": [{"version": "0.4", "axes": axes, "datasets": datasets}]}))
    (image / "0" / ".zarray").write_text(json.dumps({
        "zarr_format": 2, "shape": list(SHAPE), "chunks": list(CHUNKS), "dtype": "<u2",
        "fill_value": 0, "order": "C", "filters": None, "dimension_separator": ".", "compressor": None,
    }))
    rng = np.random.default_rng(1)
    y, x = np.mgrid[0:CHUNKS[1], 0:CHUNKS[2]]
    for i in range(SHAPE[0] // CHUNKS[0]):
        for j in range(SHAPE[1] // CHUNKS[1]):
            for k in range(SHAPE[2] // CHUNKS[2]):
                z = np.arange(CHUNKS[0])[:, None, None] + i * CHUNKS[0]
                r2 = (x + k * CHUNKS[2] - 512.0) ** 2 + (y + j * CHUNKS[1] - 512.0) ** 2 + (2.0 * (z - 256.0)) ** 2
                block = 2000 * np.exp(-r2 / 60000.0) + rng.integers(0, 200, (CHUNKS[0], *CHUNKS[1:]))
                (image / "0" / f"{i}.{j}.{k}").write_bytes(block.astype("<u2").tobytes())
    return image


def main():
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/voltf-bench")
    image = str(write_image(folder))
    binary = os.environ.get("VOLTF_BIN", str(REPO / "target" / "release" / "voltf"))
    voxels = np.prod(SHAPE)
    out = folder / "streamed.json"
    start = time.perf_counter()
    subprocess.run([binary, "histogram", image, "--streamed", "--out", str(out)], check=True)
    seconds = time.perf_counter() - start
    print(f"voltf histogram --streamed: {seconds:.1f} s ({voxels / seconds / 1e6:.0f} M voxels/s)")
    want = json.loads(out.read_text())

    import voltf.dask
    from dask.distributed import Client, LocalCluster

    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          host="127.0.0.1", dashboard_address=None) as cluster, Client(cluster) as client:
            start = time.perf_counter()
            stats = voltf.dask.statistics(image, client=client)
            seconds = time.perf_counter() - start
        same = np.array_equal(stats["counts"], want["counts"]) and np.array_equal(
            stats["gradient"]["counts"], np.array(want["gradient"]["counts"]))
        print(f"voltf.dask.statistics, {workers} worker process(es) × 1 thread: {seconds:.1f} s "
              f"({voxels / seconds / 1e6:.0f} M voxels/s), counts equal to the CLI's: {same}")


if __name__ == "__main__":
    main()
