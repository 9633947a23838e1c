# The large-volume benchmark's image (docs/PERFORMANCE.md, "Large volumes"): a 4096 x 1024 x 512
# u16 OME-Zarr v0.5 (4 GiB) with levels 0..3 (each the 2x2x2 box average of the one before),
# chunks 64^3, uncompressed, written by zarr-python (an independent writer). A smooth blob over
# a ripple, plus a one-voxel sheet every 128 slices (z = 64, 192, ...) that only the full
# resolution shows at its value. Generated for the benchmark, never committed.
#
#   pip install zarr numpy
#   python3 docs/bench/make_big_zarr.py /tmp/bench/big.zarr       # about 4 GiB, a few minutes
#   (cd /tmp/bench && python3 -m http.server 8765 --bind 127.0.0.1)
import sys

import numpy as np
import zarr

nx, ny, nz = 4096, 1024, 512
root = sys.argv[1]
g = zarr.open_group(root, mode="w", zarr_format=3)
shapes = [(nz >> l, ny >> l, nx >> l) for l in range(4)]
arrays = [
    g.create_array(str(l), shape=s, chunks=(64, 64, 64), dtype="uint16", compressors=None, fill_value=0)
    for l, s in enumerate(shapes)
]
g.attrs["ome"] = {
    "version": "0.5",
    "multiscales": [
        {
            "axes": [{"name": a, "type": "space"} for a in "zyx"],
            "datasets": [
                {"path": str(l), "coordinateTransformations": [{"type": "scale", "scale": [2.0**l] * 3}]}
                for l in range(4)
            ],
        }
    ],
}
y, x = np.mgrid[0:ny, 0:nx].astype(np.float32)
for z0 in range(0, nz, 64):
    slab = np.empty((64, ny, nx), np.uint16)
    for dz in range(64):
        z = z0 + dz
        r2 = ((x - 2048) / 1500) ** 2 + ((y - 512) / 400) ** 2 + ((z - 256) / 200) ** 2
        v = 1000 + 2000 * np.exp(-r2 * 3) + 50 * np.sin(x / 37.0) * np.cos(y / 23.0)
        if z % 128 == 64:
            v = v + 1500
        slab[dz] = v.astype(np.uint16)
    arrays[0][z0 : z0 + 64] = slab
    lv = slab.astype(np.float32)
    for l in range(1, 4):
        lv = lv.reshape(lv.shape[0] // 2, 2, lv.shape[1] // 2, 2, lv.shape[2] // 2, 2).mean(axis=(1, 3, 5))
        zz = z0 >> l
        arrays[l][zz : zz + lv.shape[0]] = np.round(lv).astype(np.uint16)
    print(z0, flush=True)
