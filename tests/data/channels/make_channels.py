"""Writes the two-channel test images beside this script, with other programs' writers.

- two-channel.nii.gz: nibabel, a 20 × 16 × 12 float32 image of two channels along the 4th
  axis (NIfTI's convention for a stack of volumes): channel 0 a ball of radius 5 (value 100
  inside, 0 outside), channel 1 the x index times 10 (0 … 190).
- two-channel.nrrd: pynrrd, the same two channels as uint16 with NRRD's leading component
  axis (kinds: vector domain domain domain), so a voxel's channels lie side by side.
- two-channel.tif: tifffile, the same two channels as uint16, an ImageJ hyperstack (axes
  ZCYX: pages channel fastest, then z) with spacing 0.5 × 0.5 × 1.
- two-sample.tif: tifffile, the same two channels as uint16 samples of each pixel
  (SamplesPerPixel 2, contiguous, minisblack with an extra sample), one page per z slice.
- two-channel.zarr: zarr-python, the same two channels as uint16, an OME-Zarr v0.4 image
  (Zarr v2, gzip chunks) with axes c, z, y, x and scale 1, 1, 0.5, 0.5 in micrometres.

Run with numpy, nibabel, pynrrd, tifffile and zarr installed: python3 make_channels.py
"""

from pathlib import Path

import nibabel
import nrrd
import numpy as np
import tifffile

HERE = Path(__file__).resolve().parent
X, Y, Z = 20, 16, 12


def channels():
    x, y, z = np.meshgrid(np.arange(X), np.arange(Y), np.arange(Z), indexing="ij")
    ball = np.where((x - 9.5) ** 2 + (y - 7.5) ** 2 + (z - 5.5) ** 2 < 25, 100.0, 0.0)
    ramp = x * 10.0
    return ball, ramp


def main():
    ball, ramp = channels()
    # nibabel arrays are indexed (x, y, z, t): the 4th axis holds the channels.
    data = np.stack([ball, ramp], axis=-1).astype(np.float32)
    image = nibabel.Nifti1Image(data, np.diag([0.5, 0.5, 1.0, 1.0]))
    nibabel.save(image, HERE / "two-channel.nii.gz")
    # pynrrd writes (c, x, y, z) in Fortran order: c fastest, then x.
    data = np.stack([ball, ramp], axis=0).astype(np.uint16)
    header = {
        "kinds": ["vector", "domain", "domain", "domain"],
        "space dimension": 3,
        "space directions": [[np.nan] * 3, [0.5, 0, 0], [0, 0.5, 0], [0, 0, 1.0]],
        "encoding": "gzip",
    }
    nrrd.write(str(HERE / "two-channel.nrrd"), data, header, index_order="F")
    # ImageJ's axis order is ZCYX; numpy's (x, y, z) becomes (z, c, y, x).
    stack = np.stack([ball, ramp], axis=0).astype(np.uint16).transpose(3, 0, 2, 1)
    tifffile.imwrite(
        HERE / "two-channel.tif",
        np.ascontiguousarray(stack),
        imagej=True,
        resolution=(2.0, 2.0),
        metadata={"axes": "ZCYX", "spacing": 1.0, "unit": "um"},
    )
    # (z, y, x, c): each pixel's two samples side by side.
    samples = np.stack([ball, ramp], axis=-1).astype(np.uint16).transpose(2, 1, 0, 3)
    tifffile.imwrite(
        HERE / "two-sample.tif",
        np.ascontiguousarray(samples),
        photometric="minisblack",
        planarconfig="contig",
        extrasamples=["unspecified"],
    )
    write_ome_zarr(ball, ramp)


def write_ome_zarr(ball, ramp):
    import numcodecs
    import zarr

    # OME-Zarr's arrays are (c, z, y, x), x fastest.
    data = np.stack([ball, ramp], axis=0).astype(np.uint16).transpose(0, 3, 2, 1)
    root = zarr.open_group(str(HERE / "two-channel.zarr"), mode="w", zarr_format=2)
    root.create_array(
        "0",
        data=np.ascontiguousarray(data),
        chunks=(1, 6, 8, 10),
        compressors=numcodecs.GZip(level=6),
    )
    root.attrs["multiscales"] = [
        {
            "version": "0.4",
            "name": "two-channel",
            "axes": [
                {"name": "c", "type": "channel"},
                {"name": "z", "type": "space", "unit": "micrometer"},
                {"name": "y", "type": "space", "unit": "micrometer"},
                {"name": "x", "type": "space", "unit": "micrometer"},
            ],
            "datasets": [
                {
                    "path": "0",
                    "coordinateTransformations": [
                        {"type": "scale", "scale": [1.0, 1.0, 0.5, 0.5]}
                    ],
                }
            ],
        }
    ]


if __name__ == "__main__":
    main()
