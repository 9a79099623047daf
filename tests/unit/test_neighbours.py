"""Tests of the cell-linked-list neighbour search against brute force."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphflume.sph.cells import CellGrid, cell_indices, cell_order, make_cell_grid
from sphflume.sph.neighbours import SearchScratch, build_neighbour_list
from tests import naive

REPO_ROOT = Path(__file__).resolve().parents[2]


def assert_matches_brute_force(
    grid: CellGrid, x: np.ndarray, z: np.ndarray, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """The CSR list is well formed and, as sets per particle, equals the O(N^2) search."""
    start, index = build_neighbour_list(grid, x, z, radius)
    n = x.size
    assert start.shape == (n + 1,) and start.dtype == np.int64
    assert index.dtype == np.int32
    assert start[0] == 0 and start[-1] == index.size
    assert np.all(np.diff(start) >= 0)
    rows = [index[start[i] : start[i + 1]] for i in range(n)]
    assert all(np.unique(row).size == row.size for row in rows), "a neighbour listed twice"
    assert naive.csr_to_sets(start, index) == naive.brute_force_neighbours(x, z, radius)
    return start, index


def lattice(nx: int, nz: int, spacing: float, x0: float = 0.0, z0: float = 0.0):
    xg, zg = np.meshgrid(x0 + spacing * np.arange(nx), z0 + spacing * np.arange(nz), indexing="ij")
    return xg.ravel().copy(), zg.ravel().copy()


# ---------------------------------------------------------------------------------------------
# grid


def test_make_cell_grid_adds_a_margin_of_one_cell() -> None:
    grid = make_cell_grid(0.0, 10.0, -1.0, 2.0, 0.5)
    assert grid.x_min == -0.5 and grid.z_min == -1.5 and grid.cell_size == 0.5
    assert isinstance(grid.n_x, int) and isinstance(grid.n_z, int)
    # the box corners lie strictly inside the margin cells
    corners = cell_indices(grid, np.array([0.0, 10.0]), np.array([-1.0, 2.0]))
    ix, iz = np.divmod(corners, grid.n_z)
    assert ix.tolist() == [1, grid.n_x - 2] and iz.tolist() == [1, grid.n_z - 2]


@pytest.mark.parametrize(
    "bounds",
    [
        (0.0, 1.0, 0.0, 1.0, 0.0),
        (0.0, 1.0, 0.0, 1.0, -0.1),
        (1.0, 0.0, 0.0, 1.0, 0.1),
        (0.0, 1.0, 0.0, np.nan, 0.1),
        (0.0, 1.0e6, 0.0, 1.0e6, 1e-3),
        (0.0, 1.0e308, 0.0, 1.0, 1e-300),
    ],
)
def test_make_cell_grid_rejects_bad_input(bounds) -> None:
    with pytest.raises(ValueError):
        make_cell_grid(*bounds)


def test_cell_indices_match_the_reference_including_outside_and_boundary_points() -> None:
    grid = make_cell_grid(0.0, 2.0, 0.0, 1.0, 0.25)
    rng = np.random.default_rng(1)
    on_lines = 0.25 * rng.integers(-8, 16, size=(2, 200))  # exactly on cell boundaries
    inside = rng.uniform(-3.0, 5.0, size=(2, 300))  # inside, in the margin and far outside
    x = np.concatenate([on_lines[0], inside[0]])
    z = np.concatenate([on_lines[1], inside[1]])
    expected = naive.cell_indices(x, z, *grid)
    np.testing.assert_array_equal(cell_indices(grid, x, z), expected)


def test_cell_indices_clamp_non_finite_positions() -> None:
    grid = make_cell_grid(0.0, 1.0, 0.0, 1.0, 0.25)
    x = np.array([np.nan, np.inf, -np.inf, 0.5])
    z = np.array([0.5, np.nan, np.inf, -np.inf])
    cells = cell_indices(grid, x, z)
    assert np.all((cells >= 0) & (cells < grid.n_x * grid.n_z))


# ---------------------------------------------------------------------------------------------
# cell order


def test_cell_order_is_a_stable_permutation_sorting_by_cell() -> None:
    grid = make_cell_grid(0.0, 3.0, 0.0, 1.0, 0.2)
    rng = np.random.default_rng(2)
    x = rng.uniform(-0.5, 3.5, 2000)
    z = rng.uniform(-0.5, 1.5, 2000)
    order = cell_order(grid, x, z)
    assert order.dtype == np.int64
    np.testing.assert_array_equal(np.sort(order), np.arange(x.size))
    cells = naive.cell_indices(x, z, *grid)
    assert np.all(np.diff(cells[order]) >= 0)
    np.testing.assert_array_equal(order, np.argsort(cells, kind="stable"))


def test_cell_order_then_search_gives_the_same_pairs() -> None:
    grid = make_cell_grid(0.0, 1.0, 0.0, 1.0, 0.1)
    rng = np.random.default_rng(4)
    x, z = rng.uniform(0.0, 1.0, (2, 800))
    order = cell_order(grid, x, z)
    start, index = build_neighbour_list(grid, x[order], z[order], 0.1)
    sorted_sets = naive.csr_to_sets(start, index)
    original = naive.csr_to_sets(*build_neighbour_list(grid, x, z, 0.1))
    for k, i in enumerate(order):
        assert {int(order[j]) for j in sorted_sets[k]} == original[i]


# ---------------------------------------------------------------------------------------------
# neighbour list against brute force


@pytest.mark.parametrize("cell_factor", [1.0, 1.7])
def test_random_cloud(cell_factor: float) -> None:
    rng = np.random.default_rng(5)
    x = rng.uniform(0.0, 3.0, 1500)
    z = rng.uniform(0.0, 1.0, 1500)
    radius = 0.1
    grid = make_cell_grid(0.0, 3.0, 0.0, 1.0, cell_factor * radius)
    assert_matches_brute_force(grid, x, z, radius)


def test_clustered_cloud_with_crowded_cells_and_duplicate_positions() -> None:
    rng = np.random.default_rng(6)
    x = np.concatenate([rng.normal(0.5, 0.02, 600), rng.uniform(0.0, 1.0, 200), [0.3, 0.3]])
    z = np.concatenate([rng.normal(0.5, 0.02, 600), rng.uniform(0.0, 1.0, 200), [0.3, 0.3]])
    grid = make_cell_grid(0.0, 1.0, 0.0, 1.0, 0.05)
    start, index = assert_matches_brute_force(grid, x, z, 0.05)
    n = x.size
    # two particles at the same position are neighbours of each other
    assert n - 1 in index[start[n - 2] : start[n - 1]]


def test_flume_lattice() -> None:
    spacing = 0.05
    x, z = lattice(60, 20, spacing)
    radius = 2 * 1.3 * spacing
    grid = make_cell_grid(x.min(), x.max(), z.min(), z.max(), radius)
    start, _ = assert_matches_brute_force(grid, x, z, radius)
    # interior particles of a square lattice within 2.6 spacings: 21 points of the disc, less self
    counts = np.diff(start).reshape(60, 20)
    assert np.all(counts[3:-3, 3:-3] == 20)


@pytest.mark.parametrize("radius", [0.25, 0.2, 0.125])
def test_lattice_exactly_on_cell_boundaries(radius: float) -> None:
    """Spacing and cell size exact in binary: particles sit on the cell lines, and pairs at
    exactly the radius (excluded: the test is strict) occur."""
    x, z = lattice(24, 12, 0.125, x0=-0.5, z0=-0.25)
    grid = make_cell_grid(0.0, 2.0, 0.0, 1.0, 0.25)
    assert np.count_nonzero(np.mod(x - grid.x_min, grid.cell_size) == 0.0) == x.size // 2
    assert np.count_nonzero(np.mod(z - grid.z_min, grid.cell_size) == 0.0) == z.size // 2
    assert_matches_brute_force(grid, x, z, radius)


def test_particles_outside_the_grid_box() -> None:
    rng = np.random.default_rng(7)
    inside = rng.uniform(0.0, 1.0, (2, 300))
    # clusters far outside on every side, so that clamped particles must still find each other
    centres = [(-5.0, 0.5), (7.0, 0.5), (0.5, -3.0), (0.5, 4.0), (-2.0, -2.0), (3.0, 3.0)]
    outside = [rng.normal(c, 0.04, (40, 2)).T for c in centres]
    # a band hugging the edge of the grid, both sides of it
    edge = np.array([rng.uniform(-0.3, 0.0, 100), rng.uniform(0.0, 1.0, 100)])
    x = np.concatenate([inside[0], *(o[0] for o in outside), edge[0]])
    z = np.concatenate([inside[1], *(o[1] for o in outside), edge[1]])
    grid = make_cell_grid(0.0, 1.0, 0.0, 1.0, 0.1)
    assert_matches_brute_force(grid, x, z, 0.1)


def test_non_finite_positions_have_no_neighbours_and_do_not_crash() -> None:
    rng = np.random.default_rng(8)
    x, z = rng.uniform(0.0, 1.0, (2, 200))
    x[[3, 10, 11]] = [np.nan, np.inf, np.inf]
    z[[4, 10, 12]] = [np.nan, np.inf, -np.inf]
    grid = make_cell_grid(0.0, 1.0, 0.0, 1.0, 0.1)
    start, index = assert_matches_brute_force(grid, x, z, 0.1)
    for i in (3, 4, 10, 11, 12):
        assert start[i + 1] == start[i]
        assert i not in index


@pytest.mark.parametrize("n", [0, 1])
def test_empty_and_single_particle(n: int) -> None:
    grid = make_cell_grid(0.0, 1.0, 0.0, 1.0, 0.1)
    start, index = build_neighbour_list(grid, np.full(n, 0.5), np.full(n, 0.5), 0.1)
    np.testing.assert_array_equal(start, np.zeros(n + 1))
    assert index.size == 0


def test_cell_size_below_radius_is_refused() -> None:
    grid = make_cell_grid(0.0, 1.0, 0.0, 1.0, 0.1)
    x = np.array([0.5])
    with pytest.raises(ValueError, match="cell_size must be >= radius"):
        build_neighbour_list(grid, x, x, 0.11)


def test_mismatched_position_arrays_are_refused() -> None:
    grid = make_cell_grid(0.0, 1.0, 0.0, 1.0, 0.1)
    with pytest.raises(ValueError, match="same length"):
        build_neighbour_list(grid, np.zeros(3), np.zeros(4), 0.1)


@settings(max_examples=150, deadline=None)
@given(
    points=st.lists(st.tuples(st.floats(-1.0, 2.0), st.floats(-1.0, 2.0)), min_size=0, max_size=60),
    radius=st.floats(0.05, 0.6),
    cell_factor=st.floats(1.0, 2.5),
)
def test_random_small_clouds(points, radius: float, cell_factor: float) -> None:
    coords = np.array(points, dtype=float).reshape(-1, 2)
    x = coords[:, 0].copy()
    z = coords[:, 1].copy()
    grid = make_cell_grid(0.0, 1.0, 0.0, 1.0, cell_factor * radius)
    assert_matches_brute_force(grid, x, z, radius)


# ---------------------------------------------------------------------------------------------
# thread-count independence

_THREADS_SCRIPT = """
import sys
import numba
import numpy as np
from sphflume.sph.neighbours import build_neighbour_list, make_cell_grid

