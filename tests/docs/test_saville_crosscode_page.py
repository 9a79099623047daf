"""The Saville page's cross-code and resolution tables regenerate from the kept runs alone."""

from __future__ import annotations

from pathlib import Path

from sphflume.export.crosscode import load_kept, page, resolution_page

VALIDATION = Path(__file__).resolve().parents[2] / "docs" / "validation"


def test_the_tables_regenerate_from_the_kept_runs():
    sphflume = load_kept(VALIDATION / "saville_runs")
    openfoam = load_kept(VALIDATION / "openfoam_runs")
    dualsphysics = load_kept(VALIDATION / "dualsphysics_runs")
    assert len(sphflume) == 12  # 4 configurations x 3 spacings, the shipped solver
    assert page(sphflume, openfoam, dualsphysics) == (
        VALIDATION / "saville_crosscode.md"
    ).read_text(encoding="utf-8")
    assert resolution_page(sphflume, openfoam) == (VALIDATION / "saville_resolution.md").read_text(
        encoding="utf-8"
    )


def test_every_kept_run_names_its_machine():
    for folder in ("saville_runs", "openfoam_runs"):
        for name, run in load_kept(VALIDATION / folder).items():
            assert run["summary"].get("machine"), name
            assert run["summary"].get("wall_time_s"), name
