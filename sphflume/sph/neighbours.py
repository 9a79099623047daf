"""Cell-linked-list neighbour search in 2D (Hockney & Eastwood 1988; Dominguez et al. 2011).

Particles are binned into square cells of side ``cell_size >= radius``, so every neighbour of a
particle lies in the 3x3 block of cells around its own. A stable counting sort by cell gives the
particles of each cell as one contiguous run; the search then scans those runs.

Cells are numbered column by column, ``cell = ix * n_z + iz``: a flume is long in x and shallow
in z, so the three cells of one column of the 3x3 block are consecutive, their particles form a
single contiguous run in sorted order, and the block is three short runs close together in
memory.

The neighbour list is returned in CSR form ``(start, index)``: the neighbours of particle i are
``index[start[i]:start[i + 1]]``, ordered by cell and, within a cell, by particle number. It is
built by a parallel scan over particles into a scratch array and a parallel copy, each particle
handled by one thread alone, so the result is the same for any number of threads.

:class:`VerletList` keeps one such list of radius 2h + skin for as long as it still holds every
pair closer than 2h, so that the two force evaluations of a step, and the steps that follow, share
one search (Verlet 1967).

References
----------
Verlet, L. (1967). Computer "experiments" on classical fluids. I. Physical Review 159, 98-103.
Hockney, R. W. & Eastwood, J. W. (1988). Computer Simulation Using Particles. Adam Hilger.
Dominguez, J. M., Crespo, A. J. C., Gomez-Gesteira, M. & Marongiu, J. C. (2011). Neighbour lists
in smoothed particle hydrodynamics. International Journal for Numerical Methods in Fluids 67,
2026-2042.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import njit, prange

from sphflume.runtime.threads import CHUNK_PARTICLES, scheduled
from sphflume.sph.cells import (
    CellGrid,
    cell_indices,
    cell_of,
    cell_order,
    check_positions,
    counting_sort,
    make_cell_grid,
)

__all__ = [
    "CellGrid",
    "FollowingPointList",
    "VerletList",
    "build_neighbour_list",
    "build_point_neighbour_list",
    "cell_indices",
    "cell_order",
    "make_cell_grid",
    "SearchScratch",
]


@njit(cache=True)
def _stencil(cell, n_x, n_z):
    """Column range ``[jx_first, jx_last)`` and cell rows ``[z_lo, z_hi]`` of the 3x3 block
    around ``cell``, cut at the grid edges."""
    ix = cell // n_z
    iz = cell - ix * n_z
    return max(ix - 1, 0), min(ix + 2, n_x), max(iz - 1, 0), min(iz + 1, n_z - 1)


@njit(cache=True)
def _is_neighbour(xk, zk, xm, zm, r2, k, m):
    """Whether the particle at sorted position m is a neighbour of the query at (xk, zk), the
    particle at sorted position k (-1 for a point)."""
    dx = xk - xm
    dz = zk - zm
    return (dx * dx + dz * dz < r2) & (m != k)


@njit(cache=True)
def _scan_neighbours(query, sorted_, r2, n_x, n_z, moving, out, first):
    """Write the particle numbers of the neighbours of one query into ``out[first:]`` and
    return how many there are. ``query`` = (x, z, cell, k, moves): the particle at sorted
    position k (k = -1 for a point that is no particle); one that does not move (a fixed
    particle) also leaves out the particles m with ``moving[m] == 0``. ``out`` has room from
    ``first`` for every candidate of the 3x3 block: each candidate is written at the next free
    slot, which only advances for a neighbour, so the loop has no data-dependent branch."""
    xq, zq, cell, k, moves = query
    cell_start, order, xs, zs = sorted_
    jx_first, jx_last, z_lo, z_hi = _stencil(cell, n_x, n_z)
    slot = first
    if moves:
        for jx in range(jx_first, jx_last):
            # the three cells of column jx are consecutive, so their particles are one run
            for m in range(cell_start[jx * n_z + z_lo], cell_start[jx * n_z + z_hi + 1]):
                out[slot] = order[m]
                slot += _is_neighbour(xq, zq, xs[m], zs[m], r2, k, m)
    else:  # the test of the neighbour's kind only for the (fewer) fixed particles
        for jx in range(jx_first, jx_last):
            for m in range(cell_start[jx * n_z + z_lo], cell_start[jx * n_z + z_hi + 1]):
                out[slot] = order[m]
                slot += _is_neighbour(xq, zq, xs[m], zs[m], r2, k, m) & moving[m]
    return slot - first


@njit(parallel=True, cache=True)
def _sorted_by_cell(grid, x, z):
    """The particles sorted by cell: ``(cell_start, order)`` of :func:`counting_sort`, and
    sorted copies of the positions and cells, so that the scans read each cell's particles
    contiguously."""
    n = x.size
    cells = np.empty(n, dtype=np.int64)
    for i in prange(n):
        cells[i] = cell_of(grid, x[i], z[i])
    cell_start, order = counting_sort(cells, grid.n_x * grid.n_z)
    xs = np.empty(n)
    zs = np.empty(n)
    sorted_cells = np.empty(n, dtype=np.int64)
    for k in prange(n):
        i = order[k]
        xs[k] = x[i]
        zs[k] = z[i]
        sorted_cells[k] = cells[i]
    return cell_start, order, xs, zs, sorted_cells


@njit(parallel=True, cache=True)
def _candidate_offsets(cell_start, cells, n_x, n_z):
    """Where each query's candidates (the particles of the 3x3 block around its cell) start
    in the scratch of :func:`_scan_and_compact` (CSR offsets, one more than the queries)."""
    counts = np.empty(cells.size, dtype=np.int64)
    for q in prange(cells.size):
        jx_first, jx_last, z_lo, z_hi = _stencil(cells[q], n_x, n_z)
        total = 0
        for jx in range(jx_first, jx_last):
            total += cell_start[jx * n_z + z_hi + 1] - cell_start[jx * n_z + z_lo]
        counts[q] = total
    return _offsets(counts)


@njit(parallel=True, cache=True)
def _scan_and_compact(queries, sorted_, r2, n_x, n_z, moving, first, scratch):
    """Each query's neighbours scanned once into its candidates' room in ``scratch``, then
    copied into the CSR list, query q's into row ``rows[q]``. ``queries`` = (x, z, cells,
    own sorted positions, rows, moves), one entry per query."""
    qx, qz, cells, own, rows, moves = queries
    n = qx.size
    found = np.empty(n, dtype=np.int64)
    for q in prange(n):
        query = (qx[q], qz[q], cells[q], own[q], moves[q])
        found[q] = _scan_neighbours(query, sorted_, r2, n_x, n_z, moving, scratch, first[q])
    counts = np.empty(n, dtype=np.int64)
    for q in prange(n):
        counts[rows[q]] = found[q]
    start = _offsets(counts)
    index = np.empty(start[n], dtype=np.int32)
    for q in prange(n):
        offset = start[rows[q]] - first[q]
        for slot in range(first[q], first[q] + found[q]):
            index[slot + offset] = scratch[slot]
    return start, index


class SearchScratch:
    """The scratch array of the neighbour search, kept between builds: it holds every
    query's candidates (about four times its neighbours), and a fresh one's pages cost the
    kernel a fault each on first use."""

    def __init__(self) -> None:
        self._array = np.zeros(0, dtype=np.int32)

    def at_least(self, size: int) -> np.ndarray:
        """An int32 array of at least ``size`` entries (grown by a quarter more when short)."""
        if self._array.size < size:
            self._array = np.empty(size + size // 4, dtype=np.int32)
        return self._array


_scheduled_sorted_by_cell = scheduled(CHUNK_PARTICLES, _sorted_by_cell)


_scheduled_candidate_offsets = scheduled(CHUNK_PARTICLES, _candidate_offsets)


_scheduled_scan_and_compact = scheduled(CHUNK_PARTICLES, _scan_and_compact)


def _search(grid, x, z, radius, fixed, points, scratch):
    """The CSR list of the particles (x, z) near each query (:func:`_scan_and_compact`): near
    each particle, less the pairs of two ``fixed`` ones, where ``points`` is None; else near
    each point of ``points`` = (qx, qz)."""
    if not grid.cell_size >= radius:
        raise ValueError(
            f"the neighbour search: grid.cell_size must be >= radius (it scans only the 3x3 "
            f"block of cells); got cell_size = {grid.cell_size}, radius = {radius}"
        )
    check_positions(x, z)
    cell_start, order, xs, zs, sorted_cells = _scheduled_sorted_by_cell(grid, x, z)
    sorted_ = (cell_start, order, xs, zs)
    moving_sorted = (~fixed[order]).astype(np.uint8)
    if points is None:
        query_arrays = (xs, zs, sorted_cells, np.arange(order.size), order, moving_sorted)
    else:
        qx, qz = points
        query_arrays = (
            qx, qz, cell_indices(grid, qx, qz), np.full(qx.size, -1), np.arange(qx.size),
            np.ones(qx.size, dtype=np.uint8),
        )  # fmt: skip
    first = _scheduled_candidate_offsets(cell_start, query_arrays[2], grid.n_x, grid.n_z)
    room = (scratch or SearchScratch()).at_least(int(first[-1]))
    return _scheduled_scan_and_compact(
        query_arrays, sorted_, radius * radius, grid.n_x, grid.n_z, moving_sorted, first, room
    )


def build_neighbour_list(
    grid: CellGrid,
    x: np.ndarray,
    z: np.ndarray,
    radius: float,
    fixed: np.ndarray | None = None,
    scratch: SearchScratch | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """CSR list of all pairs closer than ``radius``, by cell-linked list, less the pairs of
    two ``fixed`` particles (those that never move and whose sums need no pair with each
    other: fixed walls').

    Particle j != i is a neighbour of i when ``(x_i - x_j)^2 + (z_i - z_j)^2 < radius^2``; the
    relation is symmetric. Positions outside the grid are clamped into edge cells (still found
    correctly); NaN positions have no neighbours and are nobody's neighbour.

    Each particle's 3x3 block of cells is scanned once, into a scratch array with room for all
    its candidates, and the neighbours found are then copied into the list: a count pass
    ahead of the fill would scan every block twice. Leaving out the fixed pairs in that scan
    costs only the fixed particles a test per candidate.

    Parameters
    ----------
    grid : CellGrid
        Cell grid with ``grid.cell_size >= radius``.
    x, z : numpy.ndarray
        Particle positions [m], 1D float arrays of equal length n.
    radius : float
        Search radius [m], usually the kernel support radius 2h.
    fixed : numpy.ndarray, optional
        bool, n entries: the particles whose pairs with each other are left out (none if None).
    scratch : SearchScratch, optional
        A scratch array kept between builds (a fresh one if None).

    Returns
    -------
    start : numpy.ndarray
        int64, n + 1 entries, ``start[0] = 0``.
    index : numpy.ndarray
        int32, ``start[n]`` entries: the neighbours of particle i are
        ``index[start[i]:start[i + 1]]``, in a deterministic order (by cell, then by particle
        number) independent of the number of threads.

    Raises
    ------
    ValueError
        If ``grid.cell_size < radius`` (the 3x3 block would miss neighbours), or x, z or
        ``fixed`` mismatch.
    """
    if fixed is None:
        fixed = np.zeros(x.shape, dtype=np.bool_)
    elif fixed.shape != x.shape:
        raise ValueError(f"fixed has shape {fixed.shape}, the positions {x.shape}")
    return _search(grid, x, z, radius, fixed, None, scratch)


@njit(cache=True)
def _offsets(counts: np.ndarray) -> np.ndarray:
    """CSR offsets of lists of these lengths."""
    start = np.empty(counts.size + 1, dtype=np.int64)
    start[0] = 0
    for i in range(counts.size):
        start[i + 1] = start[i] + counts[i]
    return start


def build_point_neighbour_list(
    grid: CellGrid,
    x: np.ndarray,
    z: np.ndarray,
    qx: np.ndarray,
    qz: np.ndarray,
    radius: float,
    scratch: SearchScratch | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """CSR list of the particles (x, z) closer than ``radius`` to each point (qx, qz): the
    particles near point q are ``index[start[q]:start[q + 1]]``, by cell and then particle
    number. A NaN point has none. ``grid.cell_size >= radius``, as for
    :func:`build_neighbour_list`."""
    check_positions(qx, qz)
    no_fixed = np.zeros(x.shape, dtype=np.bool_)
    return _search(grid, x, z, radius, no_fixed, (qx, qz), scratch)


@njit(cache=True)
def _two_largest_moves(x: np.ndarray, z: np.ndarray, x0: np.ndarray, z0: np.ndarray) -> float:
    """The sum of the two largest distances of particles from where they were (inf for a NaN
    position): no pair can have closed in by more."""
    first = second = 0.0  # squared distances, first >= second
    for i in range(x.size):
        dx = x[i] - x0[i]
        dz = z[i] - z0[i]
        d2 = dx * dx + dz * dz
        if not d2 <= first:
            if d2 != d2:
                return np.inf
            second = first
            first = d2
        elif d2 > second:
            second = d2
    return math.sqrt(first) + math.sqrt(second)


@njit(cache=True)
def _largest_relative_move(grid, x, z, x0, z0, boxes):
    """An upper bound of |d_i - d_j|, d = r - r0 a particle's move since r0, over the pairs
    (i, j) that are now in one cell or in neighbouring ones (inf for a NaN position). Each
    cell's moves are bounded by a box (the least and largest dx and dz of its particles'
    moves, into ``boxes``, n_cells x 4); two particles' moves differ by no more than the
    diagonal of the box around both of their cells' boxes."""
    boxes[:, 0] = np.inf
    boxes[:, 1] = -np.inf
    boxes[:, 2] = np.inf
    boxes[:, 3] = -np.inf
    for i in range(x.size):
        dx = x[i] - x0[i]
        dz = z[i] - z0[i]
        if dx != dx or dz != dz:
            return np.inf
        c = cell_of(grid, x[i], z[i])
        boxes[c, 0] = min(boxes[c, 0], dx)
        boxes[c, 1] = max(boxes[c, 1], dx)
        boxes[c, 2] = min(boxes[c, 2], dz)
        boxes[c, 3] = max(boxes[c, 3], dz)
    n_z = grid.n_z
    worst = 0.0
    for c in range(grid.n_x * n_z):
        if boxes[c, 0] > boxes[c, 1]:
            continue  # no particle
        ix = c // n_z
        iz = c - ix * n_z
        # each pair of neighbouring cells once: this one with itself, the cell above it, and
        # the three of the next column
        for jx, jz in ((ix, iz), (ix, iz + 1), (ix + 1, iz - 1), (ix + 1, iz), (ix + 1, iz + 1)):
            if jx >= grid.n_x or jz < 0 or jz >= n_z:
                continue
            b = jx * n_z + jz
            wide = max(boxes[c, 1], boxes[b, 1]) - min(boxes[c, 0], boxes[b, 0])
            high = max(boxes[c, 3], boxes[b, 3]) - min(boxes[c, 2], boxes[b, 2])
            worst = max(worst, wide * wide + high * high)  # an empty cell b: -inf, no change
    return math.sqrt(worst)


