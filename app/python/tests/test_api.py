"""The Python API against the CLI's own output on the files of tests/data, and against numpy."""

import json
import struct
import threading
import time
import zlib

import numpy as np
import pytest

import voltf
from conftest import DATA, read_json


def test_load_gives_the_voxels_as_a_read_only_view(ct_path, cli):
    ct = voltf.load(str(ct_path))
    info = json.loads(cli("info", ct_path).stdout)
    assert list(ct.dims) == info["dims"]
    assert ct.voxels.shape == tuple(reversed(info["dims"]))
    assert ct.range == tuple(info["range"])
    assert ct.voxel_type == info["type"]
    # A view of voltf's buffer: the same memory every time, owned by the Volume, not writable.
    a, b = ct.voxels, ct.voxels
    assert np.shares_memory(a, b)
    assert a.base is ct
    with pytest.raises(ValueError):
        a[0, 0, 0] = 1
    assert a.min() == ct.range[0] and a.max() == ct.range[1]


def test_from_array_keeps_numpy_order_and_refuses_other_types():
    array = np.arange(2 * 3 * 4, dtype=np.uint16).reshape(2, 3, 4)
    volume = voltf.Volume.from_array(array, spacing=(0.5, 1.0, 2.0), name="ramp")
    assert volume.dims == (4, 3, 2) and volume.shape == (2, 3, 4)
    assert volume.spacing == (0.5, 1.0, 2.0)
    np.testing.assert_array_equal(volume.voxels, array)
    with pytest.raises(voltf.VoltfError, match="int64"):
        voltf.Volume.from_array(np.zeros((2, 2, 2), dtype=np.int64))
    with pytest.raises(voltf.VoltfError, match="3D"):
        voltf.Volume.from_array(np.zeros((2, 2), dtype=np.uint8))


def test_load_channels_gives_every_channel_of_the_image(cli):
    x, y, z = np.meshgrid(np.arange(20), np.arange(16), np.arange(12), indexing="ij")
    ball = np.where((x - 9.5) ** 2 + (y - 7.5) ** 2 + (z - 5.5) ** 2 < 25, 100.0, 0.0)
    ramp = x * 10.0
    for name in ["two-channel.nii.gz", "two-channel.nrrd", "two-channel.tif"]:
        path = DATA / "channels" / name
        channels = voltf.load_channels(str(path))
        assert len(channels) == 2, name
        for volume, want in zip(channels, [ball, ramp]):
            # voltf arrays are indexed [z, y, x].
            np.testing.assert_array_equal(np.asarray(volume.voxels, float), want.transpose(2, 1, 0))
            assert volume.spacing == (0.5, 0.5, 1.0)
        info = json.loads(cli("info", path).stdout)
        assert info["channels"] == len(channels)
        assert info["channel_ranges"] == [list(c.range) for c in channels]
    assert len(voltf.load_channels(str(DATA / "ct-head-headsq.nrrd"))) == 1


def test_histogram_equals_the_cli_and_numpy(ct_path, cli, tmp_path):
    ct = voltf.load(str(ct_path))
    h = voltf.histogram(ct, bins=100, gradient_bins=40)
    out = tmp_path / "h.json"
    cli("histogram", ct_path, "--bins", 100, "--gradient-bins", 40, "--out", out)
    want = read_json(out)
    assert list(h["range"]) == want["range"]
    np.testing.assert_array_equal(h["counts"], want["counts"])
    assert h["gradient"]["bins"] == want["gradient"]["bins"]
    np.testing.assert_allclose(h["gradient"]["range"], want["gradient"]["range"], rtol=1e-15)
    np.testing.assert_array_equal(h["gradient"]["counts"], np.array(want["gradient"]["counts"]))
    for key in ("g", "h"):
        cli_values = np.array([np.nan if v is None else v for v in want["boundary"][key]])
        np.testing.assert_allclose(h["boundary"][key], cli_values, rtol=1e-12, equal_nan=True)
    assert h["boundary"]["sigma"] == pytest.approx(want["boundary"]["sigma"], rel=1e-12)
    # Independent: numpy's histogram of the same voxels over the same range.
    counts, _ = np.histogram(ct.voxels, bins=100, range=h["range"])
    np.testing.assert_array_equal(h["counts"], counts)


def assert_same_json(got, want, path="preset"):
    """`got` equals `want` key for key and item for item, numbers within 1e-9 relative: the
    boundary statistics are sums in parallel, whose last bits follow the threads' order."""
    if isinstance(want, dict):
        assert isinstance(got, dict) and got.keys() == want.keys(), path
        for key in want:
            assert_same_json(got[key], want[key], f"{path}.{key}")
    elif isinstance(want, list):
        assert isinstance(got, list) and len(got) == len(want), path
        for k, (g, w) in enumerate(zip(got, want)):
            assert_same_json(g, w, f"{path}[{k}]")
    elif isinstance(want, float) or isinstance(got, float):
        assert got == pytest.approx(want, rel=1e-9, abs=1e-12), path
    else:
        assert got == want, path


