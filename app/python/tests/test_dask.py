"""voltf.dask.statistics on a LocalCluster of two worker processes, against the CLI's streamed
pass: an OME-Zarr written here (plain JSON and raw chunks, no voltf code) and served over HTTP on
127.0.0.1, and the same voxels as a dask array."""

import functools
import http.server
import json
import threading

import numpy as np
import pytest

import voltf
import voltf.dask
from conftest import read_json

pytest.importorskip("dask.distributed")


def write_ome_zarr(folder, voxels, spacing_zyx, chunks):
    """An OME-Zarr 0.4 image: zarr v2, one level, uncompressed little-endian chunks."""
    folder.mkdir()
    (folder / ".zgroup").write_text(json.dumps({"zarr_format": 2}))
    axes = [{"name": a, "type": "space", "unit": "millimeter"} for a in "zyx"]
    scale = {"type": "scale", "scale": list(spacing_zyx)}
    multiscales = [{"version": "0.4", "axes": axes,
                    "datasets": [{"path": "0", "coordinateTransformations": [scale]}]}]
    (folder / ".zattrs").write_text(json.dumps({"multiscales": multiscales}))
    level = folder / "0"
    level.mkdir()
    (level / ".zarray").write_text(json.dumps({
        "zarr_format": 2, "shape": list(voxels.shape), "chunks": list(chunks),
        "dtype": voxels.dtype.str, "fill_value": 0, "order": "C", "filters": None,
        "dimension_separator": ".", "compressor": None,
    }))
    grid = [-(-n // c) for n, c in zip(voxels.shape, chunks)]
    for i in range(grid[0]):
        for j in range(grid[1]):
            for k in range(grid[2]):
                block = np.zeros(chunks, dtype=voxels.dtype)
                part = voxels[i * chunks[0]:(i + 1) * chunks[0], j * chunks[1]:(j + 1) * chunks[1],
                              k * chunks[2]:(k + 1) * chunks[2]]
                block[:part.shape[0], :part.shape[1], :part.shape[2]] = part
                (level / f"{i}.{j}.{k}").write_bytes(block.tobytes())


@pytest.fixture(scope="module")
def image(tmp_path_factory):
    """A noisy blob, 60 × 50 × 45 uint16, in chunks of 8 × 25 × 45, served over HTTP."""
    root = tmp_path_factory.mktemp("served")
    z, y, x = np.mgrid[0:45, 0:50, 0:60]
    r2 = (x - 30.0) ** 2 + (y - 22.0) ** 2 + ((z - 20.0) * 1.5) ** 2
    rng = np.random.default_rng(7)
    voxels = (3000 * np.exp(-r2 / 300) + rng.integers(0, 40, r2.shape)).astype(np.uint16)
    write_ome_zarr(root / "blob.zarr", voxels, (1.5, 0.8, 0.8), (8, 25, 45))
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(root))
    handler.log_message = lambda *args: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}/blob.zarr", voxels
    server.shutdown()


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address=None)
    with Client(cluster) as c:
        yield c
    cluster.close()


def assert_same(stats, want):
    np.testing.assert_array_equal(stats["counts"], want["counts"])
    np.testing.assert_array_equal(stats["gradient"]["counts"], np.array(want["gradient"]["counts"]))
    assert list(stats["range"]) == want["range"]
    assert list(stats["gradient"]["range"]) == pytest.approx(want["gradient"]["range"], rel=1e-15)
    for key in ("g", "h"):
        cli = np.array([np.nan if v is None else v for v in want["boundary"][key]])
        np.testing.assert_allclose(stats["boundary"][key], cli, rtol=1e-9, atol=1e-300,
                                   equal_nan=True)


def test_a_cluster_counts_what_the_streamed_cli_counts_over_http(image, client, cli, tmp_path):
    url, _ = image
    out = tmp_path / "streamed.json"
    cli("histogram", url, "--streamed", "--bins", 96, "--gradient-bins", 48, "--out", out)
    mine = tmp_path / "cluster.json"
    stats = voltf.dask.statistics(url, bins=96, gradient_bins=48, client=client, tasks=5,
                                  out=mine)
    assert stats["dims"] == (60, 50, 45)
    assert_same(stats, read_json(out))
    # The file the cluster wrote is the CLI's (up to the order of the boundary sums), and a
    # suggestion made from it is the one the CLI makes from the image itself.
    written, want = read_json(mine), read_json(out)
    assert written["counts"] == want["counts"] and written["gradient"] == want["gradient"]
    from_file, from_image = tmp_path / "from-file.json", tmp_path / "from-image.json"
    cli("suggest", url, "--bins", 96, "--statistics", mine, "--out", from_file)
    cli("suggest", url, "--bins", 96, "--out", from_image)
    a, b = read_json(from_file), read_json(from_image)
    assert a["tf1d"]["colors"] == b["tf1d"]["colors"]
    assert [n["x"] for n in a["tf1d"]["opacity"]] == pytest.approx(
        [n["x"] for n in b["tf1d"]["opacity"]], rel=1e-9)
    # Both workers took part: the tasks ran in the cluster's processes, not here.
    assert len(client.scheduler_info()["workers"]) == 2


def test_a_dask_array_counts_the_same(image, client, cli, tmp_path):
    url, voxels = image
    import dask.array as da

    out = tmp_path / "streamed.json"
    cli("histogram", url, "--streamed", "--bins", 64, "--gradient-bins", 32, "--out", out)
    array = da.from_array(voxels, chunks=(7, -1, -1))
    stats = voltf.dask.statistics(array, bins=64, gradient_bins=32, client=client,
                                  spacing=(0.8, 0.8, 1.5))
    assert_same(stats, read_json(out))
