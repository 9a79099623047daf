"""End to end: Saville's configuration 1 at dx = 0.1 m runs with every output and a non-zero
mean overtopping (about 4 minutes on 2 threads; marked slow, outside the default run).

Not a validation of Q* itself: no laboratory value is cited (cases/saville/VALIDATION.md has the
resolution study); the run's Q* is only checked against EurOtop 2018 within a factor of 2.
"""

from __future__ import annotations

import pytest

import sphflume

pytestmark = [pytest.mark.validation, pytest.mark.slow]


def test_config1_at_dx_0p1_gives_all_outputs_and_a_mean_discharge(tmp_path, cases_dir) -> None:
    result = sphflume.run(
        cases_dir / "saville" / "config1.toml",
        tmp_path,
        overrides=["numerics.particle_spacing=0.1"],
    )
    summary = result.summary
    assert summary["status"] == "completed"
    assert summary["balance"]["particles_lost"] == 0
    for name in ("gauges.csv", "overtopping.csv", "particles.pvd", "summary.json"):
        assert (tmp_path / name).exists()
    header = (tmp_path / "gauges.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["t", "offshore", "toe"]
    overtopping = summary["overtopping"]
    assert overtopping["q_star"] is not None and overtopping["q_star"] > 0.0
    assert overtopping["window"]["t_end_s"] > overtopping["window"]["t_start_s"]
    assert 0.5 < overtopping["q_star"] / overtopping["eurotop_2018_q_star"] < 2.0
