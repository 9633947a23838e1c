"""Type stubs of voltf's extension module (re-exported by the `voltf` package)."""

from typing import Any, Literal, TypedDict

import numpy as np
import numpy.typing as npt

class VoltfError(Exception):
    """A voltf failure: the file and the problem in one line, as the CLI prints it."""

class Volume:
    """A volume: voxels in their stored type, spacing, orientation."""

    @staticmethod
    def from_array(
        array: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.float32],
        spacing: tuple[float, float, float] = (1.0, 1.0, 1.0),
        name: str = "array",
    ) -> Volume:
        """A volume from a 3D array indexed [z, y, x] (copied into voltf's layout)."""
    @property
    def voxels(self) -> npt.NDArray[Any]:
        """Read-only numpy view [z, y, x] of voltf's buffer (no copy)."""
    @property
    def name(self) -> str: ...
    @property
    def dims(self) -> tuple[int, int, int]:
        """Voxels along (x, y, z)."""
    @property
    def shape(self) -> tuple[int, int, int]:
        """The numpy shape (z, y, x)."""
    @property
    def spacing(self) -> tuple[float, float, float]:
        """Voxel spacing along (x, y, z), world units."""
    @property
    def voxel_type(self) -> Literal["u8", "u16", "i16", "f32"]: ...
    @property
    def range(self) -> tuple[float, float]:
        """(min, max) over the finite voxels."""
    @property
    def channels(self) -> int: ...
    @property
    def orientation(
        self,
    ) -> tuple[list[list[float]], list[float], str | None] | None:
        """(axis directions, origin, patient frame) or None."""

def load(
    path: str,
    *,
    spacing: tuple[float, float, float] | None = None,
    raw_dims: tuple[int, int, int] | None = None,
    raw_type: Literal["u8", "u16", "i16", "f32"] = "u8",
    raw_spacing: tuple[float, float, float] = (1.0, 1.0, 1.0),
    raw_endian: Literal["little", "big"] = "little",
    raw_header_bytes: int = 0,
) -> Volume:
    """Reads any volume `voltf VOLUME` reads (files, folders, OME-Zarr paths or URLs,
    `sample:NAME[?size=N]`)."""

def load_channels(
    path: str,
    *,
    spacing: tuple[float, float, float] | None = None,
) -> list[Volume]:
    """Every channel of an image (a 4D NRRD or NIfTI, a MetaImage's channels, an ImageJ
    hyperstack, an OME-Zarr `c` axis), one volume each on one grid; one for a scalar file."""

class GradientHistogram(TypedDict):
    range: tuple[float, float]
    bins: int
    counts: npt.NDArray[np.uint64]

class Boundary(TypedDict):
    g: npt.NDArray[np.float64]
    h: npt.NDArray[np.float64]
    sigma: float

class Histograms(TypedDict):
    range: tuple[float, float]
    bins: int
    counts: npt.NDArray[np.uint64]
    gradient: GradientHistogram
    boundary: Boundary

def histogram(volume: Volume, *, bins: int = 256, gradient_bins: int = 256) -> Histograms:
    """The 1D and 2D histograms and boundary statistics (`voltf histogram`'s numbers)."""

PresetFormat = Literal[
    "native", "paraview", "slicer-xml", "slicer-vp-json", "voreen", "inviwo", "tuvok-1dt"
]

class Preset:
    """A preset: 1D TF, 2D TF, iso-surfaces and render settings."""

    @staticmethod
    def load(path: str, *, format: PresetFormat | None = None, name: str | None = None) -> Preset: ...
    @staticmethod
    def names(path: str, *, format: PresetFormat | None = None) -> list[str]: ...
    def save(self, path: str, *, format: PresetFormat | None = None) -> list[str]:
        """Writes atomically; returns what the format could not hold."""
    @staticmethod
    def convert(
        source: str,
        target: str,
        *,
        from_format: PresetFormat | None = None,
        to_format: PresetFormat | None = None,
        name: str | None = None,
    ) -> list[str]: ...
    @staticmethod
    def from_json(text: str) -> Preset: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_dict(data: dict[str, Any]) -> Preset: ...
    def to_dict(self) -> dict[str, Any]: ...
    def encode(self, format: PresetFormat) -> tuple[str, list[str]]: ...
    @property
    def name(self) -> str: ...
    @property
    def value_range(self) -> tuple[float, float] | None: ...

def suggest(
    volume: Volume, *, bins: int = 256, width: float = 1.0, height: float = 0.6, two_d: bool = False
) -> Preset:
    """The preset `voltf suggest` writes."""

def preintegrate(
    preset: Preset,
    *,
    step: float,
    size: int | None = None,
    mode: Literal["exact", "fast"] | None = None,
    range: tuple[float, float] | None = None,
    iso: bool = True,
    clamp: bool = False,
) -> npt.NDArray[np.float32]:
    """(N, N, 4) premultiplied RGBA; [j, i] is front scalar i, back scalar j."""

def render(
    volume: Volume, preset: Preset, *, size: tuple[int, int] = (512, 512), **options: Any
) -> npt.NDArray[np.uint8]:
    """(h, w, 4) RGBA8 frame of `voltf render`; options are its flags (`view="A"`, …)."""

# The streamed statistics in parts (what `voltf.dask` runs on the workers).
def zarr_info(spec: str) -> dict[str, Any]: ...
def zarr_range_part(spec: str, z0: int, z1: int) -> dict[str, Any]: ...
def zarr_count_part(
    spec: str, z0: int, z1: int, whole: dict[str, Any], bin_count: int, gradient_bins: int
) -> dict[str, Any]: ...
def block_range_part(
    block: npt.NDArray[Any], z0: int, z1: int, nz: int, spacing: tuple[float, float, float]
) -> dict[str, Any]: ...
def block_count_part(
    block: npt.NDArray[Any],
    z0: int,
    z1: int,
    nz: int,
    spacing: tuple[float, float, float],
    whole: dict[str, Any],
    bin_count: int,
    gradient_bins: int,
) -> dict[str, Any]: ...
def finish_parts(
    dims: tuple[int, int, int],
    ranges: dict[str, Any],
    counts: dict[str, Any],
    bin_count: int,
    gradient_bins: int,
) -> dict[str, Any]: ...
