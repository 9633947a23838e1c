#!/usr/bin/env python3
"""numpy's end-to-end time for what `voltf histogram --time` computes, the anchor of the
"≥ 20× numpy" goal in docs/PERFORMANCE.md ("Histograms end to end").

Usage: python3 docs/bench/histogram_numpy.py VOLUME.nrrd   (raw encoding; e.g. written by
`voltf convert 'sample:phantom?size=512' --out p512.nrrd`)

It times, as a numpy user would write them: reading the voxels (np.fromfile after the header),
the 1D histogram (256 bins over the finite range, np.histogram), the gradient magnitude
(np.gradient in world units) and the 2D value × |∇f| histogram (256 × 256, np.histogram2d).
voltf's command does all of that and also the boundary statistics (f″ along the gradient per
bin), which this leaves out: numpy's time is a lower bound for the same work. Prints one line.
"""

import sys
import time

import numpy as np

TYPES = {"uint8": np.uint8, "uint16": np.uint16, "int16": np.int16, "float": np.float32}


def read_nrrd(path):
    with open(path, "rb") as f:
        header = {}
        while True:
            line = f.readline()
            if not line.strip():
                break
            text = line.decode("ascii").strip()
            if ":" in text and not text.startswith("#"):
                key, value = text.split(":", 1)
                header[key.strip()] = value.strip()
        if header.get("encoding") != "raw":
            sys.exit(f"{path}: only raw NRRD (encoding: {header.get('encoding')})")
        sizes = [int(s) for s in header["sizes"].split()]
        spacing = [float(s) for s in header.get("spacings", "1 1 1").split()]
        data = np.fromfile(f, dtype=TYPES[header["type"]], count=int(np.prod(sizes)))
    return data.reshape(sizes[::-1]), spacing


def main():
    path = sys.argv[1]
    t0 = time.perf_counter()
    volume, spacing = read_nrrd(path)
    t_load = time.perf_counter()
    values = volume.astype(np.float64)
    lo, hi = float(values.min()), float(values.max())
    h1, _ = np.histogram(values, bins=256, range=(lo, hi))
    t_1d = time.perf_counter()
    # Axes z, y, x in the array; spacing is x, y, z.
    gz, gy, gx = np.gradient(values, spacing[2], spacing[1], spacing[0])
    magnitude = np.sqrt(gx * gx + gy * gy + gz * gz)
    h2, _, _ = np.histogram2d(
        values.ravel(),
        magnitude.ravel(),
        bins=256,
        range=[[lo, hi], [0.0, float(magnitude.max())]],
    )
    t_2d = time.perf_counter()
    n = volume.size
    total = t_2d - t0
    print(
        f"numpy: {'x'.join(str(s) for s in volume.shape[::-1])} voxels in {total:.3f} s "
        f"({n / total / 1e6:.1f} M voxels/s): load {t_load - t0:.3f} s, "
        f"1D {t_1d - t_load:.3f} s, 2D {t_2d - t_1d:.3f} s "
        f"(counts {int(h1.sum())}, {int(h2.sum())})"
    )


if __name__ == "__main__":
    main()
