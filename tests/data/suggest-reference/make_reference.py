"""Class means of the real scans in tests/data, made outside voltf, for the suggestion tests.

Each scan's voxel values are fitted with a Gaussian mixture (scikit-learn, a fixed seed), the
classes are named as a radiologist would, and each boundary a user looks for is written as the
pair of class means it lies between. Under the blurred-step model a boundary's centre value is
the mean of the two materials', so the test asks voltf's boundary to lie near the midpoint.
Multi-Otsu thresholds (scikit-image) are written beside as a second, model-free opinion.

    python make_reference.py   # writes reference.json beside this file

Needs numpy, scikit-learn, scikit-image, pynrrd and nibabel (versions are recorded).
"""

import json
import pathlib

import nibabel
import nrrd
import numpy as np
import sklearn
import skimage
from skimage.filters import threshold_multiotsu
from sklearn.mixture import GaussianMixture

DATA = pathlib.Path(__file__).resolve().parent.parent

SCANS = [
    {
        "file": "ct-head-headsq.nrrd",
        "what": "CT head, values ≈ HU + 1024; every voxel",
        "foreground_above": None,
        "classes": ["air", "partial volume", "soft tissue", "bone"],
        "extra_classes": {},
        "boundaries": [
            {"name": "air/skin", "between": ["air", "soft tissue"], "strong": True},
            {"name": "soft tissue/bone", "between": ["soft tissue", "bone"], "strong": True},
        ],
    },
    {
        "file": "t1-brain.nii.gz",
        "what": "T1 MR, skull-stripped: 0 outside the brain; the brain's voxels (> 0) in three tissue classes",
        "foreground_above": 0,
        "classes": ["CSF", "grey matter", "white matter"],
        "extra_classes": {"background": 0.0},
        "boundaries": [
            {"name": "background/brain", "between": ["background", "grey matter"], "strong": True},
            {"name": "CSF/grey matter", "between": ["CSF", "grey matter"], "strong": False},
            {"name": "grey/white matter", "between": ["grey matter", "white matter"], "strong": True},
        ],
    },
    {
        "file": "mri-head-128x128x84.nrrd",
        "what": "MR head (UNC brainsmall); every voxel",
        "foreground_above": None,
        "classes": ["background", "dark tissue", "bright tissue"],
        "extra_classes": {},
        "boundaries": [
            {"name": "background/head", "between": ["background", "bright tissue"], "strong": True},
            {"name": "dark/bright tissue", "between": ["dark tissue", "bright tissue"], "strong": True},
        ],
    },
]


def load(name):
    path = DATA / name
    if name.endswith(".nrrd"):
        data, _ = nrrd.read(str(path))
    else:
        data = np.asarray(nibabel.load(str(path)).dataobj)
    return np.asarray(data, dtype=np.float64).squeeze()


def main():
    out = {
        "made_by": {
            "script": "make_reference.py",
            "numpy": np.__version__,
            "scikit-learn": sklearn.__version__,
            "scikit-image": skimage.__version__,
            "pynrrd": nrrd.__version__,
            "nibabel": nibabel.__version__,
        },
        "scans": [],
    }
    for scan in SCANS:
        values = load(scan["file"]).ravel()
        if scan["foreground_above"] is not None:
            values = values[values > scan["foreground_above"]]
        k = len(scan["classes"])
        gmm = GaussianMixture(k, random_state=0, n_init=3).fit(values[::3].reshape(-1, 1))
        order = np.argsort(gmm.means_.ravel())
        means = gmm.means_.ravel()[order]
        sds = np.sqrt(gmm.covariances_.ravel()[order])
        classes = {name: float(m) for name, m in zip(scan["classes"], means)}
        classes.update(scan["extra_classes"])
        boundaries = []
        for b in scan["boundaries"]:
            lo, hi = (classes[c] for c in b["between"])
            boundaries.append({**b, "means": [lo, hi], "midpoint": 0.5 * (lo + hi)})
        otsu = threshold_multiotsu(values.astype(np.int64), classes=k)
        out["scans"].append(
            {
                "file": scan["file"],
                "what": scan["what"],
                "classes": [
                    {"name": n, "mean": float(m), "sd": float(s), "weight": float(w)}
                    for n, m, s, w in zip(
                        scan["classes"], means, sds, gmm.weights_[order]
                    )
                ],
                "boundaries": boundaries,
                "otsu_thresholds": [float(t) for t in otsu],
            }
        )
    text = json.dumps(out, indent=2, ensure_ascii=False) + "\n"
    (pathlib.Path(__file__).resolve().parent / "reference.json").write_text(text)


if __name__ == "__main__":
    main()
