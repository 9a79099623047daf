"""Initial particle layouts, checked against geometry computed here independently of the code.

The Saville bed, its still-water x range, its water area and its wetted perimeter are written
out from the shape parameters; distances to the walls use a segment distance of this file.
"""

from __future__ import annotations

import copy
import math
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from sphflume.build.setup import build_setup
from sphflume.case.io import read_case, validate_case
from sphflume.case.schema import BeachStructureShape, Flume, PolylineShape
from sphflume.case.templates import TEMPLATES
from sphflume.geometry.lattice import (
    FLUID,
    PADDLE,
    WALL,
    Lattice,
    build_lattice,
    sample_polyline,
    wall_lines,
)
from sphflume.geometry.profile import make_profile

CASES = Path(__file__).resolve().parents[2] / "cases"
SAVILLE = [CASES / "saville" / f"config{n}.toml" for n in (1, 2, 3, 4)]
TIGHT = 1.0 - 1e-9
LATTICE_TOLERANCE = 1e-9  # the clearance the lattice keeps from a wall line, relative to dx
WATER_AREA = {"config1": 49.33125, "config2": 49.33125, "config3": 43.425, "config4": 43.425}


# --------------------------------------------------------------------------------------------
# independent geometry
# --------------------------------------------------------------------------------------------
class Saville:
    """Flat bed, 1:sb beach, 1:ss structure, crest and basin, from the case's parameters."""

    def __init__(self, shape: BeachStructureShape, d: float, wall_top: float):
        self.d, self.ds = d, shape.toe_depth
        self.flat, self.sb, self.ss = shape.flat_length, shape.beach_slope, shape.structure_slope
        self.x_toe = self.flat + (d - self.ds) / self.sb
        self.x_swl = self.x_toe + self.ds / self.ss
        self.crest_z = d + shape.crest_freeboard
        self.x_crest = self.x_toe + (self.crest_z - (d - self.ds)) / self.ss
        self.x_back = self.x_crest + shape.crest_width
        self.basin_z = self.crest_z - shape.basin_depth
        self.x_end = self.x_back + shape.basin_length
        self.wall_top = wall_top

    def bed(self, x: np.ndarray) -> np.ndarray:
        beach = (x - self.flat) * self.sb
        structure = (self.d - self.ds) + (x - self.x_toe) * self.ss
        return np.select(
            [x <= self.flat, x <= self.x_toe, x <= self.x_crest, x <= self.x_back],
            [np.zeros_like(x), beach, structure, np.full_like(x, self.crest_z)],
            default=self.basin_z,
        )

    def water_area(self) -> float:
        rise = self.d - self.ds
        return (
            self.d * self.flat
            + 0.5 * (self.d + self.ds) * rise / self.sb
            + 0.5 * self.ds * self.ds / self.ss
        )

    def wetted_perimeter(self) -> float:
        rise = self.d - self.ds
        return (
            self.d
            + self.flat
            + math.hypot(rise / self.sb, rise)
            + math.hypot(self.ds / self.ss, self.ds)
        )

    def solid_lines(self) -> list[np.ndarray]:
        """Paddle (at rest), bed with structure, end wall."""
        bed = [
            (0.0, 0.0),
            (self.flat, 0.0),
            (self.x_toe, self.d - self.ds),
            (self.x_crest, self.crest_z),
            (self.x_back, self.crest_z),
            (self.x_back, self.basin_z),
            (self.x_end, self.basin_z),
            (self.x_end, self.wall_top),
        ]
        return [np.array([(0.0, self.wall_top), (0.0, 0.0)]), np.array(bed)]


def segment_distance(x: np.ndarray, z: np.ndarray, lines: list[np.ndarray]) -> np.ndarray:
    """Distance of points to the nearest segment of any of the polylines."""
    best = np.full(np.shape(x), np.inf)
    for line in lines:
        for a, b in zip(line[:-1], line[1:], strict=True):
            e = b - a
            length2 = float(e @ e)
            t = ((x - a[0]) * e[0] + (z - a[1]) * e[1]) / length2 if length2 else 0.0
            t = np.clip(t, 0.0, 1.0)
            best = np.minimum(best, np.hypot(x - a[0] - t * e[0], z - a[1] - t * e[1]))
    return best