def test_suggest_equals_the_cli(mri_path, cli, tmp_path):
    mri = voltf.load(str(mri_path))
    out = tmp_path / "s.json"
    cli("suggest", mri_path, "--2d", "--width", 1.5, "--out", out)
    preset = voltf.suggest(mri, two_d=True, width=1.5)
    assert_same_json(preset.to_dict(), read_json(out))


def test_presets_load_convert_and_round_trip_like_the_cli(cli, tmp_path):
    sample = DATA / "paraview-colormaps-sample.json"
    assert voltf.Preset.names(str(sample)) == cli("preset", "list", sample).stdout.split("\n")[:-1]
    for target in ("a.xml", "a.vp.json", "a.tfi", "a.itf", "a.1dt", "a.json"):
        mine, theirs = tmp_path / f"py-{target}", tmp_path / f"cli-{target}"
        notes = voltf.Preset.convert(str(sample), str(mine), name="jet")
        cli("preset", "convert", sample, theirs, "--name", "jet")
        assert mine.read_bytes() == theirs.read_bytes(), target
        assert isinstance(notes, list)
    preset = voltf.Preset.load(str(sample), name="jet")
    again = voltf.Preset.from_dict(preset.to_dict())
    assert again.to_dict() == preset.to_dict()
    assert json.loads(cli("preset", "show", sample, "--name", "jet").stdout) == preset.to_dict()


def test_preintegrate_equals_the_cli(cli, tmp_path):
    source = DATA / "preset-export" / "sources" / "gaussians.json"
    out = tmp_path / "t.f32"
    cli("preintegrate", "--preset", source, "--size", 64, "--step", 0.75, "--out", out)
    want = np.frombuffer(out.read_bytes(), dtype="<f4").reshape(64, 64, 4)
    table = voltf.preintegrate(voltf.Preset.load(str(source)), step=0.75, size=64)
    assert table.shape == (64, 64, 4) and table.dtype == np.float32
    np.testing.assert_array_equal(table, want)


