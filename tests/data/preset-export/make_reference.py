"""Reads every file in exported/ the way the tool it is meant for reads it, and writes what that
tool shows: reference.json (the cases) and reference.f32 (their RGBA samples, little-endian
float32, case after case). core/tests/all/preset_export.rs compares them with voltf's own
evaluation of the sources.

    pip install vtk==9.7.2
    python3 make_reference.py        # in this folder

Readers (none of them voltf code):
- ParaView: VTK's vtkColorTransferFunction and vtkPiecewiseFunction configured as ParaView's
  vtkSMTransferFunctionProxy::ApplyPreset configures them (AllowDuplicateScalars on for both;
  HSVWrap 0 unless the preset gives an integer, as ParaView's JSON loader turns a boolean into
  0; clamping on). Two ways: "Use preset range" ticked (positions as written) and the dialog's
  default, which rescales RGBPoints and Points separately, each from its own first-to-last span
  onto the data range (vtkNormalize + vtkRescaleNormalizedControlPoints, linear scale).
- Slicer presets.xml: vtkMRMLVolumePropertyNode::NodesFromString: a count, then the numbers;
  a position not above the previous one moved to the next double above it (HigherAndUnique);
  FillFromDataPointer into default VTK functions (RGB).
- Slicer .vp.json: vtkMRMLVolumePropertyJsonStorageNode::ReadTransferFunction: AddPoint /
  AddRGBPoint with midpoint and sharpness into default VTK functions (duplicates replace).
- Voreen .tfi: written here from Voreen's TransFuncIntensity/TransFuncMappingKey (de)serialize
  and getMappingForValue: intensity t = (v - domain.x) / (domain.y - domain.x) clamped to
  [0, 1] (the texture's edge clamp); before the first key its left colour, after the last its
  right colour; between keys linear RGBA from the left key's right colour to the right key's
  left colour; colours are bytes / 255; zero outside the threshold.
- Inviwo .itf: written here from TransferFunction::calcTransferValues: points sorted stably by
  position, linear RGBA between neighbours, the end points' values beyond them, alpha zero
  outside [maskMin, maskMax]; relative positions (type 0) are fractions of the data range,
  taken here as [0, 1].

Positions: COUNT values x_k = lo + (k + PHI) / COUNT * (hi - lo) over the case's span widened by
5 % each side (not for a relative TF, whose data lies in [0, 1]; PHI, the golden fraction, keeps
them off node positions).
"""

import json
import math
import os
import struct
import xml.etree.ElementTree as ET

import vtk

COUNT = 2001
PHI = 0.5 * (math.sqrt(5.0) - 1.0)
# The data range ParaView's default Apply rescales onto.
DATA_RANGE = [-250.0, 1750.0]
SOURCES = ["ct-hsv", "gaussians", "shaped-lab", "no-colour", "rgb-steps", "edges"]

SPACES = {
    "RGB": "SetColorSpaceToRGB",
    "HSV": "SetColorSpaceToHSV",
    "Lab": "SetColorSpaceToLab",
    "Diverging": "SetColorSpaceToDiverging",
}


def positions(span, pad=True):
    lo, hi = span
    pad = 0.05 * (hi - lo) if pad else 0.0
    lo, hi = lo - pad, hi + pad
    return [lo + (k + PHI) / COUNT * (hi - lo) for k in range(COUNT)], [lo, hi]


def sample_vtk(ctf, otf, xs):
    return [[*ctf.GetColor(x), otf.GetValue(x)] for x in xs]


def rescale(points, size, lo, hi):
    """vtkNormalize + vtkRescaleNormalizedControlPoints on flat (x, …) groups of `size`."""
    groups = [points[i : i + size] for i in range(0, len(points), size)]
    # ParaView sorts the points with std::sort first, which may reorder equal x: voltf writes
    # none, so the order here is the only one.
    xs = [g[0] for g in groups]
    assert all(a < b for a, b in zip(xs, xs[1:])), "two points at one x"
    x0, x1 = groups[0][0], groups[-1][0]
    out = []
    for g in groups:
        t = (g[0] - x0) / (x1 - x0)
        out += [lo + t * (hi - lo), *g[1:]]
    return out


def paraview(path, rescaled):
    preset = json.load(open(path))[0]
    rgb = preset["RGBPoints"]
    pts = preset.get("Points")
    if not rgb:
        raise SystemExit(f"{path}: Preset may not be valid (empty RGBPoints)")
    if rescaled:
        rgb = rescale(rgb, 4, *DATA_RANGE)
        pts = rescale(pts, 4, *DATA_RANGE)
    ctf = vtk.vtkColorTransferFunction()
    ctf.AllowDuplicateScalarsOn()
    getattr(ctf, SPACES[preset.get("ColorSpace", "RGB")])()
    wrap = preset.get("HSVWrap", 0)
    ctf.SetHSVWrap(wrap if isinstance(wrap, int) and not isinstance(wrap, bool) else 0)
    for i in range(0, len(rgb), 4):
        ctf.AddRGBPoint(*rgb[i : i + 4])
    otf = vtk.vtkPiecewiseFunction()
    otf.AllowDuplicateScalarsOn()
    for i in range(0, len(pts), 4):
        otf.AddPoint(*pts[i : i + 4])
    return ctf, otf


def slicer_nodes(text, size):
    numbers = text.split()
    count = int(numbers[0])
    values = [float(v) for v in numbers[1 : 1 + count]]
    assert count % size == 0 and len(values) == count
    previous = -1.7976931348623157e308
    for i in range(0, count, size):
        if values[i] <= previous:
            values[i] = math.nextafter(previous, math.inf)
        previous = values[i]
    return [values[i : i + size] for i in range(0, count, size)]