def min_pair_distance(x: np.ndarray, z: np.ndarray, cell: float) -> float:
    """Smallest distance between two of the points, or inf if none are closer than ``cell``."""
    keys = np.floor(np.column_stack([x, z]) / cell).astype(np.int64)
    buckets: dict[tuple[int, int], list[int]] = defaultdict(list)
    for i, key in enumerate(map(tuple, keys)):
        buckets[key].append(i)
    best = math.inf
    for (i, j), members in buckets.items():
        near = [
            k for di in (-1, 0, 1) for dj in (-1, 0, 1) for k in buckets.get((i + di, j + dj), ())
        ]
        a, b = np.array(members), np.array(near)
        d = np.hypot(x[a, None] - x[None, b], z[a, None] - z[None, b])
        d[a[:, None] == b[None, :]] = np.inf
        best = min(best, float(d.min()))
    return best


def fluid_of(lattice: Lattice) -> tuple[np.ndarray, np.ndarray]:
    on = lattice.kind == FLUID
    return lattice.x[on], lattice.z[on]


def saville_setup(path: Path, *sets: str):
    """A Saville case with the paper's walls: one row of repulsive particles on the lines."""
    setup = build_setup(read_case(path, ['walls.kind="repulsive"', *sets]), str(path))
    shape = setup.case.flume.shape
    return setup, Saville(shape, setup.case.flume.water_depth, setup.profile.wall_top)


def tank(length: float, depth: float, dx: float, **sections: Any):
    data = copy.deepcopy(TEMPLATES["hydrostatic_tank"])
    data["flume"].update(
        water_depth=depth,
        wall_height=1.5 * depth,
        shape={"kind": "polyline", "points": [[0.0, 0.0], [length, 0.0]]},
    )
    data["numerics"]["particle_spacing"] = dx
    data.update(sections)
    return build_setup(validate_case(data))


# --------------------------------------------------------------------------------------------
# fluid particles
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("path", SAVILLE, ids=lambda p: p.stem)
def test_saville_fluid_lies_in_the_water(path: Path) -> None:
    setup, geo = saville_setup(path)
    x, z = fluid_of(setup.lattice)
    assert np.all(z > geo.bed(x))
    assert np.all(z < geo.d)
    assert np.all((x > 0.0) & (x < geo.x_swl))
    assert setup.profile.water_x_range == pytest.approx((0.0, geo.x_swl))


@pytest.mark.parametrize("path", SAVILLE, ids=lambda p: p.stem)
def test_saville_fluid_spacing_and_wall_clearance(path: Path) -> None:
    setup, geo = saville_setup(path)
    dx = setup.dx
    x, z = fluid_of(setup.lattice)
    assert min_pair_distance(x, z, dx) >= dx * TIGHT
    assert segment_distance(x, z, geo.solid_lines()).min() >= 0.5 * dx * TIGHT


@pytest.mark.parametrize("dx", [0.05, 0.1, 0.2])
@pytest.mark.parametrize("path", SAVILLE, ids=lambda p: p.stem)
def test_saville_fluid_volume_matches_the_water_area(path: Path, dx: float) -> None:
    setup, geo = saville_setup(path, f"numerics.particle_spacing={dx}")
    n_fluid = setup.lattice.count["fluid"]
    # ds = 0.75 m for configurations 1 and 2, 1.5 m for 3 and 4
    assert geo.water_area() == pytest.approx(WATER_AREA[path.stem])
    assert abs(n_fluid * dx * dx - geo.water_area()) <= 0.5 * dx * geo.wetted_perimeter()


