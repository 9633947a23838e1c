"""Writes the format fixtures voltf's readers are tested on, with independent writers.

Every array is a closed formula of its voxel indices (z, y, x), which the tests recompute:
nothing here is written by voltf. Run from this folder: `python3 make_formats.py`.
Needs numpy, tifffile, vtk and zarr (versions recorded in ../README.md).
"""

import json
import pathlib

import numpy as np
import tifffile

HERE = pathlib.Path(__file__).parent


def grid(shape):
    z, y, x = np.indices(shape)
    return z, y, x


def tiff_fixtures():
    # Multi-page u16 with ImageJ metadata: x/y spacing 0.5 (resolution 2 px/unit), z spacing 2.
    z, y, x = grid((7, 9, 11))
    tifffile.imwrite(
        HERE / "stack-u16-imagej.tif",
        (100 * z + 10 * y + x).astype(np.uint16),
        imagej=True,
        resolution=(2.0, 2.0),
        metadata={"spacing": 2.0, "unit": "mm", "axes": "ZYX"},
    )
    # Multi-page f32, deflate-compressed, no spacing in the file.
    z, y, x = grid((5, 6, 8))
    tifffile.imwrite(
        HERE / "stack-f32-deflate.tif",
        (x - 2.5 * y + 0.25 * z).astype(np.float32),
        compression="zlib",
        photometric="minisblack",
    )
    # Multi-page i16 in 16×16 tiles, negative values.
    z, y, x = grid((3, 24, 40))
    tifffile.imwrite(
        HERE / "stack-i16-tiled.tif",
        (x * y - 300 - 50 * z).astype(np.int16),
        tile=(16, 16),
        photometric="minisblack",
    )
    # A folder of single-page u8 slices named slice_1 … slice_12 (natural order matters), with a
    # spacing sidecar beside the folder.
    folder = HERE / "slices-u8"
    folder.mkdir(exist_ok=True)
    for k in range(12):
        y, x = np.indices((5, 6))
        tifffile.imwrite(folder / f"slice_{k + 1}.tif", (20 * k + 3 * x + y).astype(np.uint8))
    (HERE / "slices-u8.spacing.json").write_text(json.dumps({"spacing": [0.8, 0.8, 3.0]}) + "\n")


def vtk_image(shape_zyx, values, vtk_type, spacing, origin):
    """A vtkImageData with one point array "values" (x fastest)."""
    import vtk
    from vtk.util import numpy_support

    nz, ny, nx = shape_zyx
    image = vtk.vtkImageData()
    image.SetDimensions(nx, ny, nz)
    image.SetSpacing(*spacing)
    image.SetOrigin(*origin)
    array = numpy_support.numpy_to_vtk(values.ravel(order="C"), deep=True, array_type=vtk_type)
    array.SetName("values")
    image.GetPointData().SetScalars(array)
    return image


