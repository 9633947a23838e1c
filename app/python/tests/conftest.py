"""Shared fixtures: the repository's test data and the `voltf` CLI the Python API is checked
against (VOLTF_BIN, else the release binary in CARGO_TARGET_DIR or the repository's target/)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
DATA = REPO / "tests" / "data"


def _binary():
    if os.environ.get("VOLTF_BIN"):
        return Path(os.environ["VOLTF_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "voltf"


@pytest.fixture(scope="session")
def cli():
    """Runs the voltf CLI; returns its stdout (a failure fails the test with its stderr)."""
    binary = _binary()
    if not binary.exists():
        pytest.fail(f"{binary}: build the CLI first (cargo build --release) or set VOLTF_BIN")

    def run(*args, check=True):
        done = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
        if check and done.returncode != 0:
            pytest.fail(f"voltf {' '.join(map(str, args))}: {done.stderr}")
        return done

    return run


@pytest.fixture(scope="session")
def ct_path():
    return DATA / "ct-head-headsq.nrrd"


@pytest.fixture(scope="session")
def mri_path():
    return DATA / "mri-head-128x128x84.nrrd"


def read_json(path):
    return json.loads(Path(path).read_text())
