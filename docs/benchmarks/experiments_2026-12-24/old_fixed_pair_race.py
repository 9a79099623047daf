"""At 073c99a: the fixed-pair pass on two threads against one thread (an experiment)."""

import numba
import numpy as np

from sphflume.sph.neighbours import build_neighbour_list, make_cell_grid, without_fixed_pairs

rng = np.random.default_rng(9)
x = rng.uniform(0.0, 4.0, 6000)
z = rng.uniform(0.0, 1.0, 6000)
fixed = rng.uniform(size=6000) < 0.5
grid = make_cell_grid(0.0, 4.0, 0.0, 1.0, 0.06)


def listed():
    return without_fixed_pairs(*build_neighbour_list(grid, x, z, 0.06), fixed)[1]


numba.set_num_threads(1)
reference = listed()
numba.set_num_threads(2)
bad = sum(not np.array_equal(listed(), reference) for _ in range(200))
print("old code: differing two-thread lists:", bad, "of 200")
numba.set_parallel_chunksize(2048)
bad = sum(not np.array_equal(listed(), reference) for _ in range(200))
print("old code, chunks of 2048: differing two-thread lists:", bad, "of 200")
