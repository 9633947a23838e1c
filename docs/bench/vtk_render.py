"""Time VTK's CPU ray caster on the view `voltf render --time` draws, for docs/PERFORMANCE.md.

    python3 docs/bench/vtk_render.py VOLUME.nrrd PRESET.json [--step 0.5] [--size 512] [--frames 5]

VOLUME is a NRRD file with raw or gzip encoding (`voltf convert` writes one from any format);
PRESET a voltf preset whose `tf1d` is drawn post-classified: its colour and opacity nodes
become VTK's colour and scalar-opacity functions, scalar opacity unit distance one voxel (the
preset's opacities are per voxel step). vtkFixedPointVolumeRayCastMapper, linear
interpolation, shading off, sample distance STEP voxels, image sample distance 1, automatic
adjustment off, every core. The volume is turned as voltf turns it (a patient volume: RAS,
superior up, anterior to the eye) and the camera is voltf's default (azimuth 30, elevation 20,
or the anterior view for a patient volume; a 30° perspective fitting the bounding sphere);
each timed `Render()` turns it by 0.01° so every frame is cast anew. Prints the median over FRAMES after one warm-up frame; `--out F.png` writes the
last frame.
"""

import argparse
import gzip
import json
import math
import statistics
import time

import numpy as np
import vtk
from vtk.util import numpy_support

TYPES = {"uint8": np.uint8, "uchar": np.uint8, "unsigned char": np.uint8,
         "uint16": np.uint16, "ushort": np.uint16, "unsigned short": np.uint16,
         "int16": np.int16, "short": np.int16, "float": np.float32}


def read_nrrd(path):
    """The voxels (z, y, x) and spacing (x, y, z) of a NRRD file with raw or gzip encoding."""
    with open(path, "rb") as f:
        data = f.read()
    head, _, body = data.partition(b"\n\n")
    fields = {}
    for line in head.decode().splitlines()[1:]:
        if line.startswith("#") or ":" not in line:
            continue
        key, value = line.split(":", 1)
        fields[key.strip()] = value.strip()
    sizes = [int(s) for s in fields["sizes"].split()]
    dtype = np.dtype(TYPES[fields["type"]]).newbyteorder(
        "<" if fields.get("endian", "little") == "little" else ">")
    if fields.get("encoding", "raw") == "gzip":
        body = gzip.decompress(body)
    voxels = np.frombuffer(body, dtype=dtype, count=math.prod(sizes)).reshape(sizes[::-1])
    spacing = [1.0, 1.0, 1.0]
    if "spacings" in fields:
        spacing = [abs(float(s)) for s in fields["spacings"].split()]
    elif "space directions" in fields:
        vectors = fields["space directions"].replace("(", " ").replace(")", " ").split()
        rows = [[float(c) for c in v.split(",")] for v in vectors]
        spacing = [math.sqrt(sum(c * c for c in row)) for row in rows]
    return voxels.astype(voxels.dtype.newbyteorder("=")), spacing, scene_from_world(fields)


# RAS from each NRRD patient space (x, y, z signs), and the scene from RAS as voltf turns it
# (`app/render/src/scene/placement.rs`): R, A, S go to scene -x, +z, +y.
RAS_SIGNS = {"left-posterior-superior": (-1, -1, 1), "LPS": (-1, -1, 1),
             "right-anterior-superior": (1, 1, 1), "RAS": (1, 1, 1),
             "left-anterior-superior": (-1, 1, 1), "LAS": (-1, 1, 1)}
SCENE_FROM_RAS = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])


def scene_from_world(fields):
    """voltf's turn of the volume's axes into the scene: a patient volume is placed in RAS by
    its direction cosines (made orthogonal from x), superior up and anterior towards the
    default eye; any other volume is not turned."""
    signs = RAS_SIGNS.get(fields.get("space", ""))
    if signs is None or "space directions" not in fields:
        return np.identity(3)
    vectors = fields["space directions"].replace("(", " ").replace(")", " ").split()
    axes = [np.array([float(c) for c in v.split(",")]) * signs for v in vectors]
    ortho = []
    for axis in axes:
        for done in ortho:
            axis = axis - np.dot(axis, done) * done
        ortho.append(axis / np.linalg.norm(axis))
    return SCENE_FROM_RAS @ np.column_stack(ortho)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("volume")
    parser.add_argument("preset")
    parser.add_argument("--step", type=float, default=0.5)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--out", help="write the last frame to this PNG")
    args = parser.parse_args()

    voxels, spacing, turn = read_nrrd(args.volume)
    image = vtk.vtkImageData()
    image.SetDimensions(voxels.shape[2], voxels.shape[1], voxels.shape[0])
    image.SetSpacing(*spacing)
    image.GetPointData().SetScalars(
        numpy_support.numpy_to_vtk(voxels.ravel(), deep=True))

    tf = json.load(open(args.preset))["tf1d"]
    colours = vtk.vtkColorTransferFunction()
    for node in tf["colors"]:
        colours.AddRGBPoint(node["x"], *node["rgb"])
    opacity = vtk.vtkPiecewiseFunction()
    for node in tf["opacity"]:
        opacity.AddPoint(node["x"], node["a"])

    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colours)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(min(spacing))
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()

    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(image)
    mapper.SetSampleDistance(args.step * min(spacing))
    mapper.SetImageSampleDistance(1.0)
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetNumberOfThreads(vtk.vtkMultiThreader.GetGlobalDefaultNumberOfThreads())

    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    # The same turn voltf gives the volume (about the origin: the camera fits the turned box).
    matrix = vtk.vtkMatrix4x4()
    for r in range(3):
        for c in range(3):
            matrix.SetElement(r, c, turn[r, c])
    volume.SetUserMatrix(matrix)

    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(args.size, args.size)
    window.AddRenderer(renderer)

    bounds = volume.GetBounds()
    centre = [(bounds[2 * a] + bounds[2 * a + 1]) / 2 for a in range(3)]
    radius = 0.5 * math.dist(bounds[0::2], bounds[1::2])
    camera = renderer.GetActiveCamera()
    camera.SetViewAngle(30.0)
    camera.SetFocalPoint(*centre)
    distance = radius / math.sin(math.radians(15.0))
    camera.SetPosition(centre[0], centre[1], centre[2] + distance)
    camera.SetViewUp(0, 1, 0)
    # voltf's default orbit (azimuth 30°, elevation 20°), or for a patient volume the
    # anterior view (`voltf render`'s default `--view A`).
    patient = not np.array_equal(turn, np.identity(3))
    camera.Azimuth(0.0 if patient else 30.0)
    camera.Elevation(0.0 if patient else 20.0)
    camera.OrthogonalizeViewUp()
    renderer.ResetCameraClippingRange()

    window.Render()
    times = []
    for _ in range(args.frames):
        camera.Azimuth(0.01)
        start = time.perf_counter()
        window.Render()
        times.append(time.perf_counter() - start)
    if args.out:
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(window)
        writer = vtk.vtkPNGWriter()
        writer.SetFileName(args.out)
        writer.SetInputConnection(grab.GetOutputPort())
        writer.Write()
    print(f"vtk {vtk.vtkVersion.GetVTKVersion()}: {args.size}x{args.size} fixed-point ray cast "
          f"median {1000 * statistics.median(times):.2f} ms over {args.frames} frames "
          f"({mapper.GetNumberOfThreads()} threads)")


if __name__ == "__main__":
    main()
