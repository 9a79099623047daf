"""Where the Verlet list's skin is used up in the developed Saville flow: from the t = 40 s
checkpoint, 150 steps on one thread; at each step where the list must be rebuilt, the bound
of the relative moves, the largest move, and the centre of the cell whose 3x3 block holds the
widest spread of moves (found by brute force over cells) with the fastest particle in it."""

import numba
import numpy as np
from state import resumed

numba.set_num_threads(1)
from sphflume.sph import neighbours  # noqa: E402

setup, simulation = resumed()
model = simulation.model
verlet, grid = model.neighbours, model.neighbours.grid
update = verlet.update


def widest_block(x, z):
    moved_x, moved_z = x - verlet._x0, z - verlet._z0
    cells = neighbours.cell_indices(grid, x, z)
    ix, iz = cells // grid.n_z, cells % grid.n_z
    widest, where = 0.0, 0
    for cell in np.unique(cells):
        block = (np.abs(ix - cell // grid.n_z) <= 1) & (np.abs(iz - cell % grid.n_z) <= 1)
        spread = np.hypot(np.ptp(moved_x[block]), np.ptp(moved_z[block]))
        if spread > widest:
            widest, where = spread, cell
    return where, cells == where


def logged_update(x, z, fixed=None):
    if verlet._x0 is not None and not verlet._holds_every_pair(x, z):
        bound = neighbours._largest_relative_move(grid, x, z, verlet._x0, verlet._z0, verlet._boxes)
        largest = np.hypot(x - verlet._x0, z - verlet._z0).max()
        cell, inside = widest_block(x, z)
        centre_x = grid.x_min + (cell // grid.n_z + 0.5) * grid.cell_size
        centre_z = grid.z_min + (cell % grid.n_z + 0.5) * grid.cell_size
        speed = np.hypot(model.particles.u, model.particles.w)[inside].max()
        print(
            f"t {simulation.t:.4f} s: bound {bound:.4f} m, largest move {largest:.4f} m, "
            f"at x {centre_x:.2f} z {centre_z:.2f} m, fastest there {speed:.2f} m/s"
        )
    return update(x, z, fixed)


verlet.update = logged_update
for _ in range(150):
    simulation.step(setup.case.run.duration)
print("builds", verlet.builds)
