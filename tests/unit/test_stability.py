"""The stability monitor's checks, each on a state made to fail it, and the checkpoint file."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import sphflume
from sphflume.build.model import make_model
from sphflume.build.scene import domain_box
from sphflume.geometry.lattice import FLUID, RETIRED
from sphflume.simulation.checkpoint import (
    Checkpoint,
    ResumeError,
    incompatible_keys,
    read_checkpoint,
    write_checkpoint,
)
from sphflume.simulation.stability import Unstable, make_monitor


@pytest.fixture
def tank(cases_dir):
    setup = sphflume.setup(cases_dir / "hydrostatic_tank.toml")
    model = make_model(setup)
    monitor = make_monitor(setup, domain_box(setup))
    monitor.record_start(model)
    return setup, model, monitor


def fluid_index(model, k: int = 0) -> int:
    return int(np.flatnonzero(model.particles.kind == FLUID)[k])


def failed_check(model, monitor) -> tuple[str, tuple[int, ...]]:
    with pytest.raises(Unstable) as caught:
        monitor.check(model, 1.0)
    return caught.value.diagnosis.check, caught.value.diagnosis.ids


def test_a_tank_at_rest_passes_every_check(tank) -> None:
    _, model, monitor = tank
    monitor.check(model, 0.0)
    assert monitor.summary()["largest_density_error"] < 0.01
    assert monitor.summary()["largest_energy_growth"] == 0.0


def test_non_finite_velocity_is_named_with_its_particle(tank) -> None:
    _, model, monitor = tank
    i = fluid_index(model, 7)
    model.particles.u[i] = math.nan
    check, ids = failed_check(model, monitor)
    assert check == "non-finite values" and ids[0] == model.ids[i]


def test_density_beyond_the_limit(tank) -> None:
    _, model, monitor = tank
    i = fluid_index(model, 3)
    model.particles.rho[i] = 1.25 * model.physics.eos.rho0
    check, ids = failed_check(model, monitor)
    assert check == "density blow-up" and ids[0] == model.ids[i]


def test_a_particle_in_the_bed_is_a_leak(tank) -> None:
    setup, model, monitor = tank
    i = fluid_index(model, 0)
    model.particles.z[i] = -2.0 * setup.dx
    check, ids = failed_check(model, monitor)
    assert check == "fluid entered a solid" and ids[0] == model.ids[i]


def test_a_particle_through_the_end_wall_is_a_leak(tank) -> None:
    setup, model, monitor = tank
    i = fluid_index(model, 5)
    model.particles.x[i] = setup.profile.x_end + 1.5 * setup.dx
    assert failed_check(model, monitor)[0] == "fluid entered a solid"


def test_a_particle_above_the_domain_has_left_it(tank) -> None:
    _, model, monitor = tank
    i = fluid_index(model, 9)
    model.particles.z[i] = monitor.scene.box[3] + 1.0
    check, ids = failed_check(model, monitor)
    assert check == "particles left the domain" and ids[0] == model.ids[i]


def test_a_few_lost_particles_are_tolerated_up_to_the_fraction(tank) -> None:
    setup, model, monitor = tank
    fluid = int(np.count_nonzero(model.particles.kind == FLUID))
    monitor.settings = setup.case.stability.model_copy(update={"lost_fraction_limit": 2 / fluid})
    for k in range(2):
        model.particles.z[fluid_index(model, k)] = monitor.scene.box[3] + 1.0
    monitor.check(model, 1.0)
    model.particles.z[fluid_index(model, 2)] = monitor.scene.box[3] + 1.0
    assert failed_check(model, monitor)[0] == "particles left the domain"


def test_fluid_that_left_the_domain_is_retired_parked_and_still_counted_lost(tank) -> None:
    setup, model, monitor = tank
    fluid = int(np.count_nonzero(model.particles.kind == FLUID))
    monitor.settings = setup.case.stability.model_copy(update={"lost_fraction_limit": 1 / fluid})
    i = fluid_index(model, 4)
    escaped = model.ids[i]
    model.particles.z[i] = monitor.scene.box[2] - 50.0  # fallen through the bed
    model.particles.w[i] = -30.0
    model.reorder()  # every REORDER_INTERVAL steps
    j = int(np.flatnonzero(model.ids == escaped)[0])
    p = model.particles
    assert p.kind[j] == RETIRED and p.u[j] == 0.0 and p.w[j] == 0.0
    x_min, x_max, z_min, _ = monitor.scene.box
    assert x_min <= p.x[j] <= x_max and p.z[j] <= z_min - model.radius  # out of everyone's reach
    monitor.check(model, 1.0)  # one lost particle is within the limit
    model.particles.z[fluid_index(model, 0)] = monitor.scene.box[3] + 1.0
    assert failed_check(model, monitor)[0] == "particles left the domain"


def test_a_retired_particle_stays_where_it_was_parked(tank) -> None:
    _, model, monitor = tank
    i = fluid_index(model, 2)
    model.particles.x[i] = monitor.scene.box[1] + 3.0
    model.reorder()
    j = int(np.flatnonzero(model.particles.kind == RETIRED)[0])
    parked = (model.particles.x[j], model.particles.z[j], 0.0, 0.0)
    builds = model.neighbours.builds
    for _ in range(3):
        model.advance(0.0, model.rates_and_timestep(0.0))
    p = model.particles
    assert (p.x[j], p.z[j], p.u[j], p.w[j]) == parked
    assert model.neighbours.builds - builds <= 1


def test_energy_growing_in_a_closed_tank(tank) -> None:
    _, model, monitor = tank
    fluid = model.particles.kind == FLUID
    depth = monitor.scene.depth
    # kinetic energy 0.1 M g D: beyond the default limit of 0.05
    model.particles.u[fluid] = math.sqrt(2 * 0.1 * monitor.scene.g * depth)
    assert failed_check(model, monitor)[0] == "energy growth in a closed tank"
    assert monitor.largest_energy_growth == pytest.approx(0.1, rel=1e-6)


def test_time_step_below_the_floor(tank) -> None:
    setup, _, monitor = tank
    monitor.check_timestep(setup.dt_estimate, 0.0, 0)
    with pytest.raises(Unstable, match="time step collapse"):
        monitor.check_timestep(0.5 * monitor.dt_floor, 0.2, 10)
    with pytest.raises(Unstable, match="non-finite time step"):
        monitor.check_timestep(math.nan, 0.2, 10)


def test_the_diagnosis_says_what_to_change(tank) -> None:
    _, model, monitor = tank
    model.particles.rho[fluid_index(model)] = 2.0 * model.physics.eos.rho0
    with pytest.raises(Unstable) as caught:
        monitor.check(model, 1.5)
    message = str(caught.value)
    assert "t = 1.5 s" in message and "Try:" in message
    assert "fluid.sound_speed_coefficient" in message and "particles #" in message


def _monitor_of(cases_dir, *overrides: str):
    setup = sphflume.setup(cases_dir / "hydrostatic_tank.toml", list(overrides))
    model = make_model(setup)
    return model, make_monitor(setup, domain_box(setup))


def test_a_too_soft_fluid_fails_before_the_first_step_as_what_it_is(cases_dir) -> None:
    """c0 = sqrt(gH): the hydrostatic compression (1 + 7)^(1/7) - 1 = 0.35 is there at t = 0;
    it is named as such, with fluid particles, and the advice is the sound speed alone."""
    model, monitor = _monitor_of(cases_dir, "fluid.sound_speed_coefficient=1")
    with pytest.raises(Unstable) as caught:
        monitor.check_start(model)
    diagnosis = caught.value.diagnosis
    assert diagnosis.check == "initial density beyond the limit" and diagnosis.step == 0
    assert "compresses the water at the deepest bed by" in diagnosis.detail
    assert "0.346" in diagnosis.detail
    assert set(diagnosis.kinds) == {"fluid"}
    assert "fluid.sound_speed_coefficient (now 1" in diagnosis.advice
    assert "density treatment" not in diagnosis.advice and "cfl" not in diagnosis.advice
    model, monitor = _monitor_of(cases_dir)
    monitor.check_start(model)  # the shipped tank starts within the limit


def test_a_run_that_starts_beyond_the_limit_stops_at_step_0_with_its_snapshot(
    tmp_path, cases_dir
) -> None:
    result = sphflume.run(
        cases_dir / "hydrostatic_tank.toml",
        tmp_path / "run",
        overrides=["fluid.sound_speed_coefficient=1"],
        threads=1,
    )
    summary = result.summary
    assert summary["status"] == "unstable" and summary["steps"] == 0
    assert summary["stability"]["diagnosis"]["check"] == "initial density beyond the limit"
    assert (tmp_path / "run" / "snapshots" / "particles_000000.vtu").exists()


@pytest.mark.parametrize(
    ("overrides", "suggested", "not_suggested"),
    [
        ([], [], ["density treatment", "delta-SPH"]),  # the tank has delta-SPH already
        (['numerics.density_treatment={kind="none"}'], ["a density treatment"], []),
        (['numerics.density_treatment={kind="shepard"}'], ["delta-SPH"], ["a density treatment"]),
        (['numerics.density_treatment={kind="mls"}'], ["delta-SPH"], ["a density treatment"]),
    ],
)
def test_density_advice_fits_the_case(cases_dir, overrides, suggested, not_suggested) -> None:
    model, monitor = _monitor_of(cases_dir, *overrides)
    model.particles.rho[fluid_index(model)] = 2.0 * model.physics.eos.rho0
    with pytest.raises(Unstable) as caught:
        monitor.check(model, 1.0)
    advice = caught.value.diagnosis.advice
    assert "fluid.sound_speed_coefficient (now 20)" in advice
    assert all(text in advice for text in suggested), advice
    assert not any(text in advice for text in not_suggested), advice
    assert caught.value.diagnosis.kinds[0] == "fluid"


def test_viscosity_advice_fits_the_case(cases_dir) -> None:
    monitors = {
        kind: _monitor_of(cases_dir, f"viscosity={value}")[1]
        for kind, value in (
            ("artificial", '{kind="artificial",alpha=0.05}'),
            ("none", '{kind="none"}'),
            ("laminar", '{kind="laminar"}'),
        )
    }
    assert monitors["artificial"]._advice_viscosity() == "a larger viscosity.alpha (now 0.05)"
    assert monitors["none"]._advice_viscosity() == "viscosity (viscosity.kind)"
    assert "artificial viscosity" in monitors["laminar"]._advice_viscosity()


def test_checkpoint_round_trip(tmp_path) -> None:
    saved = Checkpoint(
        t=0.125,
        steps=300,
        force_evaluations=601,
        wall_time_s=12.5,
        resumes=1,
        fluid_mass0=10.0,
        case={"run": {"duration": 1.0}, "numerics": {"cfl": 0.2}},
        particles={"x": np.linspace(0, 1, 5), "kind": np.array([0, 1, 2, 0, 0], np.int8)},
        recorder={"landward": np.array([True, False]), "volume": 0.5},
        monitor={"energy0": 3.0},
    )
    write_checkpoint(tmp_path / "c.h5", saved)
    back = read_checkpoint(tmp_path / "c.h5")
    assert (back.t, back.steps, back.force_evaluations, back.resumes) == (0.125, 300, 601, 1)
    assert back.case == saved.case
    np.testing.assert_array_equal(back.particles["x"], saved.particles["x"])
    assert back.particles["kind"].dtype == np.int8
    assert back.recorder["volume"] == 0.5 and back.recorder["landward"].tolist() == [True, False]


def test_a_missing_or_foreign_file_is_not_a_checkpoint(tmp_path) -> None:
    with pytest.raises(ResumeError, match="does not exist"):
        read_checkpoint(tmp_path / "none.h5")
    (tmp_path / "junk.h5").write_text("not hdf5")
    with pytest.raises(ResumeError, match="not a readable"):
        read_checkpoint(tmp_path / "junk.h5")


def test_a_resume_may_change_duration_outputs_and_cfl_only() -> None:
    saved = {"run": {"duration": 1.0}, "numerics": {"cfl": 0.2, "kernel": "wendland_c2"}}
    longer = {"run": {"duration": 5.0}, "numerics": {"cfl": 0.1, "kernel": "wendland_c2"}}
    assert incompatible_keys(saved, longer) == []
    other = {"run": {"duration": 1.0}, "numerics": {"cfl": 0.2, "kernel": "quadratic"}}
    assert incompatible_keys(saved, other) == ["numerics.kernel"]


def test_a_key_added_since_a_run_was_saved_is_no_difference_at_its_default(cases_dir) -> None:
    """Runs saved before basin_drains, absorption or checkpoint_wall_interval existed are the
    same case as today's reading of the file (batch skipped them as 'a different case')."""
    from sphflume.case.io import case_to_dict, read_case

    given = case_to_dict(read_case(cases_dir / "saville" / "config1.toml"))
    saved = json.loads(json.dumps(given))
    del saved["flume"]["shape"]["basin_drains"], saved["output"]["checkpoint_wall_interval"]
    assert incompatible_keys(saved, given) == []
    saved["flume"]["shape"]["basin_drains"] = True
    assert incompatible_keys(saved, given) == ["flume.shape.basin_drains"]