@pytest.mark.parametrize(
    ("length", "depth", "dx"),
    [(1.0, 1.0, 0.05), (1.0, 1.0, 0.1), (1.0, 1.0, 0.125), (2.0, 0.5, 0.025), (3.0, 1.5, 0.25)],
)
def test_flat_tank_fluid_volume_is_exact(length: float, depth: float, dx: float) -> None:
    setup = tank(length, depth, dx)
    x, z = fluid_of(setup.lattice)
    assert len(x) == round(length / dx) * round(depth / dx)
    assert len(x) * dx * dx == pytest.approx(length * depth, rel=1e-12)
    assert np.all((x > 0.0) & (x < length) & (z > 0.0) & (z < depth))
    lines = [np.array([(0.0, 1.5 * depth), (0.0, 0.0), (length, 0.0), (length, 1.5 * depth)])]
    assert segment_distance(x, z, lines).min() >= 0.5 * dx * TIGHT
    assert min_pair_distance(x, z, dx) >= dx * TIGHT


# --------------------------------------------------------------------------------------------
# wall particles
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("points", [[(0, 0), (1, 0)], [(0, 1), (0, 0), (0.33, 0.1), (2.0, 0.1)]])
@pytest.mark.parametrize("spacing", [0.05, 0.07, 0.3])
def test_sample_polyline_spacing_and_corners(points: list[tuple[float, float]], spacing: float):
    line = np.array(points, dtype=float)
    samples, normals = sample_polyline(line, spacing)
    steps = np.hypot(*np.diff(samples, axis=0).T)
    assert np.all(steps <= spacing * (1 + 1e-9))
    assert np.all(steps > 0.0)
    for corner in line:
        assert np.min(np.hypot(*(samples - corner).T)) < 1e-12
    assert np.allclose(np.hypot(*normals.T), 1.0)
    assert segment_distance(samples[:, 0], samples[:, 1], [line]).max() < 1e-12


def _coverage(lattice: Lattice, kind: int, line: np.ndarray, dx: float) -> float:
    """Largest distance from a point of the line to the nearest layer-0 particle of a kind."""
    on = (lattice.kind == kind) & (lattice.layer == 0)
    px, pz = lattice.x[on], lattice.z[on]
    probes, _ = sample_polyline(line, dx / 20.0)
    d = np.hypot(probes[:, :1] - px[None, :], probes[:, 1:] - pz[None, :])
    return float(d.min(axis=1).max())


@pytest.mark.parametrize("dx", [0.1, 0.25])
@pytest.mark.parametrize("path", SAVILLE[::3], ids=lambda p: p.stem)
def test_wall_particles_cover_the_lines_at_most_dx_apart(path: Path, dx: float) -> None:
    setup, geo = saville_setup(path, f"numerics.particle_spacing={dx}")
    paddle, bed = geo.solid_lines()
    travel = -float(setup.lattice.x.min())
    assert travel > 0.0  # the bed extends behind a moving paddle
    fixed = np.vstack([[(-travel, 0.0)], bed])
    assert _coverage(setup.lattice, WALL, fixed, dx) <= 0.5 * dx * (1 + 1e-9)
    assert _coverage(setup.lattice, PADDLE, paddle, dx) <= 0.5 * dx * (1 + 1e-9)
    walls = setup.lattice.kind != FLUID
    on_line = segment_distance(setup.lattice.x[walls], setup.lattice.z[walls], [fixed, paddle])
    assert on_line.max() < 1e-9


def test_tank_wall_particles_cover_the_tank() -> None:
    setup = tank(1.0, 1.0, 0.07, walls={"kind": "repulsive"})
    line = np.array([(0.0, 1.5), (0.0, 0.0), (1.0, 0.0), (1.0, 1.5)])
    assert _coverage(setup.lattice, WALL, line, 0.07) <= 0.5 * 0.07 * (1 + 1e-9)
    assert setup.lattice.count["paddle"] == 0


