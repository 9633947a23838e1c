"""Writes one synthetic asymmetric object twice, by two independent writers:

- `object.nii.gz` with nibabel: array axes along L, I and A (affine axis codes L, I, A);
- `object-dicom/` with pydicom: an axial series in LPS (rows towards P, columns towards L),
  one file per slice, file names in a shuffled order.

The object, in RAS millimetres: an ellipsoid "head" (value 400), a large sphere on the patient's
right (1000), a small sphere anterior and superior (1000) and a rod posterior on the left, along
the superior axis (1600). Both files sample it at the same physical points (2 × 2 × 2.5 mm).

Run: python3 make_pair.py   (numpy, nibabel, pydicom)
"""
import os
import shutil

import nibabel
import numpy as np
import pydicom
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, generate_uid

HERE = os.path.dirname(os.path.abspath(__file__))
STEP = np.array([2.0, 2.0, 2.5])  # R, A, S spacing, mm
R = -39.0 + 2.0 * np.arange(40)  # voxel centres along R, ascending
A = -43.0 + 2.0 * np.arange(44)
S = -43.75 + 2.5 * np.arange(36)


def value(r, a, s):
    """The object at RAS points (broadcast arrays), int16."""
    v = np.zeros(np.broadcast(r, a, s).shape, np.int16)
    v[(r / 34.0) ** 2 + (a / 38.0) ** 2 + (s / 38.0) ** 2 <= 1.0] = 400
    v[(r - 18.0) ** 2 + a ** 2 + (s + 5.0) ** 2 <= 11.0 ** 2] = 1000
    v[(r + 2.0) ** 2 + (a - 26.0) ** 2 + (s - 20.0) ** 2 <= 6.0 ** 2] = 1000
    v[((r + 20.0) ** 2 + (a + 22.0) ** 2 <= 5.0 ** 2) & (np.abs(s) <= 30.0)] = 1600
    return v


def write_nifti():
    # Array axis i runs towards L (R descending), j towards I (S descending), k towards A.
    r = R[::-1][:, None, None]
    s = S[::-1][None, :, None]
    a = A[None, None, :]
    data = value(r, a, s)
    affine = np.zeros((4, 4))
    affine[:3, 0] = [-STEP[0], 0.0, 0.0]
    affine[:3, 1] = [0.0, 0.0, -STEP[2]]
    affine[:3, 2] = [0.0, STEP[1], 0.0]
    affine[:3, 3] = [R[-1], A[0], S[-1]]
    affine[3, 3] = 1.0
    image = nibabel.Nifti1Image(data, affine)
    image.set_qform(affine, code=1)
    image.set_sform(affine, code=1)
    nibabel.save(image, os.path.join(HERE, "object.nii.gz"))
    print("object.nii.gz", data.shape, nibabel.aff2axcodes(affine))


def write_dicom():
    folder = os.path.join(HERE, "object-dicom")
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder)
    series = generate_uid()
    study = generate_uid()
    frame = generate_uid()
    # LPS: x = −R, y = −A, z = S. Columns run towards L (+x), rows towards P (+y).
    cols = R[::-1]  # R at column c: descending (towards the left)
    rows = A[::-1]  # A at row r: descending (towards posterior)
    order = list(range(len(S)))
    shuffled = order[::2][::-1] + order[1::2]
    for file_index, k in enumerate(shuffled):
        pixels = value(cols[None, :], rows[:, None], S[k])
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = pydicom.uid.CTImageStorage
        meta.MediaStorageSOPInstanceUID = generate_uid()
        meta.TransferSyntaxUID = ExplicitVRLittleEndian
        name = os.path.join(folder, f"slice{file_index:02d}.dcm")
        ds = FileDataset(name, {}, file_meta=meta, preamble=b"\0" * 128)
        ds.SOPClassUID = meta.MediaStorageSOPClassUID
        ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
        ds.Modality = "CT"
        ds.PatientName = "Synthetic^Object"
        ds.PatientID = "voltf-orientation"
        ds.StudyInstanceUID = study
        ds.SeriesInstanceUID = series
        ds.FrameOfReferenceUID = frame
        ds.SeriesNumber = 1
        ds.InstanceNumber = file_index + 1
        ds.ImagePositionPatient = [float(-cols[0]), float(-rows[0]), float(S[k])]
        ds.ImageOrientationPatient = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        ds.PixelSpacing = [float(STEP[1]), float(STEP[0])]  # row spacing (A), column spacing (R)
        ds.SliceThickness = float(STEP[2])
        ds.SamplesPerPixel = 1
        ds.PhotometricInterpretation = "MONOCHROME2"
        ds.Rows, ds.Columns = pixels.shape
        ds.BitsAllocated = 16
        ds.BitsStored = 16
        ds.HighBit = 15
        ds.PixelRepresentation = 1
        ds.RescaleIntercept = 0
        ds.RescaleSlope = 1
        ds.PixelData = pixels.astype("<i2").tobytes()
        ds.save_as(name, enforce_file_format=True)
    print("object-dicom", len(S), "slices of", pixels.shape)


write_nifti()
write_dicom()
