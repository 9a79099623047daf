"""Validation: an irregular sea in a flat flume (issue 16).

Case: tests/data/irregular_flume_long.toml (d = 0.4 m; JONSWAP Hm0 = 0.06 m, Tp = 1.2 s,
gamma 3.3, seed 0, from the absorbing piston; dx = 0.02 m; 130 s, about 120 waves after the
ramp; a three-gauge array 1 L from the paddle), as scripts/irregular_flume.py runs it, which
writes the same runs' page (docs/validation/irregular_flume.md). The summary's wave analysis
of the array (Welch spectra, Mansard & Funke split) gives the incident sea and the
reflection coefficient.

Asked by the issue: in a flat flume, the incident Hm0 and Tp at the array within 10 % and 5 %
of the target; a reflection coefficient above 0.9 in a flume ending in a vertical wall and a
much lower one above a 1:10 beach. The bound for the beach, 0.3: a 1:10 slope under this sea
has an Iribarren number of about 0.6 and laboratory reflection of under 0.1 (Seelig and
Ahrens' 1.1 xi^2 / (5.5 + xi^2) = 0.07); the bound leaves room for the split's own error at
the array's ends of the band.

The flat flume (the case's vertical wall at x = 4 m) is run with modified dynamic walls
("wall_mdbc": walls.kind = "modified_dynamic", the paddle, bed and end wall): at dd011f2,
3,343 s on one thread, incident Hm0 0.0545 m (-9.2 %), Tp 1.186 s (-1.1 %), Kr 0.92. With
the default dynamic walls it loses more of the sea on its way to the array, most of it at the
paddle (the dynamic walls' end-wall damping, measured in the sloshing tank;
docs/validation/standing-wave.md): -12.2 %
(5d3c323), and -11.0 % at dx 0.015, so those runs fail here. The beach (a 1:10 slope from
x = 2.8 m, "beach") is run with the dynamic walls, Kr 0.28 (45f1e8c); its incident Hm0 is
-14.0 %, which this test does not assert (the issue asks it of the flat flume). With
modified walls the beach run stops at its first swash (t = 4.2 s, density error 0.20 in the
thin sheet running up the slope; docs/validation/irregular_flume_runs/beach_mdbc).
"""

from __future__ import annotations

import json

import pytest

import sphflume
from sphflume.studies.pages import irregular_flume

# 56 minutes for the flat flume on one thread of the 2-core VM beside another run (3,343 s),
# 73 for the beach (4,351 s): outside the default run
pytestmark = [pytest.mark.validation, pytest.mark.slow]

HM0, TP = 0.06, 1.2
MIN_WAVES = 100
# the runs of scripts/irregular_flume.py (sphflume.studies.pages.irregular_flume): the flat flume
# ending in its wall, with modified walls;
# the beach with the dynamic walls (with modified ones it stops at its first swash)
FLAT_FLUME, BEACH = "wall_mdbc", "beach"


@pytest.fixture(scope="module")
def analysed(tmp_path_factory, data_dir):
    """The array's entry of the summary's wave analysis of scripts/irregular_flume.py's run
    ``name``, each run made once for the module."""
    entries: dict[str, dict] = {}

    def entry(name: str) -> dict:
        if name not in entries:
            out = tmp_path_factory.mktemp(f"irregular_{name}")
            overrides = irregular_flume.overrides(name)
            case = data_dir / "irregular_flume_long.toml"
            result = sphflume.run(case, out, overrides=overrides, threads=1)
            assert result.summary["status"] == "completed"
            summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
            (entries[name],) = summary["wave_analysis"]
        return entries[name]

    return entry


def test_the_incident_sea_at_one_wavelength_is_the_target(analysed) -> None:
    entry = analysed(FLAT_FLUME)
    assert entry["statistics"]["a1"]["zero_crossing"]["waves"] >= MIN_WAVES
    incident = entry["split"]["incident"]
    assert incident["hm0"] == pytest.approx(HM0, rel=0.10)
    assert incident["tp"] == pytest.approx(TP, rel=0.05)


@pytest.mark.parametrize("name", [FLAT_FLUME, BEACH])
def test_the_wall_reflects_and_the_beach_does_not(analysed, name) -> None:
    reflection = analysed(name)["split"]["reflection_coefficient"]
    if name == FLAT_FLUME:
        assert reflection > 0.9
    else:
        assert reflection < 0.3