@pytest.mark.parametrize(("ratio", "layers"), [(1.0, 2), (1.3, 3), (2.0, 4), (2.2, 5), (2.5, 5)])
def test_dynamic_walls_cover_the_kernel_support(ratio: float, layers: int) -> None:
    assert layers == math.ceil(2.0 * ratio - 1e-12)
    _check_dynamic_layers(ratio, layers)


def test_dynamic_walls_when_2h_is_a_whole_number_of_dx() -> None:
    _check_dynamic_layers(1.5, 3)


def _check_dynamic_layers(ratio: float, layers: int) -> None:
    dx = 0.05
    setup = tank(
        1.0,
        1.0,
        dx,
        walls={"kind": "dynamic"},
        numerics={"particle_spacing": dx, "smoothing_ratio": ratio},
    )
    lattice = setup.lattice
    assert setup.h == pytest.approx(ratio * dx)
    walls = lattice.kind == WALL
    assert sorted(set(lattice.layer[walls].tolist())) == list(range(layers))
    per_layer = [int(np.count_nonzero(walls & (lattice.layer == k))) for k in range(layers)]
    assert len(set(per_layer)) == 1
    # every layer stands outside the water (the first on the wall or at most dx/2 behind it),
    # each one dx further out than the one before
    x, z = lattice.x[walls], lattice.z[walls]
    tol = 1e-9 * dx
    assert np.all((x <= tol) | (x >= 1.0 - tol) | (z <= tol))
    lines = [np.array([(0.0, 1.5), (0.0, 0.0), (1.0, 0.0), (1.0, 1.5)])]
    depth = segment_distance(x, z, lines)
    set_back = float(depth[lattice.layer[walls] == 0].min())
    assert 0.0 <= set_back <= 0.5 * dx + tol
    for k in range(layers):
        assert depth[lattice.layer[walls] == k] == pytest.approx(set_back + k * dx, abs=tol)
    fx, fz = fluid_of(lattice)
    assert np.all((fx > 0.0) & (fx < 1.0) & (fz > 0.0))


def test_explicit_dynamic_wall_layers_and_repulsive_single_layer() -> None:
    setup = tank(1.0, 1.0, 0.05, walls={"kind": "dynamic", "layers": 2})
    assert sorted(set(setup.lattice.layer[setup.lattice.kind == WALL].tolist())) == [0, 1]
    setup = tank(1.0, 1.0, 0.05, walls={"kind": "repulsive"})
    assert set(setup.lattice.layer[setup.lattice.kind == WALL].tolist()) == {0}


# --------------------------------------------------------------------------------------------
# the moving paddle
# --------------------------------------------------------------------------------------------
def test_paddle_particles_only_with_a_wavemaker() -> None:
    moving, _ = saville_setup(SAVILLE[0], "numerics.particle_spacing=0.1")
    paddle = moving.lattice.kind == PADDLE
    assert moving.lattice.count["paddle"] > 0
    assert np.allclose(moving.lattice.x[paddle], 0.0)
    z = np.sort(moving.lattice.z[paddle])
    assert z[0] == pytest.approx(0.0) and z[-1] == pytest.approx(moving.profile.wall_top)
    assert np.all(np.diff(z) <= 0.1 * (1 + 1e-9))

    still, _ = saville_setup(SAVILLE[0], "numerics.particle_spacing=0.1", 'wavemaker={kind="none"}')
    assert still.lattice.count["paddle"] == 0
    assert np.all(still.lattice.kind != PADDLE)
    assert still.lattice.x.min() == pytest.approx(0.0)  # no bed behind a fixed paddle
    assert still.lattice.count["fluid"] == moving.lattice.count["fluid"]

    flexible = build_setup(
        read_case(CASES / "lnec_seawall.toml", ["numerics.particle_spacing=0.1"])
    )
    assert flexible.lattice.count["paddle"] > 0
    for path in ("hydrostatic_tank.toml", "dam_break.toml"):
        assert build_setup(read_case(CASES / path)).lattice.count["paddle"] == 0


