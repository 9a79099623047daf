"""Validation: an irregular sea in a flat flume (issue 16).

Case: tests/data/irregular_flume_long.toml (d = 0.4 m; JONSWAP Hm0 = 0.06 m, Tp = 1.2 s,
gamma 3.3, seed 0, from the absorbing piston; dx = 0.02 m; 130 s, about 120 waves after the
ramp; a three-gauge array 1 L from the paddle). Two ends: the case's vertical wall at x = 4 m,
and a 1:10 beach from x = 2.8 m. The summary's wave analysis of the array (Welch spectra,
Mansard & Funke split) gives the incident sea and the reflection coefficient.
scripts/irregular_flume.py writes the same runs' page (docs/validation/irregular_flume.md).

Asked by the issue: the incident Hm0 and Tp at the array within 10 % and 5 % of the target,
a reflection coefficient above 0.9 at the wall and a much lower one above the beach. The bound
for the beach, 0.3: a 1:10 slope under this sea has an Iribarren number of about 0.6 and
laboratory reflection of under 0.1 (Seelig and Ahrens' 1.1 xi^2 / (5.5 + xi^2) = 0.07); the
bound leaves room for the split's own error at the array's ends of the band.

Not met yet: the wall run of 2026-12-17 (docs/validation/irregular_flume.md, 4,526 s on one
thread) has the incident Hm0 12 % low (0.0527 m) and Kr 0.90, so this test fails on it; the
beach run (45f1e8c, 4,351 s) has Kr 0.28, within its bound, and the incident Hm0 14 % low
(0.0516 m), outside; the wall run at dx 0.015 (8,036 s) has Hm0 11.0 % low and Kr 0.96, so
the case stays at dx 0.02. Where the height goes (docs/validation/irregular_resolution.md):
30 % of the missing energy at 1 L is the peak band's, 70 % the short components' numerical
loss on the way, which shrinks with dx (at 0.015 m the 48 s runs' deficit at 1 L was 7.7 %
against 10.5 % at 0.02 m); the bounds stay the issue's.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

import sphflume

# 75 minutes for the wall run on one thread of the 2-core VM beside another run (4,526 s):
# outside the default run
pytestmark = [pytest.mark.validation, pytest.mark.slow]

HM0, TP = 0.06, 1.2
MIN_WAVES = 100


def irregular_flume_script():
    """scripts/irregular_flume.py, whose runs' overrides (the beach's shape) these are."""
    path = Path(__file__).resolve().parents[2] / "scripts" / "irregular_flume.py"
    spec = importlib.util.spec_from_file_location("irregular_flume", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module", params=["wall", "beach"])
def analysed(request, tmp_path_factory, data_dir) -> tuple[str, dict]:
    """(the end, the array's entry of the summary's wave analysis)."""
    out = tmp_path_factory.mktemp(f"irregular_{request.param}")
    overrides = irregular_flume_script().overrides(request.param)
    case = data_dir / "irregular_flume_long.toml"
    result = sphflume.run(case, out, overrides=overrides, threads=1)
    assert result.summary["status"] == "completed"
    (entry,) = json.loads((out / "summary.json").read_text(encoding="utf-8"))["wave_analysis"]
    return request.param, entry


def test_the_incident_sea_at_one_wavelength_is_the_target(analysed) -> None:
    _, entry = analysed
    assert entry["statistics"]["a1"]["zero_crossing"]["waves"] >= MIN_WAVES
    incident = entry["split"]["incident"]
    assert incident["hm0"] == pytest.approx(HM0, rel=0.10)
    assert incident["tp"] == pytest.approx(TP, rel=0.05)


def test_the_wall_reflects_and_the_beach_does_not(analysed) -> None:
    end, entry = analysed
    reflection = entry["split"]["reflection_coefficient"]
    if end == "wall":
        assert reflection > 0.9
    else:
        assert reflection < 0.3
