"""voltf from Python: the readers, exact histograms, boundary statistics, suggestions,
pre-integrated tables and headless renders of the voltf workbench, over the same Rust code as
its CLI. numpy in, numpy out; the GIL is released while voltf computes; failures raise
VoltfError with the CLI's one-line message.

    import voltf
    ct = voltf.load("tests/data/ct-head-headsq.nrrd")
    h = voltf.histogram(ct, bins=256, gradient_bins=128)
    preset = voltf.suggest(ct)
    image = voltf.render(ct, preset, size=(512, 512), view="A", adapter="cpu")
"""

from ._voltf import (
    Preset,
    Volume,
    VoltfError,
    histogram,
    load,
    load_channels,
    preintegrate,
    render,
    suggest,
)

__all__ = [
    "Preset",
    "Volume",
    "VoltfError",
    "histogram",
    "load",
    "load_channels",
    "preintegrate",
    "render",
    "suggest",
]