def test_wall_lines_split_off_the_paddle_only_when_it_moves() -> None:
    profile = make_profile(
        Flume(
            water_depth=1.0,
            wall_height=2.0,
            shape=PolylineShape(kind="polyline", points=[(0.0, 0.0), (3.0, 0.0)]),
        )
    )
    fixed = wall_lines(profile, moving_paddle=False, paddle_travel=0.0)
    assert [line.kind for line in fixed] == [WALL]
    moving = wall_lines(profile, moving_paddle=True, paddle_travel=0.4)
    assert sorted(line.kind for line in moving) == [WALL, PADDLE]
    bed = next(line for line in moving if line.kind == WALL)
    assert bed.points[0].tolist() == [-0.4, 0.0]


# --------------------------------------------------------------------------------------------
# random flumes
# --------------------------------------------------------------------------------------------
@st.composite
def beach_flumes(draw: st.DrawFn) -> tuple[Flume, float]:
    d = draw(st.floats(0.5, 3.0))
    shape = BeachStructureShape(
        kind="beach_structure",
        flat_length=draw(st.floats(0.1, 3.0)),
        beach_slope=draw(st.floats(0.05, 1.0)),
        toe_depth=draw(st.floats(0.0, 1.0)) * d,
        structure_slope=draw(st.floats(0.2, 3.0)),
        crest_freeboard=draw(st.floats(0.05, 1.0)),
        crest_width=draw(st.floats(0.1, 1.0)),
        basin_length=draw(st.floats(0.1, 2.0)),
        basin_depth=draw(st.floats(0.1, 2.0)),
    )
    dx = d / draw(st.integers(4, 15))
    return Flume(water_depth=d, shape=shape), dx


GENTLE_COARSE_BEACH = (  # hypothesis's counterexample to the area bound without the scatter
    Flume(
        water_depth=1.0,
        shape=BeachStructureShape(
            kind="beach_structure",
            flat_length=0.625,
            beach_slope=0.0625,
            toe_depth=0.125,
            structure_slope=1.0,
            crest_freeboard=1.0,
            crest_width=1.0,
            basin_length=1.0,
            basin_depth=1.0,
        ),
    ),
    0.25,
)


@settings(max_examples=40, deadline=None)
@given(flume_dx=beach_flumes(), moving=st.booleans())
@example(flume_dx=GENTLE_COARSE_BEACH, moving=False)
def test_random_beach_flumes(flume_dx: tuple[Flume, float], moving: bool) -> None:
    flume, dx = flume_dx
    profile = make_profile(flume)
    geo = Saville(flume.shape, flume.water_depth, profile.wall_top)
    lattice = build_lattice(profile, dx, moving_paddle=moving, paddle_travel=0.3 if moving else 0)
    x, z = fluid_of(lattice)
    assert len(x) > 0
    assert np.all(z > geo.bed(x) - 1e-12)
    assert np.all((z < geo.d) & (x > 0.0) & (x < geo.x_swl + 1e-12))
    assert segment_distance(x, z, geo.solid_lines()).min() >= 0.5 * dx * TIGHT
    assert min_pair_distance(x, z, dx) >= dx * TIGHT
    # the particles keep 0.5 dx from the walls, so they miss a band that deep along the
    # wetted perimeter on average; over a slope each column's lowest row falls anywhere in
    # a dx step above that band, so the columns add up to a dx^2 / sqrt(12) scatter each
    # (3 standard deviations allowed; hypothesis found a 1:16 beach at dx = d / 4 where the
    # mean alone was exceeded by 1.5 %)
    columns = geo.x_swl / dx
    scatter = 3.0 * dx * dx * math.sqrt(columns / 12.0)
    lost = abs(len(x) * dx * dx - geo.water_area())
    assert lost <= 0.5 * dx * geo.wetted_perimeter() + scatter
    assert (lattice.count["paddle"] > 0) == moving