rng = np.random.default_rng(9)
x = rng.uniform(0.0, 4.0, 6000)
z = rng.uniform(0.0, 1.0, 6000)
fixed = rng.uniform(size=6000) < 0.5
grid = make_cell_grid(0.0, 4.0, 0.0, 1.0, 0.06)
results = {}
for threads in (1, 2):
    numba.set_num_threads(threads)
    start, index = build_neighbour_list(grid, x, z, 0.06)
    results[f"start_{threads}"] = start
    results[f"index_{threads}"] = index
    # with fixed pairs left out, built again and again: a row's writes must stay in its own
    # slots whichever thread reaches its neighbour row first
    for repeat in range(20):
        start, index = build_neighbour_list(grid, x, z, 0.06, fixed)
        results[f"fixed_start_{threads}_{repeat}"] = start
        results[f"fixed_index_{threads}_{repeat}"] = index
np.savez(sys.argv[1], x=x, z=z, **results)
"""


def test_identical_results_with_one_and_two_threads(tmp_path: Path) -> None:
    output = tmp_path / "threads.npz"
    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO_ROOT), env.get("PYTHONPATH")]))
    subprocess.run(
        [sys.executable, "-c", _THREADS_SCRIPT, str(output)],
        cwd=REPO_ROOT,
        env=env,
        check=True,
        timeout=300,
    )
    data = np.load(output)
    np.testing.assert_array_equal(data["start_1"], data["start_2"])
    np.testing.assert_array_equal(data["index_1"], data["index_2"])
    for repeat in range(20):
        for part in ("start", "index"):
            np.testing.assert_array_equal(
                data[f"fixed_{part}_1_0"], data[f"fixed_{part}_2_{repeat}"]
            )
    # and the same as this process computes, whatever its thread count
    grid = make_cell_grid(0.0, 4.0, 0.0, 1.0, 0.06)
    start, index = build_neighbour_list(grid, data["x"], data["z"], 0.06)
    np.testing.assert_array_equal(start, data["start_1"])
    np.testing.assert_array_equal(index, data["index_1"])


def _holds_every_close_pair(start, index, x, z, radius) -> bool:
    exact = naive.brute_force_neighbours(x, z, radius)
    return all(exact[i] <= set(index[start[i] : start[i + 1]].tolist()) for i in range(x.size))


def test_verlet_list_is_kept_while_two_moves_add_up_to_less_than_the_skin() -> None:
    """The cheap test first: while the two largest moves add up to less than the skin, no
    pair can have closed in by more."""
    from sphflume.sph.neighbours import VerletList

    rng = np.random.default_rng(5)
    x, z = rng.uniform(0.0, 1.0, 400), rng.uniform(0.0, 0.5, 400)
    radius, skin = 0.1, 0.02
    grid = make_cell_grid(0.0, 1.0, 0.0, 0.5, radius + skin)
    verlet = VerletList(grid, radius, skin)
    verlet.update(x, z)
    assert verlet.builds == 1
    moved = x.copy()
    moved[7] += 0.9 * skin  # one particle, most of the skin: no pair can have closed in by more
    moved[11] -= 0.05 * skin
    moved_z = z.copy()
    moved_z[20] += 0.05 * skin
    start, index = verlet.update(moved, moved_z)
    assert verlet.builds == 1
    assert _holds_every_close_pair(start, index, moved, moved_z, radius)
    verlet.invalidate()
    verlet.update(moved, z)
    assert verlet.builds == 2
    moved[3] = np.nan
    verlet.update(moved, z)
    assert verlet.builds == 3


def test_verlet_list_outlasts_moves_that_neighbouring_cells_share() -> None:
    """Past the two largest moves, the list lasts while the moves of the particles of any
    two neighbouring cells differ by less than the skin: water that moves together uses up
    none of it, however far it goes. Two particles closing in on each other do."""
    from sphflume.sph.neighbours import VerletList

    rng = np.random.default_rng(6)
    x, z = rng.uniform(0.0, 1.0, 400), rng.uniform(0.0, 0.5, 400)
    radius, skin = 0.1, 0.02
    grid = make_cell_grid(-0.2, 1.2, -0.2, 0.7, radius + skin)
    verlet = VerletList(grid, radius, skin)
    verlet.update(x, z)
    # all of it carried 5 skins along x and 3 down, and a little relative motion on top
    carried_x = x + 5.0 * skin + rng.uniform(-0.2, 0.2, x.size) * skin
    carried_z = z - 3.0 * skin + rng.uniform(-0.2, 0.2, x.size) * skin
    start, index = verlet.update(carried_x, carried_z)
    assert verlet.builds == 1
    assert _holds_every_close_pair(start, index, carried_x, carried_z, radius)
    # the left half carried one way and the right half the other: they meet in the middle
    parted_x = x + np.where(x < 0.5, 0.6, -0.6) * skin
    start, index = verlet.update(parted_x, z)
    assert verlet.builds == 2
    assert _holds_every_close_pair(start, index, parted_x, z, radius)


def test_relative_move_bounds_every_close_pair() -> None:
    """The bound of :func:`_largest_relative_move` is at least |d_i - d_j| for every pair
    now closer than the cell size, and the box of one cell alone bounds its own pairs."""
    from sphflume.sph.neighbours import _largest_relative_move

    rng = np.random.default_rng(7)
    x0, z0 = rng.uniform(0.0, 1.0, 300), rng.uniform(0.0, 0.5, 300)
    grid = make_cell_grid(0.0, 1.0, 0.0, 0.5, 0.12)
    boxes = np.empty((grid.n_x * grid.n_z, 4))
    for _ in range(5):
        dx, dz = rng.normal(0.0, 0.01, x0.size), rng.normal(0.0, 0.01, x0.size)
        x, z = x0 + dx, z0 + dz
        bound = _largest_relative_move(grid, x, z, x0, z0, boxes)
        close = naive.brute_force_neighbours(x, z, grid.cell_size)
        largest = max(
            (np.hypot(dx[i] - dx[j], dz[i] - dz[j]) for i in range(x.size) for j in close[i]),
            default=0.0,
        )
        assert largest <= bound <= 2.0 * np.sqrt(2.0) * np.hypot(dx, dz).max()
    x[4] = np.nan
    assert _largest_relative_move(grid, x, z, x0, z0, boxes) == np.inf


def test_pairs_of_two_fixed_particles_are_left_out() -> None:
    """``fixed`` drops exactly the pairs of two fixed particles, and keeps every other pair in
    its place in the list."""
    rng = np.random.default_rng(5)
    x, z = rng.uniform(0.0, 1.0, 400), rng.uniform(0.0, 0.5, 400)
    fixed = rng.uniform(size=400) < 0.3
    grid = make_cell_grid(0.0, 1.0, 0.0, 0.5, 0.1)
    scratch = SearchScratch()  # one scratch for both builds, as a VerletList keeps it
    start, index = build_neighbour_list(grid, x, z, 0.1, scratch=scratch)
    start_f, index_f = build_neighbour_list(grid, x, z, 0.1, fixed, scratch)
    dropped = 0
    for i in range(x.size):
        row = index[start[i] : start[i + 1]]
        kept = row[~(fixed[i] & fixed[row])]
        np.testing.assert_array_equal(index_f[start_f[i] : start_f[i + 1]], kept)
        dropped += row.size - kept.size
    assert dropped > 0