def _png_rgba(path):
    """The pixels of an 8-bit RGBA, non-interlaced PNG (what voltf writes), decoded here."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert (depth, colour) == (8, 6)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride = zlib.decompress(idat), width * 4
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        kind, row = raw[y * (stride + 1)], np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1)
        cur = row.astype(np.int32)
        if kind == 1:
            for x in range(4, stride):
                cur[x] = (cur[x] + cur[x - 4]) & 255
        elif kind == 2:
            cur = (cur + prev) & 255
        elif kind in (3, 4):
            for x in range(stride):
                a = cur[x - 4] if x >= 4 else 0
                b, c = prev[x], prev[x - 4] if x >= 4 else 0
                if kind == 3:
                    cur[x] = (cur[x] + (a + b) // 2) & 255
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                    cur[x] = (cur[x] + pred) & 255
        out[y], prev = cur, cur
    return out.reshape(height, width, 4)


def test_render_equals_the_cli_png(ct_path, cli, tmp_path):
    preset_path = DATA / "preset-export" / "sources" / "ct-hsv.json"
    out = tmp_path / "r.png"
    flags = ["--size", "96x80", "--view", "L", "--azimuth", "20", "--adapter", "cpu"]
    cli("render", ct_path, "--preset", preset_path, *flags, "--out", out)
    image = voltf.render(
        voltf.load(str(ct_path)),
        voltf.Preset.load(str(preset_path)),
        size=(96, 80),
        view="L",
        azimuth=20,
        adapter="cpu",
    )
    assert image.shape == (80, 96, 4) and image.dtype == np.uint8
    np.testing.assert_array_equal(image, _png_rgba(out))
    assert image[..., :3].max() > 0, "the head is in the picture"


def test_environment_light_equals_the_cli_png(ct_path, cli, tmp_path):
    preset_path = DATA / "preset-export" / "sources" / "ct-hsv.json"
    out = tmp_path / "sky.png"
    cli("render", ct_path, "--preset", preset_path, "--size", "48x40", "--adapter", "cpu",
        "--environment", "sky", "--environment-rotation", "30", "--out", out)
    image = voltf.render(
        voltf.load(str(ct_path)),
        voltf.Preset.load(str(preset_path)),
        size=(48, 40),
        adapter="cpu",
        environment="sky",
        environment_rotation=30,
    )
    np.testing.assert_array_equal(image, _png_rgba(out))
    assert image[..., :3].max() > 0, "the head is in the picture"


def test_path_tracing_equals_the_cli_png(ct_path, cli, tmp_path):
    preset_path = DATA / "preset-export" / "sources" / "ct-hsv.json"
    out = tmp_path / "traced.png"
    cli("render", ct_path, "--preset", preset_path, "--size", "40x32", "--adapter", "cpu",
        "--technique", "pathtraced", "--samples", "4", "--area-light-direction", "60,20",
        "--out", out)
    image = voltf.render(
        voltf.load(str(ct_path)),
        voltf.Preset.load(str(preset_path)),
        size=(40, 32),
        adapter="cpu",
        technique="pathtraced",
        samples=4,
        area_light_direction=(60, 20),
    )
    np.testing.assert_array_equal(image, _png_rgba(out))
    assert image[..., :3].max() > 0, "the head is in the picture"


def test_errors_are_the_cli_one_line_messages(cli, tmp_path):
    missing = tmp_path / "missing.nrrd"
    with pytest.raises(voltf.VoltfError) as caught:
        voltf.load(str(missing))
    stderr = cli("info", missing, check=False).stderr.strip().splitlines()[-1]
    assert stderr == f"error: {caught.value}"
    assert "\n" not in str(caught.value)
    with pytest.raises(voltf.VoltfError, match="viewx"):
        voltf.render(voltf.Volume.from_array(np.zeros((4, 4, 4), np.uint8)),
                     voltf.Preset.from_dict({}), viewx="A")


def test_computation_releases_the_gil():
    # Large enough that the statistics take well over 50 ms on two cores.
    volume = voltf.load("sample:phantom?size=288")
    done = threading.Event()

    def work():
        voltf.histogram(volume, bins=256, gradient_bins=256)
        done.set()

    worker = threading.Thread(target=work)
    start = time.perf_counter()
    worker.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    elapsed = time.perf_counter() - start
    # With the GIL held for the whole computation this loop would tick about once.
    assert elapsed > 0.05, "the histogram was too quick to tell"
    assert ticks > elapsed / 0.01, (ticks, elapsed)


def test_2d_histogram_equals_numpys_gradient_and_histogram2d(mri_path):
    mri = voltf.load(str(mri_path))
    h = voltf.histogram(mri, bins=64, gradient_bins=32)
    values = mri.voxels.astype(np.float64)
    sx, sy, sz = mri.spacing
    gz, gy, gx = np.gradient(values, sz, sy, sx)
    magnitude = np.sqrt(gx * gx + gy * gy + gz * gz)
    assert h["gradient"]["range"][1] == pytest.approx(magnitude.max(), rel=1e-12)
    counts, _, _ = np.histogram2d(
        magnitude.ravel(), values.ravel(), bins=[32, 64], range=[h["gradient"]["range"], h["range"]]
    )
    np.testing.assert_array_equal(h["gradient"]["counts"], counts.astype(np.uint64))


def test_channels_and_labels_render_as_the_cli_does(ct_path, cli, tmp_path):
    # A channel list drawn by the preset's "channels", and a CT with its label map.
    zarr = DATA / "channels" / "two-channel.zarr"
    preset_path = tmp_path / "two.json"
    preset_path.write_text(json.dumps({
        "format": "voltf-preset", "version": 1, "name": "two",
        "channels": [
            {"channel": 0, "tf1d": {"colors": [{"x": 0, "rgb": [1, 0, 1]}],
                                    "opacity": [{"x": 50, "a": 0}, {"x": 100, "a": 0.9}]}},
            {"channel": 1, "tf1d": {"colors": [{"x": 0, "rgb": [0, 1, 0]}],
                                    "opacity": [{"x": 0, "a": 0}, {"x": 190, "a": 0.2}]}},
        ],
    }))
    out = tmp_path / "two.png"
    cli("render", zarr, "--preset", preset_path, "--size", "40x32", "--adapter", "cpu",
        "--out", out)
    image = voltf.render(voltf.load_channels(str(zarr)), voltf.Preset.load(str(preset_path)),
                         size=(40, 32), adapter="cpu")
    np.testing.assert_array_equal(image, _png_rgba(out))
    assert image[..., 1].max() > 0 and image[..., 2].max() > 0, "both channels are drawn"

    labels = DATA / "labels" / "ct-head-labels.nii.gz"
    ctbl = DATA / "labels" / "ct-head-labels.ctbl"
    ct_preset = DATA / "preset-export" / "sources" / "ct-hsv.json"
    out = tmp_path / "labels.png"
    cli("render", ct_path, "--preset", ct_preset, "--labels", labels, "--label-colors", ctbl,
        "--size", "40x32", "--adapter", "cpu", "--out", out)
    image = voltf.render(voltf.load(str(ct_path)), voltf.Preset.load(str(ct_preset)),
                         size=(40, 32), adapter="cpu", labels=str(labels),
                         label_colors=str(ctbl))
    np.testing.assert_array_equal(image, _png_rgba(out))


def test_a_channel_preset_needs_the_channels():
    preset = voltf.Preset.load(str(DATA / "preset-export" / "sources" / "ct-hsv.json"))
    two = voltf.load_channels(str(DATA / "channels" / "two-channel.tif"))
    with pytest.raises(voltf.VoltfError, match="lists no channels"):
        voltf.render(two, preset, size=(8, 8), adapter="cpu")