@st.composite
def polyline_flumes(draw: st.DrawFn) -> tuple[Flume, float]:
    n = draw(st.integers(2, 6))
    steps = draw(st.lists(st.floats(0.0, 1.5), min_size=n - 1, max_size=n - 1))
    xs = np.concatenate([[0.0], np.cumsum(steps)])
    zs = draw(st.lists(st.floats(-0.5, 1.5), min_size=n, max_size=n))
    xs[-1] = max(xs[-1], 0.5)
    points = [(float(a), float(b)) for a, b in zip(xs, zs, strict=True)]
    d = draw(st.floats(0.3, 1.5))
    try:
        shape = PolylineShape(kind="polyline", points=points)
    except ValidationError:  # a repeated point or a fold: refused, so not a flume
        assume(False)
    return Flume(water_depth=d, wall_height=3.0, shape=shape), d / draw(st.integers(4, 10))


def polyline_bed(points: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Highest solid z at x over the segments whose x range holds it."""
    level = np.full(x.shape, -np.inf)
    for (x0, z0), (x1, z1) in zip(points[:-1], points[1:], strict=True):
        on = (x >= x0) & (x <= x1)
        # only over the segment: far from a nearly vertical one the slope form overflows
        z = max(z0, z1) if x1 == x0 else z0 + (z1 - z0) * ((x[on] - x0) / (x1 - x0))
        level[on] = np.maximum(level[on], z)
    return level


@settings(max_examples=40, deadline=None)
@given(flume_dx=polyline_flumes())
def test_random_polyline_flumes(flume_dx: tuple[Flume, float]) -> None:
    flume, dx = flume_dx
    profile = make_profile(flume)
    points = np.array(flume.shape.points)
    swl = points[0, 1] + flume.water_depth
    lattice = build_lattice(profile, dx, moving_paddle=False)
    x, z = fluid_of(lattice)
    assert np.all(z > polyline_bed(points, x))
    assert np.all((z < swl) & (x > points[0, 0]) & (x < points[-1, 0]))
    top = profile.wall_top
    outline = np.vstack([[(points[0, 0], top)], points, [(points[-1, 0], top)]])
    if len(x):
        assert segment_distance(x, z, [outline]).min() >= 0.5 * dx - LATTICE_TOLERANCE * dx
        assert min_pair_distance(x, z, dx) >= dx * TIGHT
        x_lo, x_hi = profile.water_x_range
        assert np.all((x > x_lo) & (x < x_hi))


@pytest.mark.parametrize("dx", [0.1, 0.075, 0.05])
@pytest.mark.parametrize("walls", ["dynamic", "repulsive"])
def test_saville_crest_and_still_water_are_where_the_case_puts_them(dx: float, walls: str) -> None:
    """Issue 13: the freeboard the fluid sees is the case's Rc. A particle stands for the
    dx x dx square around it, so the fluid's surface is its top row + dx/2 and a dynamic wall's
    surface its outer layer + dx/2; a repulsive wall's surface is its particle line."""
    import sphflume

    case = Path(__file__).resolve().parents[2] / "cases" / "saville" / "config1.toml"
    setup = sphflume.setup(
        case, overrides=[f"numerics.particle_spacing={dx}", f'walls={{kind="{walls}"}}']
    )
    lattice, profile = setup.lattice, setup.profile
    x_crest = profile.crest_x
    crest = (
        (lattice.kind == 1)
        & (lattice.layer == 0)
        & (lattice.x > x_crest + dx)
        & (lattice.x < x_crest + 1.0 - dx)
    )
    owned = 0.5 * dx if walls == "dynamic" else 0.0
    assert np.count_nonzero(crest) >= 5
    np.testing.assert_allclose(lattice.z[crest] + owned, 3.0 + 0.5, atol=dx / 10)
    fluid = lattice.kind == 0
    assert lattice.z[fluid].max() + 0.5 * dx == pytest.approx(3.0, abs=dx / 10)
