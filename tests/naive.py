"""Plain NumPy reference implementations for the tests, written independently of the package.

They favour obviousness over speed: the brute-force neighbour search is O(N^2), and the kernel
formulas are the textbook piecewise polynomials in q = r/h.
"""

from __future__ import annotations

import numpy as np

# ---------------------------------------------------------------------------------------------
# kernels: W(r, h) and dW/dr in 2D, support radius 2h


def quadratic_w(r: np.ndarray, h: float) -> np.ndarray:
    """Quadratic kernel (Johnson et al. 1996): 3/(2 pi h^2) (q^2/4 - q + 1) for q < 2."""
    q = np.asarray(r, dtype=float) / h
    return np.where(q < 2.0, 3.0 / (2.0 * np.pi * h**2) * (q**2 / 4.0 - q + 1.0), 0.0)


def quadratic_dwdr(r: np.ndarray, h: float) -> np.ndarray:
    """dW/dr of the quadratic kernel: 3/(2 pi h^3) (q/2 - 1) for q < 2."""
    q = np.asarray(r, dtype=float) / h
    return np.where(q < 2.0, 3.0 / (2.0 * np.pi * h**3) * (q / 2.0 - 1.0), 0.0)


def cubic_spline_w(r: np.ndarray, h: float) -> np.ndarray:
    """Cubic spline (Monaghan & Lattanzio 1985), 2D normalisation 10/(7 pi h^2)."""
    q = np.asarray(r, dtype=float) / h
    inner = 1.0 - 1.5 * q**2 + 0.75 * q**3
    outer = 0.25 * (2.0 - q) ** 3
    shape = np.where(q < 1.0, inner, np.where(q < 2.0, outer, 0.0))
    return 10.0 / (7.0 * np.pi * h**2) * shape


def cubic_spline_dwdr(r: np.ndarray, h: float) -> np.ndarray:
    """dW/dr of the cubic spline: 10/(7 pi h^3) dW/dq."""
    q = np.asarray(r, dtype=float) / h
    inner = -3.0 * q + 2.25 * q**2
    outer = -0.75 * (2.0 - q) ** 2
    shape = np.where(q < 1.0, inner, np.where(q < 2.0, outer, 0.0))
    return 10.0 / (7.0 * np.pi * h**3) * shape


def wendland_c2_w(r: np.ndarray, h: float) -> np.ndarray:
    """Wendland C2 (Wendland 1995), 2D, support 2h: 7/(4 pi h^2) (1 - q/2)^4 (2q + 1)."""
    q = np.asarray(r, dtype=float) / h
    shape = np.where(q < 2.0, (1.0 - q / 2.0) ** 4 * (2.0 * q + 1.0), 0.0)
    return 7.0 / (4.0 * np.pi * h**2) * shape


def wendland_c2_dwdr(r: np.ndarray, h: float) -> np.ndarray:
    """dW/dr of Wendland C2 by the product rule, left unsimplified on purpose."""
    q = np.asarray(r, dtype=float) / h
    s = 1.0 - q / 2.0
    dwdq = 4.0 * s**3 * (-0.5) * (2.0 * q + 1.0) + s**4 * 2.0
    return np.where(q < 2.0, 7.0 / (4.0 * np.pi * h**3) * dwdq, 0.0)


KERNEL_REFERENCES = {
    "quadratic": (quadratic_w, quadratic_dwdr),
    "cubic_spline": (cubic_spline_w, cubic_spline_dwdr),
    "wendland_c2": (wendland_c2_w, wendland_c2_dwdr),
}


def kernel_w(name: str, r: np.ndarray, h: float) -> np.ndarray:
    """W(r, h) of the kernel ``name``."""
    return KERNEL_REFERENCES[name][0](r, h)


def kernel_gradient_factor(name: str, r: np.ndarray, h: float) -> np.ndarray:
    """(1/r) dW/dr of the kernel ``name`` (r > 0 only)."""
    r = np.asarray(r, dtype=float)
    return KERNEL_REFERENCES[name][1](r, h) / r


# ---------------------------------------------------------------------------------------------
# neighbour search


def brute_force_neighbours(x: np.ndarray, z: np.ndarray, radius: float) -> list[set[int]]:
    """For each particle i, the set of j != i with (x_i - x_j)^2 + (z_i - z_j)^2 < radius^2."""
    x = np.asarray(x, dtype=float)
    z = np.asarray(z, dtype=float)
    r2 = radius * radius
    neighbours = []
    for i in range(x.size):
        # non-finite positions give NaN distances, which compare False: no neighbours
        with np.errstate(invalid="ignore"):
            dx = x[i] - x
            dz = z[i] - z
            close = dx * dx + dz * dz < r2
        close[i] = False
        neighbours.append(set(np.flatnonzero(close).tolist()))
    return neighbours


def csr_to_sets(start: np.ndarray, index: np.ndarray) -> list[set[int]]:
    """The CSR neighbour list as one set per particle."""
    return [set(index[start[i] : start[i + 1]].tolist()) for i in range(start.size - 1)]


def cell_indices(
    x: np.ndarray, z: np.ndarray, x_min: float, z_min: float, cell_size: float, n_x: int, n_z: int
) -> np.ndarray:
    """Column-major flat cell index ix * n_z + iz, indices clamped into the grid."""
    ix = np.clip(np.floor((np.asarray(x) - x_min) / cell_size), 0, n_x - 1).astype(np.int64)
    iz = np.clip(np.floor((np.asarray(z) - z_min) / cell_size), 0, n_z - 1).astype(np.int64)
    return ix * n_z + iz
