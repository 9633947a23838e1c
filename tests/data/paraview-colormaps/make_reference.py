"""Evaluates every colour map of ParaView's ColorMaps.json with VTK's own
vtkColorTransferFunction, configured as ParaView's lookup table configures it, and writes
the colours voltf must reproduce (vtk-reference.json).

    pip install vtk==9.7.2
    python3 make_reference.py ColorMaps.json > vtk-reference.json

ParaView's configuration: ColorSpace from the preset (RGB when absent; "CIELAB" is Lab),
HSVWrap off unless the preset sets it, duplicate x allowed (ParaView's
vtkPVDiscretizableColorTransferFunction keeps both points of a step), clamping on.
Positions: the quarter, half and three-quarter points of every interval of distinct x
(at most 64 intervals per map, evenly picked), the end nodes, and one value beyond each end.
"""

import json
import sys

import vtk

SPACES = {
    "RGB": "SetColorSpaceToRGB",
    "HSV": "SetColorSpaceToHSV",
    "Lab": "SetColorSpaceToLab",
    "CIELAB": "SetColorSpaceToLab",
    "Diverging": "SetColorSpaceToDiverging",
}


def main(path):
    presets = json.load(open(path))
    out = {"vtk": vtk.vtkVersion.GetVTKVersion(), "maps": []}
    for preset in presets:
        points = preset.get("RGBPoints")
        if not points:
            continue
        space = preset.get("ColorSpace", "RGB")
        ctf = vtk.vtkColorTransferFunction()
        ctf.AllowDuplicateScalarsOn()
        getattr(ctf, SPACES[space])()
        ctf.SetHSVWrap(1 if preset.get("HSVWrap") in (True, 1) else 0)
        nodes = [points[i : i + 4] for i in range(0, len(points), 4)]
        for x, r, g, b in nodes:
            ctf.AddRGBPoint(x, r, g, b)
        xs = sorted({n[0] for n in nodes})
        intervals = list(zip(xs, xs[1:]))
        if len(intervals) > 64:
            step = len(intervals) / 64
            intervals = [intervals[int(k * step)] for k in range(64)]
        span = xs[-1] - xs[0]
        positions = [xs[0] - 0.1 * span - 1, xs[0], xs[-1], xs[-1] + 0.1 * span + 1]
        for lo, hi in intervals:
            positions += [lo + t * (hi - lo) for t in (0.25, 0.5, 0.75)]
        samples = [[x, *ctf.GetColor(x)] for x in positions]
        out["maps"].append({"name": preset["Name"], "samples": samples})
    json.dump(out, sys.stdout, separators=(",", ":"))


if __name__ == "__main__":
    main(sys.argv[1])