def test_a_run_saved_before_absorption_was_the_default_did_not_absorb(cases_dir) -> None:
    """A piston saved without wavemaker.absorption (before it existed) ran without absorbing:
    it is that case, not today's default, and a resume with today's file is refused."""
    from sphflume.case.io import case_to_dict, read_case, validate_saved_case

    given = case_to_dict(read_case(cases_dir / "saville" / "config1.toml"))
    assert given["wavemaker"]["absorption"] == "active"  # the default
    saved = json.loads(json.dumps(given))
    del saved["wavemaker"]["absorption"]
    assert validate_saved_case(saved).wavemaker.absorption == "none"
    assert incompatible_keys(saved, given) == ["wavemaker.absorption"]
    off = case_to_dict(read_case(cases_dir / "saville" / "config1.toml", OFF))
    assert incompatible_keys(saved, off) == []


OFF = ['wavemaker.absorption="none"']


def test_a_draining_basin_removes_and_counts_the_water_in_it(cases_dir) -> None:
    """Fluid moved into the basin (beyond the crest, 2h below it) is removed at the next
    re-sort, its volume counted; the overtopping line keeps it counted; a checkpoint keeps the
    count; without the option nothing is removed."""
    from sphflume.probes.overtopping import OvertoppingLine

    overrides = ["numerics.particle_spacing=0.1", "flume.shape.basin_drains=true"]
    setup = sphflume.setup(cases_dir / "saville" / "config1.toml", overrides)
    x_from, z_below = setup.drain_zone
    model = make_model(setup)
    p = model.particles
    line = OvertoppingLine(setup.overtopping_x, model.ids, p.x, p.kind)
    fluid = np.flatnonzero(p.kind == FLUID)
    moved = fluid[:7]
    p.x[moved] = x_from + 0.5
    p.z[moved] = z_below - 0.3
    p.x[fluid[7]], p.z[fluid[7]] = x_from - 0.1, z_below - 0.3  # on the crest's side: stays
    volume = float(np.sum(p.m[moved] / p.rho[moved]))
    overtopped = volume + float(p.m[fluid[7]] / p.rho[fluid[7]])  # all eight crossed the line
    assert line.sample(model.ids, p.x, p.kind, p.m, p.rho) == pytest.approx(overtopped)
    n = p.x.size
    moved_ids = set(model.ids[moved].tolist())
    model.reorder()
    assert model.particles.x.size == n - 7 and not moved_ids & set(model.ids.tolist())
    assert model.drained_particles == 7 and model.drained_volume == pytest.approx(volume)
    q = model.particles
    assert line.sample(model.ids, q.x, q.kind, q.m, q.rho) == pytest.approx(overtopped)
    restored = make_model(setup)
    restored.restore(model.state(), model.steps, model.force_evaluations)
    assert restored.drained_particles == 7 and restored.drained_volume == model.drained_volume
    plain = make_model(sphflume.setup(cases_dir / "saville" / "config1.toml", overrides[:1]))
    assert plain.drain_zone is None
    plain.particles.x[moved], plain.particles.z[moved] = x_from + 0.5, z_below - 0.3
    plain.reorder()
    assert plain.particles.x.size == n and plain.drained_particles == 0


