"""The cost of the Verlet list's relative-move test (`_largest_relative_move`) on the state of
state.py, every particle moved by 0.1 mm: min and median of 200 calls, one thread."""

import time

import numba
import numpy as np
from state import load

numba.set_num_threads(1)
from sphflume.sph import neighbours  # noqa: E402

model, physics, particles, start, index, rates = load()
verlet = model.neighbours
x, z = particles.x + 1e-4, particles.z.copy()


def test():
    return neighbours._largest_relative_move(
        verlet.grid, x, z, verlet._x0, verlet._z0, verlet._boxes
    )


test()
times = []
for _ in range(200):
    started = time.perf_counter()
    test()
    times.append((time.perf_counter() - started) * 1e3)
cells = verlet.grid.n_x * verlet.grid.n_z
print(f"min {min(times):.3f} ms, median {np.median(times):.3f} ms ({cells} cells)")