def vtk_fixtures():
    import vtk

    z, y, x = grid((6, 7, 9))
    u16 = (1000 + 100 * z + 10 * y + x).astype(np.uint16)
    f32 = (0.5 * x - y + 0.125 * z).astype(np.float32)
    i16 = (x * y - 40 * z - 100).astype(np.int16)
    cases = [
        # name, values, type, writer settings
        ("image-u16-appended-raw.vti", u16, vtk.VTK_UNSIGNED_SHORT, "appended-raw", None),
        ("image-u16-appended-zlib.vti", u16, vtk.VTK_UNSIGNED_SHORT, "appended-raw", "zlib"),
        ("image-f32-binary-zlib.vti", f32, vtk.VTK_FLOAT, "binary", "zlib"),
        ("image-f32-binary.vti", f32, vtk.VTK_FLOAT, "binary", None),
        ("image-i16-ascii.vti", i16, vtk.VTK_SHORT, "ascii", None),
        ("image-i16-appended-base64-zlib.vti", i16, vtk.VTK_SHORT, "appended-base64", "zlib"),
    ]
    for name, values, vtk_type, mode, compressor in cases:
        image = vtk_image(values.shape, values, vtk_type, (0.5, 0.75, 2.0), (10.0, -5.0, 3.0))
        if name == "image-u16-appended-raw.vti":
            # A rotated grid: x along world −y, y along world +x (Direction is row-major, its
            # columns the axes).
            image.SetDirectionMatrix(0, 1, 0, -1, 0, 0, 0, 0, 1)
        writer = vtk.vtkXMLImageDataWriter()
        writer.SetFileName(str(HERE / name))
        writer.SetInputData(image)
        writer.SetHeaderTypeToUInt64() if "u16" in name else writer.SetHeaderTypeToUInt32()
        if compressor == "zlib":
            writer.SetCompressorTypeToZLib()
            # Small blocks so that the data spans several compressed blocks.
            writer.SetBlockSize(256)
        else:
            writer.SetCompressorTypeToNone()
        if mode == "ascii":
            writer.SetDataModeToAscii()
        elif mode == "binary":
            writer.SetDataModeToBinary()
        else:
            writer.SetDataModeToAppended()
            writer.SetEncodeAppendedData(mode == "appended-base64")
        assert writer.Write() == 1, name
    for name, values, vtk_type, binary in [
        ("points-u16-binary.vtk", u16, vtk.VTK_UNSIGNED_SHORT, True),
        ("points-f32-ascii.vtk", f32, vtk.VTK_FLOAT, False),
    ]:
        image = vtk_image(values.shape, values, vtk_type, (0.5, 0.75, 2.0), (10.0, -5.0, 3.0))
        writer = vtk.vtkStructuredPointsWriter()
        writer.SetFileName(str(HERE / name))
        writer.SetInputData(image)
        writer.SetFileTypeToBinary() if binary else writer.SetFileTypeToASCII()
        assert writer.Write() == 1, name


def ome_zarr_fixtures():
    """Two OME-Zarr images written with zarr-python: v0.4 on Zarr v2 (Blosc chunks), v0.5 on
    Zarr v3 (zstd chunks, a channel axis). Level k halves x and y of level k − 1 (and z in v0.4)
    by taking every second voxel, so each level is the same formula at scaled indices."""
    import shutil

    import numcodecs
    import zarr

    def levels(shape, halve_z):
        out = []
        for k in range(3):
            fz = 2**k if halve_z else 1
            fy = fx = 2**k
            nz, ny, nx = shape[0] // fz, shape[1] // fy, shape[2] // fx
            z, y, x = np.indices((nz, ny, nx))
            out.append(((z * fz, y * fy, x * fx), (fz, fy, fx)))
        return out

    # v0.4, Zarr v2: axes z, y, x in micrometres; base scale (2, 0.5, 0.5), an extra
    # translation.
    root_path = HERE / "ome-v04.zarr"
    shutil.rmtree(root_path, ignore_errors=True)
    root = zarr.open_group(str(root_path), mode="w", zarr_format=2)
    datasets = []
    for k, ((z, y, x), (fz, fy, fx)) in enumerate(levels((16, 24, 32), True)):
        values = (1000 + 200 * z + 20 * y + x).astype(np.uint16)
        root.create_array(
            str(k),
            data=values,
            chunks=(8, 8, 8),
            compressors=numcodecs.Blosc(cname="lz4", clevel=5, shuffle=numcodecs.Blosc.SHUFFLE),
        )
        datasets.append(
            {
                "path": str(k),
                "coordinateTransformations": [
                    {"type": "scale", "scale": [2.0 * fz, 0.5 * fy, 0.5 * fx]},
                    {"type": "translation", "translation": [0.0, 0.0, 0.0]},
                ],
            }
        )
    root.attrs["multiscales"] = [
        {
            "version": "0.4",
            "name": "formula",
            "axes": [
                {"name": "z", "type": "space", "unit": "micrometer"},
                {"name": "y", "type": "space", "unit": "micrometer"},
                {"name": "x", "type": "space", "unit": "micrometer"},
            ],
            "datasets": datasets,
        }
    ]

    # v0.5, Zarr v3: axes c, z, y, x; channel 0 holds the formula, channel 1 its negation
    # (f32); z is not downsampled; a global scale multiplies the datasets'.
    root_path = HERE / "ome-v05.zarr"
    shutil.rmtree(root_path, ignore_errors=True)
    root = zarr.open_group(str(root_path), mode="w", zarr_format=3)
    datasets = []
    for k, ((z, y, x), (fz, fy, fx)) in enumerate(levels((10, 12, 16), False)):
        channel = (0.25 * x - y + 3.0 * z).astype(np.float32)
        values = np.stack([channel, -channel])
        root.create_array(
            str(k),
            data=values,
            chunks=(1, 5, 8, 8),
            compressors=zarr.codecs.ZstdCodec(level=3),
        )
        datasets.append(
            {
                "path": str(k),
                "coordinateTransformations": [
                    {"type": "scale", "scale": [1.0, 1.0 * fz, 0.5 * fy, 0.5 * fx]}
                ],
            }
        )
    root.attrs["ome"] = {
        "version": "0.5",
        "multiscales": [
            {
                "name": "formula",
                "axes": [
                    {"name": "c", "type": "channel"},
                    {"name": "z", "type": "space", "unit": "millimeter"},
                    {"name": "y", "type": "space", "unit": "millimeter"},
                    {"name": "x", "type": "space", "unit": "millimeter"},
                ],
                "datasets": datasets,
                "coordinateTransformations": [{"type": "scale", "scale": [1.0, 3.0, 2.0, 2.0]}],
            }
        ],
    }