def slicer_xml(path):
    prop = ET.parse(path).getroot().find("VolumeProperty")
    otf = vtk.vtkPiecewiseFunction()
    for x, a in slicer_nodes(prop.get("scalarOpacity"), 2):
        otf.AddPoint(x, a)
    ctf = vtk.vtkColorTransferFunction()
    for x, r, g, b in slicer_nodes(prop.get("colorTransfer"), 4):
        ctf.AddRGBPoint(x, r, g, b)
    return ctf, otf


def slicer_vp_json(path):
    component = json.load(open(path))["volumeProperties"][0]["components"][0]
    ctf = vtk.vtkColorTransferFunction()
    for p in component["rgbTransferFunction"]["points"]:
        ctf.AddRGBPoint(p["x"], *p["color"], p["midpoint"], p["sharpness"])
    otf = vtk.vtkPiecewiseFunction()
    for p in component["scalarOpacity"]["points"]:
        otf.AddPoint(p["x"], p["y"], p["midpoint"], p["sharpness"])
    return ctf, otf


def voreen(path, xs):
    tf = ET.parse(path).getroot().find("TransFuncIntensity")
    domain = tf.find("domain")
    d0, d1 = float(domain.get("x")), float(domain.get("y"))
    threshold = tf.find("threshold")
    t0, t1 = float(threshold.get("x")), float(threshold.get("y"))

    def rgba(el):
        return [float(el.get(c)) / 255.0 for c in "rgba"]

    keys = []
    for key in tf.find("Keys").findall("key"):
        left = rgba(key.find("colorL"))
        split = key.find("split").get("value") == "true"
        right = rgba(key.find("colorR")) if split else left
        keys.append((float(key.find("intensity").get("value")), left, right))
    out = []
    for v in xs:
        t = min(max((v - d0) / (d1 - d0), 0.0), 1.0)
        if t < t0 or t > t1:
            out.append([0.0, 0.0, 0.0, 0.0])
        elif t <= keys[0][0]:
            out.append(keys[0][1])
        elif t >= keys[-1][0]:
            out.append(keys[-1][2])
        else:
            k = max(i for i in range(len(keys)) if keys[i][0] <= t)
            (p, _, a), (q, b, _) = keys[k], keys[k + 1]
            s = (t - p) / (q - p)
            out.append([a[c] + s * (b[c] - a[c]) for c in range(4)])
    return out


def inviwo(path, xs):
    root = ET.parse(path).getroot()
    mask_min = float(root.find("maskMin").get("content"))
    mask_max = float(root.find("maskMax").get("content"))
    points = []
    for point in root.find("Points").findall("Point"):
        pos = float(point.find("pos").get("content"))
        rgba = point.find("rgba")
        points.append((pos, [float(rgba.get(c)) for c in "xyzw"]))
    points.sort(key=lambda p: p[0])  # stable, as Inviwo's
    out = []
    for v in xs:
        if v <= points[0][0]:
            value = points[0][1]
        elif v >= points[-1][0]:
            value = points[-1][1]
        else:
            k = max(i for i in range(len(points)) if points[i][0] <= v)
            (p, a), (q, b) = points[k], points[k + 1]
            s = (v - p) / (q - p)
            value = [a[c] + s * (b[c] - a[c]) for c in range(4)]
        if v < mask_min or v > mask_max:
            value = [*value[:3], 0.0]
        out.append(value)
    return out


def span_of(source):
    """The span voltf writes every list over (value range, or the nodes'): read here from the
    ParaView export's first and last colour point."""
    rgb = json.load(open(f"exported/{source}.paraview.json"))[0]["RGBPoints"]
    return [rgb[0], rgb[-4]]


def main():
    cases, blob = [], bytearray()
    for source in SOURCES:
        span = span_of(source)
        # A relative TF's positions are fractions of the data range: no data lies outside [0, 1].
        relative = json.load(open(f"sources/{source}.json")).get("positions") == "relative"
        xs, window = positions(span, pad=not relative)
        readers = [
            ("paraview-preset-range", f"{source}.paraview.json", lambda f: sample_vtk(*paraview(f, False), xs)),
            ("slicer-xml", f"{source}.xml", lambda f: sample_vtk(*slicer_xml(f), xs)),
            ("slicer-vp-json", f"{source}.vp.json", lambda f: sample_vtk(*slicer_vp_json(f), xs)),
            ("voreen", f"{source}.tfi", lambda f: voreen(f, xs)),
            ("inviwo", f"{source}.itf", lambda f: inviwo(f, xs)),
        ]
        for reader, name, read in readers:
            samples = read(f"exported/{name}")
            cases.append({"source": source, "file": name, "reader": reader, "positions": window})
            for rgba in samples:
                blob += struct.pack("<4f", *rgba)
        rxs, rwindow = positions(DATA_RANGE)
        samples = sample_vtk(*paraview(f"exported/{source}.paraview.json", True), rxs)
        cases.append(
            {
                "source": source,
                "file": f"{source}.paraview.json",
                "reader": "paraview-rescaled",
                "positions": rwindow,
                "data_range": DATA_RANGE,
                "span": span,
            }
        )
        for rgba in samples:
            blob += struct.pack("<4f", *rgba)
    meta = {"vtk": vtk.vtkVersion.GetVTKVersion(), "count": COUNT, "cases": cases}
    with open("reference.json", "w") as f:
        json.dump(meta, f, indent=1)
        f.write("\n")
    with open("reference.f32", "wb") as f:
        f.write(blob)


if __name__ == "__main__":
    os.chdir(os.path.dirname(os.path.abspath(__file__)))
    main()