def test_a_returning_basin_puts_the_drained_water_back_on_the_surface(cases_dir) -> None:
    """With basin_returns each drained particle comes back under its own id, mass and density
    dx above the surface of a column of the return zone (columns taken in turn); the
    overtopping line is told it is seaward again, so the overtopped volume is unchanged; a
    checkpoint keeps the counts. Refused without basin_drains."""
    from sphflume.case.io import CaseError
    from sphflume.probes.overtopping import OvertoppingLine

    config = cases_dir / "saville" / "config1.toml"
    overrides = [
        "numerics.particle_spacing=0.1",
        "flume.shape.basin_drains=true",
        "flume.shape.basin_returns=true",
    ]
    setup = sphflume.setup(config, overrides)
    x_from, z_below = setup.drain_zone
    zone_from, zone_to = setup.return_zone
    assert setup.profile.x_start < zone_from < zone_to < setup.profile.crest_x
    model = make_model(setup)
    p = model.particles
    line = OvertoppingLine(setup.overtopping_x, model.ids, p.x, p.kind)
    fluid = np.flatnonzero(p.kind == FLUID)
    moved = fluid[:3]
    p.x[moved], p.z[moved] = x_from + 0.5, z_below - 0.3
    overtopped = line.sample(model.ids, p.x, p.kind, p.m, p.rho)
    surface = float(p.z[fluid].max())
    n, mass = p.x.size, float(p.m[fluid].sum())
    moved_ids = set(model.ids[moved].tolist())
    model.reorder()
    q = model.particles
    assert q.x.size == n and float(q.m[q.kind == FLUID].sum()) == pytest.approx(mass)
    back = np.isin(model.ids, list(moved_ids))
    assert back.sum() == 3 and np.all(q.kind[back] == FLUID)
    assert np.all((q.x[back] > zone_from) & (q.x[back] < zone_to))
    assert len(set(np.round(q.x[back], 6))) == 3  # three columns, in turn
    assert np.all(np.abs(q.z[back] - (surface + setup.dx)) < 1e-9)
    assert model.returned_particles == 3 and model.returned_volume == pytest.approx(
        model.drained_volume
    )
    line.landward[model.reused_ids] = False  # what Simulation.step does after a re-sort
    assert line.sample(model.ids, q.x, q.kind, q.m, q.rho) == pytest.approx(overtopped)
    restored = make_model(setup)
    restored.restore(model.state(), model.steps, model.force_evaluations)
    assert (restored.returned_particles, restored.return_column) == (3, 3)
    with pytest.raises(CaseError, match="basin_returns needs basin_drains"):
        sphflume.setup(config, [overrides[0], overrides[2]])


