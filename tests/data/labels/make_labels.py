"""Writes a label map for the real head CT (../ct-head-headsq.nrrd) with nibabel, and the same
labels' names and colours as a 3D Slicer colour table and an ITK-SNAP label description file.

- ct-head-labels.nii.gz: nibabel, uint8, the CT's grid (64 × 64 × 93, 3.2 × 3.2 × 1.5 mm) with
  its placement written as a NIfTI affine in RAS (the NRRD's LPS directions with x and y
  negated). Label 1 "soft tissue": CT values 900–1250; label 2 "bone": above 1450; 0 elsewhere.
  Thresholds, not a clinical segmentation: the test is that a map from another program lands
  on the CT where the CT's values say.
- ct-head-labels.ctbl: Slicer's colour table text (`index name r g b a`, 0–255).
- ct-head-labels.txt: ITK-SNAP's label description (`IDX R G B A VIS MSH "LABEL"`).

Run with numpy, nibabel and pynrrd installed: python3 make_labels.py
"""

from pathlib import Path

import nibabel
import nrrd
import numpy as np

HERE = Path(__file__).resolve().parent

LABELS = [
    (1, "soft tissue", (230, 180, 150), 1.0),
    (2, "bone", (240, 240, 225), 1.0),
]


def main():
    ct, header = nrrd.read(str(HERE.parent / "ct-head-headsq.nrrd"))
    labels = np.zeros(ct.shape, dtype=np.uint8)
    labels[(ct >= 900) & (ct <= 1250)] = 1
    labels[ct > 1450] = 2
    # pynrrd's arrays are (x, y, z); so are nibabel's. LPS → RAS: negate x and y.
    directions = np.array(header["space directions"], dtype=float)
    origin = np.array(header["space origin"], dtype=float)
    flip = np.diag([-1.0, -1.0, 1.0])
    affine = np.eye(4)
    affine[:3, :3] = flip @ directions.T
    affine[:3, 3] = flip @ origin
    image = nibabel.Nifti1Image(labels, affine)
    image.set_qform(affine, code=1)
    image.set_sform(affine, code=1)
    nibabel.save(image, HERE / "ct-head-labels.nii.gz")
    with open(HERE / "ct-head-labels.ctbl", "w") as f:
        f.write("# Color table file ct-head-labels.ctbl\n# 3 values\n")
        f.write("0 Background 0 0 0 0\n")
        for index, name, (r, g, b), a in LABELS:
            f.write(f"{index} {name.replace(' ', '_')} {r} {g} {b} {round(a * 255)}\n")
    with open(HERE / "ct-head-labels.txt", "w") as f:
        f.write("################################################\n")
        f.write("# ITK-SnAP Label Description File\n")
        f.write("# File format: \n")
        f.write("# IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL\n")
        f.write("################################################\n")
        f.write('    0     0    0    0        0  0  0    "Clear Label"\n')
        for index, name, (r, g, b), a in LABELS:
            f.write(f'{index:5d} {r:5d} {g:4d} {b:4d} {a:8g}  1  1    "{name}"\n')


if __name__ == "__main__":
    main()
