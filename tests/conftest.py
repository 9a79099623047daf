"""Shared test set-up: small cases built in memory, and the shipped cases folder."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

# the runs of the tests must not enter the user's record of this machine's speed (and the
# estimate tests start from an empty one); subprocesses inherit it
os.environ["SPHFLUME_THROUGHPUT_FILE"] = str(Path(tempfile.mkdtemp()) / "throughput.json")

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "cases"
DATA = ROOT / "tests" / "data"


@pytest.fixture(scope="session")
def cases_dir() -> Path:
    return CASES


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return DATA