RETURNING = [
    "numerics.particle_spacing=0.1",
    "flume.shape.basin_drains=true",
    "flume.shape.basin_returns=true",
]


def test_returned_particles_given_one_column_are_stacked(cases_dir) -> None:
    setup = sphflume.setup(cases_dir / "saville" / "config1.toml", RETURNING)
    model = make_model(setup)
    zone_from, _ = setup.return_zone
    model.return_zone = (zone_from, zone_from + 1.5 * setup.dx)  # room for one column
    p = model.particles
    x_from, z_below = setup.drain_zone
    moved = np.flatnonzero(p.kind == FLUID)[:3]
    p.x[moved], p.z[moved] = x_from + 0.5, z_below - 0.3
    ids = model.ids[moved].copy()
    model.reorder()
    q = model.particles
    z = np.sort(q.z[np.isin(model.ids, ids)])
    assert np.allclose(np.diff(z), setup.dx)  # dx apart, none on another


def test_a_returned_particle_keeps_dx_from_a_higher_neighbour_column(cases_dir) -> None:
    """On a sloping surface the top of a neighbour column within dx of the slot's centre line
    can stand higher than the slot's own: the particle goes dx above that one, so that it is
    no closer than dx to any particle (closer, it would carry a density its packing does not
    have, and continuity keeps the offset)."""
    setup = sphflume.setup(cases_dir / "saville" / "config1.toml", RETURNING)
    model = make_model(setup)
    dx = setup.dx
    zone_from, _ = setup.return_zone
    x0 = zone_from + 0.5 * dx  # the first slot's centre line
    p = model.particles
    fluid = np.flatnonzero(p.kind == FLUID)
    top = float(p.z[fluid].max())
    beside = fluid[np.argmin(np.abs(p.x[fluid] - (x0 + 0.7 * dx)) + np.abs(p.z[fluid] - top))]
    p.x[beside], p.z[beside] = x0 + 0.7 * dx, top + 0.8 * dx  # a higher neighbour top
    x_from, z_below = setup.drain_zone
    moved = fluid[-1:]
    p.x[moved], p.z[moved] = x_from + 0.5, z_below - 0.3
    returned_id = model.ids[moved][0]
    model.reorder()
    q = model.particles
    k = int(np.flatnonzero(model.ids == returned_id)[-1])
    others = np.flatnonzero(np.arange(q.x.size) != k)
    distance = np.hypot(q.x[others] - q.x[k], q.z[others] - q.z[k]).min()
    assert q.z[k] == pytest.approx(top + 1.8 * dx)
    assert distance >= dx * (1.0 - 1e-9)
