"""Shared test set-up: small cases built in memory, and the shipped cases folder."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "cases"
DATA = ROOT / "tests" / "data"


@pytest.fixture(scope="session")
def cases_dir() -> Path:
    return CASES


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return DATA