def zarr_codec_fixtures():
    """One-level OME-Zarr images, one per codec the reader takes, each holding the u16 formula
    1000 + 200 z + 20 y + x on 8 × 12 × 16 (z, y, x) voxels of spacing (2, 0.5, 0.5): Zarr v2
    with zlib, gzip and Blosc-zstd compressors, Zarr v3 with gzip and Blosc, and a sharded Zarr
    v3 array (shards of 8³ holding inner chunks of 4³, gzip inside, a crc32c index)."""
    import shutil

    import numcodecs
    import zarr

    z, y, x = np.indices((8, 12, 16))
    values = (1000 + 200 * z + 20 * y + x).astype(np.uint16)
    cases = [
        ("zarr-v2-zlib.zarr", 2, dict(chunks=(4, 8, 8), compressors=numcodecs.Zlib(level=6))),
        ("zarr-v2-gzip.zarr", 2, dict(chunks=(4, 8, 8), compressors=numcodecs.GZip(level=6))),
        (
            "zarr-v2-blosc-zstd.zarr",
            2,
            dict(chunks=(4, 8, 8), compressors=numcodecs.Blosc(cname="zstd", clevel=3)),
        ),
        ("zarr-v3-gzip.zarr", 3, dict(chunks=(4, 8, 8), compressors=zarr.codecs.GzipCodec(level=6))),
        (
            "zarr-v3-blosc.zarr",
            3,
            dict(chunks=(4, 8, 8), compressors=zarr.codecs.BloscCodec(cname="lz4", clevel=5)),
        ),
        (
            "zarr-v3-sharded.zarr",
            3,
            dict(shards=(8, 8, 8), chunks=(4, 4, 4), compressors=zarr.codecs.GzipCodec(level=6)),
        ),
    ]
    for name, zarr_format, options in cases:
        root_path = HERE / name
        shutil.rmtree(root_path, ignore_errors=True)
        root = zarr.open_group(str(root_path), mode="w", zarr_format=zarr_format)
        root.create_array("0", data=values, **options)
        multiscale = {
            "name": "formula",
            "axes": [
                {"name": "z", "type": "space", "unit": "micrometer"},
                {"name": "y", "type": "space", "unit": "micrometer"},
                {"name": "x", "type": "space", "unit": "micrometer"},
            ],
            "datasets": [
                {
                    "path": "0",
                    "coordinateTransformations": [{"type": "scale", "scale": [2.0, 0.5, 0.5]}],
                }
            ],
        }
        if zarr_format == 2:
            root.attrs["multiscales"] = [{"version": "0.4", **multiscale}]
        else:
            root.attrs["ome"] = {"version": "0.5", "multiscales": [multiscale]}


if __name__ == "__main__":
    # `python3 make_formats.py [tiff] [vtk] [ome] [codecs]`: the named groups, default all.
    import sys

    groups = {
        "tiff": tiff_fixtures,
        "vtk": vtk_fixtures,
        "ome": ome_zarr_fixtures,
        "codecs": zarr_codec_fixtures,
    }
    for group in sys.argv[1:] or list(groups):
        groups[group]()
