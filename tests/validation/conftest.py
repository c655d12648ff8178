"""Shared loaders for the published reference tables bundled in data/reference/."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

REFERENCE = Path(__file__).resolve().parents[2] / "data" / "reference"


def _load_table(name: str) -> dict[str, np.ndarray]:
    """Columns of a commented CSV reference table by header name."""
    lines = [ln for ln in (REFERENCE / name).read_text().splitlines()
             if ln and not ln.startswith("#")]
    header = lines[0].split(",")
    data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    return {h: data[:, k] for k, h in enumerate(header)}


@pytest.fixture(scope="session")
def lund_table():
    return _load_table("lund_thomsen_1978_two_axial_groove_LD0.5.csv")


@pytest.fixture(scope="session")
def raimondi_boyd_table():
    return _load_table("raimondi_boyd_1958_full_360_LD1.csv")


@pytest.fixture(scope="session")
def friswell_example():
    return json.loads((REFERENCE / "friswell_2010_example_5_5_1.json").read_text())