class VerletList:
    """A CSR neighbour list of radius ``radius + skin``, rebuilt only when it may miss a pair.

    A list built at positions r0 holds every pair with |r0_i - r0_j| < radius + skin. A pair
    has closed in since by at most |d_i - d_j| <= |d_i| + |d_j|, d = r - r0 a particle's move,
    so while that stays below the skin a pair now closer than ``radius`` was closer than
    radius + skin at the build, and the list still holds it. Two tests of it: first the
    cheap one, the two largest moves of any particles adding up to less than the skin (true
    for the first steps after a build); once that fails, the moves themselves, which differ
    by less than the skin between the particles of any two neighbouring cells
    (:func:`_largest_relative_move`; a pair now closer than ``radius`` is in one cell or two
    neighbouring ones). Water that moves together uses up none of the skin, however fast:
    what does is water moving past other water or past walls (in the developed Saville
    flume, the overtopped water plunging into the basin's pool). The usual test, every move
    below skin/2, is the special case of two equal moves. The list may hold pairs farther
    apart than radius + skin by now; whoever sums over it tests r_ij < radius per pair.

    The list is of particle numbers: whoever permutes the particle arrays must call
    :meth:`invalidate`.

    Parameters
    ----------
    grid : CellGrid
        Cell grid with ``cell_size >= radius + skin``.
    radius : float
        Radius that every pair sum needs [m] (the kernel support 2h).
    skin : float
        Extra search radius [m], >= 0; 0 rebuilds at every call.
    """

    # both tests compare their bound with the skin shrunk by this factor, so that rounding in
    # the distances cannot let a pair at the edge of the radius slip past it
    _ROUNDING_MARGIN = 1.0 - 1e-9

    def __init__(self, grid: CellGrid, radius: float, skin: float):
        if not (skin >= 0.0 and grid.cell_size >= radius + skin):
            raise ValueError(
                f"VerletList needs skin >= 0 and grid.cell_size >= radius + skin; got "
                f"skin = {skin}, radius = {radius}, cell_size = {grid.cell_size}"
            )
        self.grid = grid
        self.radius = radius
        self.skin = skin
        self.builds = 0
        self._safe_moves = skin * self._ROUNDING_MARGIN
        self._x0: np.ndarray | None = None
        self._z0: np.ndarray | None = None
        self._start = np.zeros(1, dtype=np.int64)
        self._index = np.zeros(0, dtype=np.int32)
        self._scratch = SearchScratch()
        self._boxes = np.empty((grid.n_x * grid.n_z, 4))

    def _holds_every_pair(self, x: np.ndarray, z: np.ndarray) -> bool:
        """Whether the list still holds every pair closer than the radius (the two tests of
        the class's description)."""
        if _two_largest_moves(x, z, self._x0, self._z0) < self._safe_moves:
            return True
        bound = _largest_relative_move(self.grid, x, z, self._x0, self._z0, self._boxes)
        return bound < self._safe_moves

    def invalidate(self) -> None:
        """Forget the list: the next :meth:`update` rebuilds it."""
        self._x0 = self._z0 = None

    def update(
        self,
        x: np.ndarray,
        z: np.ndarray,
        fixed: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(start, index)`` valid at positions (x, z), rebuilt first if it could miss a pair;
        a rebuilt list leaves out the pairs of two ``fixed`` particles."""
        if self._x0 is None or self._x0.size != x.size or not self._holds_every_pair(x, z):
            self._start, self._index = build_neighbour_list(
                self.grid, x, z, self.radius + self.skin, fixed, self._scratch
            )
            self._x0, self._z0 = x.copy(), z.copy()
            self.builds += 1
        return self._start, self._index


class FollowingPointList:
    """A CSR list of the particles near points that each move with a particle (the ghost
    nodes of modified dynamic walls), of radius ``radius + skin`` of the :class:`VerletList`
    it follows and rebuilt whenever that list is: a point and a particle close in by no more
    than two particles move, so the list holds every particle within ``radius`` of a point
    for as long as the Verlet list holds every pair. Whoever sums over it tests the radius
    per pair. Points that rotate about their particle would need a skin of their own."""

    def __init__(self, verlet: VerletList):
        self.verlet = verlet
        self._builds = -1
        self._scratch = SearchScratch()
        self._start = np.zeros(1, dtype=np.int64)
        self._index = np.zeros(0, dtype=np.int32)

    def update(
        self, x: np.ndarray, z: np.ndarray, points: Callable[[], tuple[np.ndarray, np.ndarray]]
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(start, index)`` at positions (x, z), called after the Verlet list's update of
        the same positions; ``points()`` gives the points (qx, qz) when it must be rebuilt."""
        if self._builds != self.verlet.builds or self._start.size != x.size + 1:
            qx, qz = points()
            radius = self.verlet.radius + self.verlet.skin
            self._start, self._index = build_point_neighbour_list(
                self.verlet.grid, x, z, qx, qz, radius, self._scratch
            )
            self._builds = self.verlet.builds
        return self._start, self._index
