"""The cell grid of the neighbour search: cells of at least the search radius over the domain box,
the cell of each particle, and the particles sorted by cell.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

# A grid this large means a cell size far too small for the box (or a runaway box): refuse it
# rather than allocate gigabytes of cell counters.
_MAX_CELLS = 100_000_000


class CellGrid(NamedTuple):
    """Uniform grid of square cells for the cell-linked list.

    Cell (ix, iz), 0 <= ix < n_x, 0 <= iz < n_z, covers
    [x_min + ix c, x_min + (ix + 1) c) x [z_min + iz c, z_min + (iz + 1) c), c = cell_size, and has
    flat index ``ix * n_z + iz``. A position outside the grid is clamped into the nearest edge
    cell, so runaway particles (reported by the stability monitor) never index out of bounds.

    Attributes
    ----------
    x_min, z_min : float
        Lower-left corner of the grid [m] (one cell below the box given to
        :func:`make_cell_grid`).
    cell_size : float
        Side of a cell [m]; must be >= the search radius.
    n_x, n_z : int
        Number of cells along x and z.
    """

    x_min: float
    z_min: float
    cell_size: float
    n_x: int
    n_z: int


def make_cell_grid(
    x_min: float, x_max: float, z_min: float, z_max: float, cell_size: float
) -> CellGrid:
    """Grid of cells of side ``cell_size`` covering the box with a margin of one cell around it.

    Parameters
    ----------
    x_min, x_max, z_min, z_max : float
        Box that the particles are expected to stay in [m].
    cell_size : float
        Side of a cell [m], > 0; use the kernel support radius 2h (or more).

    Returns
    -------
    CellGrid
        Cells 1 .. n_x - 2 (1 .. n_z - 2) cover the box; cells 0 and n_x - 1 (0, n_z - 1) are the
        margin.

    Raises
    ------
    ValueError
        For non-finite bounds, x_max < x_min or z_max < z_min, a non-positive cell size, or a
        grid of more than 1e8 cells.
    """
    bounds = (x_min, x_max, z_min, z_max, cell_size)
    if not all(math.isfinite(b) for b in bounds):
        raise ValueError(f"cell grid bounds and cell_size must be finite, got {bounds}")
    if cell_size <= 0.0:
        raise ValueError(f"cell_size must be > 0, got {cell_size}")
    if x_max < x_min or z_max < z_min:
        raise ValueError(f"inverted box: x in [{x_min}, {x_max}], z in [{z_min}, {z_max}]")
    # floor(L/c) + 1 cells reach past the far side of the box; one more on each side is the margin
    cells_x = (x_max - x_min) / cell_size
    cells_z = (z_max - z_min) / cell_size
    if (cells_x + 3.0) * (cells_z + 3.0) > _MAX_CELLS:  # checked before floor() can overflow
        raise ValueError(
            f"cell grid of about {cells_x + 3.0:.3g} x {cells_z + 3.0:.3g} cells is too large; "
            f"is cell_size = {cell_size} right?"
        )
    n_x = math.floor(cells_x) + 3
    n_z = math.floor(cells_z) + 3
    return CellGrid(
        x_min=float(x_min - cell_size),
        z_min=float(z_min - cell_size),
        cell_size=float(cell_size),
        n_x=n_x,
        n_z=n_z,
    )


@njit(cache=True)
def _clamped_floor(s: float, n: int) -> int:
    """floor(s) clamped to [0, n - 1]; +inf goes to n - 1, -inf and NaN to 0."""
    if s >= n - 1:
        return n - 1
    if s >= 0.0:
        return int(s)  # truncation is floor for s >= 0
    return 0


@njit(cache=True)
def cell_of(grid: CellGrid, x: float, z: float) -> int:
    """Flat index of the cell holding (x, z), clamped into the grid."""
    ix = _clamped_floor((x - grid.x_min) / grid.cell_size, grid.n_x)
    iz = _clamped_floor((z - grid.z_min) / grid.cell_size, grid.n_z)
    return ix * grid.n_z + iz


@njit(cache=True)
def check_positions(x: np.ndarray, z: np.ndarray) -> None:
    if x.ndim != 1 or x.shape != z.shape:
        raise ValueError("x and z must be 1D arrays of the same length")


@njit(cache=True)
def cell_indices(grid: CellGrid, x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Flat cell index ``ix * n_z + iz`` of each particle (int64), clamped into the grid."""
    check_positions(x, z)
    cells = np.empty(x.size, dtype=np.int64)
    for i in range(x.size):
        cells[i] = cell_of(grid, x[i], z[i])
    return cells


@njit(cache=True)
def counting_sort(cells: np.ndarray, n_cells: int) -> tuple[np.ndarray, np.ndarray]:
    """Stable counting sort of particles by cell.

    Returns ``(cell_start, order)``: ``order`` lists the particles cell by cell (ascending
    particle number within a cell) and the particles of cell c are
    ``order[cell_start[c]:cell_start[c + 1]]``.
    """
    cell_start = np.zeros(n_cells + 1, dtype=np.int64)
    for i in range(cells.size):
        cell_start[cells[i] + 1] += 1
    for c in range(n_cells):
        cell_start[c + 1] += cell_start[c]
    next_slot = cell_start[:-1].copy()
    order = np.empty(cells.size, dtype=np.int64)
    for i in range(cells.size):
        c = cells[i]
        order[next_slot[c]] = i
        next_slot[c] += 1
    return cell_start, order


@njit(cache=True)
def cell_order(grid: CellGrid, x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Permutation that sorts the particles by cell (stable counting sort).

    Parameters
    ----------
    grid : CellGrid
        The cell grid.
    x, z : numpy.ndarray
        Particle positions [m], 1D float arrays of equal length.

    Returns
    -------
    numpy.ndarray
        ``order`` (int64) such that ``cell_indices(grid, x, z)[order]`` is non-decreasing and
        particles of one cell keep their relative order. Apply it as ``a = a[order]`` to every
        particle array, so particles near in space are near in memory.
    """
    cells = cell_indices(grid, x, z)
    return counting_sort(cells, grid.n_x * grid.n_z)[1]
