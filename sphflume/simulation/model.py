"""The model: particles, their physics and the paddle, advanced by one time step. It knows nothing
about files or schedules.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sphflume.geometry.lattice import FLUID, PADDLE, RETIRED, WALL
from sphflume.physics.walls import DynamicWalls, ghost_nodes, mirrors_density, wall_reach2
from sphflume.runtime.threads import (
    CHUNK_PARTICLES,
    scheduled,
)
from sphflume.sph.cells import cell_order, make_cell_grid
from sphflume.sph.kernels import support_radius
from sphflume.sph.neighbours import FollowingPointList, VerletList
from sphflume.sph.rates import evaluate_rates, filter_density
from sphflume.sph.state import Particles, Physics, allocate_rates
from sphflume.time_stepping.integrators import INTEGRATORS
from sphflume.time_stepping.timestep import stable_timestep

REORDER_INTERVAL = 50


# Neighbour-list skin as a fraction of the kernel support 2h: the list then holds 21 % more
# pairs, and lasts until neighbouring particles' moves differ by 10 % of 2h (VerletList; about
# 8 steps in the developed Saville flow at dx 0.05 m, 6 with the older test of the two largest
# moves). Measured with the older test: 0.05 to 0.15 within 10 % of each other, 0.2 slower.
NEIGHBOUR_SKIN = 0.1


class Model:
    """Particles, their physics and the paddle: advances the state by one step.

    Parameters
    ----------
    physics : Physics
        The scene's terms.
    particles : Particles
        Initial particles (owned and modified by the model).
    box : tuple
        (x_min, x_max, z_min, z_max) of the neighbour grid.
    motion : object
        Paddle motion law with ``displacement(t, z)`` and ``velocity(t, z)``.
    """

    def __init__(
        self,
        physics: Physics,
        particles: Particles,
        box: tuple[float, float, float, float],
        motion: Any,
        *,
        cfl: float,
        integrator: str,
        density_filter: tuple[Any, int] | None = None,
        bed_z: float,
        drain_zone: tuple[float, float] | None = None,
        return_zone: tuple[float, float] | None = None,
        spacing: float = 0.0,
    ):
        self.physics = physics
        self.spacing = spacing  # the lattice's dx (where returned water is placed)
        self.drain_zone = drain_zone
        self.return_zone = return_zone
        self.returned_particles, self.returned_volume, self.return_column = 0, 0.0, 0
        self.reused_ids = np.zeros(0, dtype=np.int64)  # ids given to returned water
        # a wavemaker with state (active absorption) measures before each step
        self.before_step = getattr(motion, "before_step", None)
        self.drained_volume, self.drained_particles = 0.0, 0
        self.box = box
        self.cfl = cfl
        scheme = INTEGRATORS[integrator]
        self.scheme = scheme._replace(
            predict=scheduled(CHUNK_PARTICLES, scheme.predict),
            finish=scheduled(CHUNK_PARTICLES, scheme.finish),
        )
        # (the filter's pass, its interval in steps) or None
        self.density_filter = density_filter
        self.motion = motion
        # the search reaches the kernel support and the repulsive walls' slightly longer range
        self.radius = max(support_radius(physics.kernel), math.sqrt(wall_reach2(physics.walls)))
        skin = NEIGHBOUR_SKIN * self.radius
        self.grid = make_cell_grid(*box, cell_size=self.radius + skin)
        self.neighbours = VerletList(self.grid, self.radius, skin)
        # modified dynamic walls: the fluid near each wall particle's ghost node
        mirrors = mirrors_density(physics.walls)
        self.ghosts = FollowingPointList(self.neighbours) if mirrors else None
        self.particles = particles
        self.ids = np.arange(particles.x.size)
        self.rest_x = particles.x.copy()
        self.bed_z = bed_z
        self.height = particles.z - bed_z
        self.rates = allocate_rates(particles.x.size)
        self._refresh_derived()
        self.steps = 0
        self.force_evaluations = 0

    def _refresh_derived(self) -> None:
        p = self.particles
        self.paddle = np.flatnonzero(p.kind == PADDLE)
        dynamic = isinstance(self.physics.walls, DynamicWalls)
        self.evolves = np.ones(p.x.size, dtype=np.bool_) if dynamic else p.kind == FLUID
        self.fixed_walls = p.kind == WALL  # whose pairs with each other the list leaves out
        self.half = Particles(*(a.copy() for a in p))  # the state the rates are evaluated at
        self.neighbours.invalidate()  # the list is of particle numbers
        self.rates_current = False  # whether self.rates are those of the present state

    def neighbour_list(self, particles: Particles) -> tuple[np.ndarray, np.ndarray]:
        """The neighbour list at these positions: one list serves both evaluations of a step
        and the steps after, until it could miss a pair (:class:`VerletList`). It holds no
        pair of two fixed wall particles: no term has one (a wall's density answers the fluid
        alone), and they are about a tenth of a flume's pairs."""
        return self.neighbours.update(particles.x, particles.z, self.fixed_walls)

    def _ghost_list(self, particles: Particles) -> tuple[np.ndarray, np.ndarray] | None:
        """The ghost list at these positions (after :meth:`neighbour_list`), or None: no
        modified dynamic walls."""
        if self.ghosts is None:
            return None
        p = particles
        return self.ghosts.update(p.x, p.z, lambda: ghost_nodes(p.x, p.z, p.kind, p.nx, p.nz))

    def _place_paddle(self, particles: Particles, t: float) -> None:
        if self.paddle.size == 0:
            return
        heights = self.height[self.paddle]
        particles.x[self.paddle] = self.rest_x[self.paddle] + self.motion.displacement(t, heights)
        particles.u[self.paddle] = self.motion.velocity(t, heights)

    def reorder(self) -> None:
        """Retire the fluid that left the domain, drain a draining basin, then sort all arrays
        by cell so that neighbours are near in memory."""
        self._retire_lost()
        p = self.particles
        if self.drain_zone is None:
            self.select(cell_order(self.grid, p.x, p.z))
            return
        kept = self._drain_basin()
        if self.return_zone is not None:
            drained = np.setdiff1d(np.arange(p.x.size), kept)
            self.particles = self._return_water(drained)
            kept = np.concatenate([kept, np.arange(p.x.size, p.x.size + drained.size)])
            p = self.particles
        self.select(kept[cell_order(self.grid, p.x[kept], p.z[kept])])

    def _return_water(self, drained: np.ndarray) -> Particles:
        """The particles with the drained ones placed again, on the free surface of the
        return zone: each one dx above the highest fluid particle within dx of the next
        column's centre line (columns in turn, so the water is spread), with that particle's
        velocity and density, and the drained particle's id (the overtopping line is told it
        is seaward again).

        Within dx, not within the column's own half dx either side: on a sloping surface a
        neighbour column's top can stand higher, and a particle put closer than dx to it
        carries a density that its packing does not have; continuity keeps that offset, and
        the water returned over a 20-wave run (a fifth of the flume's) compacted the
        column by several per cent (docs/validation/water_swelling.md)."""
        p = self.particles
        if drained.size == 0:
            self.reused_ids = np.zeros(0, dtype=np.int64)
            return p
        dx = self.spacing
        x_from, x_to = self.return_zone
        columns = max(1, int((x_to - x_from) / dx))
        fluid = np.flatnonzero(p.kind == FLUID)
        new = {name: [] for name in Particles._fields}
        placed_in: dict[int, int] = {}  # a column given more than one stacks them
        for k in drained:
            slot = self.return_column % columns
            x0 = x_from + (slot + 0.5) * dx
            self.return_column += 1
            placed_in[slot] = placed_in.get(slot, 0) + 1
            column = fluid[np.abs(p.x[fluid] - x0) < dx]
            if column.size == 0:
                column = fluid[np.argsort(np.abs(p.x[fluid] - x0))[:1]]
            top = column[np.argmax(p.z[column])]
            z0 = p.z[top] + placed_in[slot] * dx
            values = dict(x=x0, z=z0, u=p.u[top], w=p.w[top], rho=p.rho[top], m=p.m[k])
            values.update(kind=FLUID, nx=0.0, nz=0.0)
            for name in Particles._fields:
                new[name].append(values[name])
            self.returned_volume += float(p.m[k] / p.rho[k])
        self.returned_particles += drained.size
        self.reused_ids = self.ids[drained].copy()
        placed = Particles(
            *(
                np.concatenate([getattr(p, name), np.asarray(new[name], getattr(p, name).dtype)])
                for name in Particles._fields
            )
        )
        self.ids = np.concatenate([self.ids, self.reused_ids])
        self.rest_x = np.concatenate([self.rest_x, placed.x[p.x.size :]])
        self.height = np.concatenate([self.height, placed.z[p.x.size :] - self.bed_z])
        return placed

    def _drain_basin(self) -> np.ndarray:
        """The particles that stay: fluid that has fallen into a draining basin is removed
        and its volume counted (the overtopping line keeps it counted as overtopped)."""
        p = self.particles
        x_from, z_below = self.drain_zone
        drained = (p.kind == FLUID) & (p.x > x_from) & (p.z < z_below)
        if drained.any():
            self.drained_volume += float(np.sum(p.m[drained] / p.rho[drained]))
            self.drained_particles += int(np.count_nonzero(drained))
        return np.flatnonzero(~drained)

    def _retire_lost(self) -> None:
        """Make every fluid particle outside the domain box ``RETIRED``: parked at rest below
        the box, beyond the reach of anything inside it, and no longer integrated.

        A particle that leaks through a wall would otherwise fall for ever, ever faster: the
        neighbour list, rebuilt whenever some particle has moved half its skin, was then rebuilt
        at every step (half of each step of a dx = 0.05 m Saville run that had lost one,
        docs/benchmarks/profile_2026-12-16_46bac0f.md).
        The overtopping line keeps counting a retired particle where it was when it left; the
        summary counts it as lost, as before.
        """
        p = self.particles
        x_min, x_max, z_min, _ = self.box
        lost = np.flatnonzero((p.kind == FLUID) & outside(p, self.box))
        if lost.size:
            p.kind[lost] = RETIRED
            p.x[lost] = np.clip(np.nan_to_num(p.x[lost]), x_min, x_max)
            p.z[lost] = z_min - 2.0 * self.radius
            p.u[lost] = 0.0
            p.w[lost] = 0.0

    def select(self, order: np.ndarray) -> None:
        """Keep the particles ``order`` lists, in that order (every per-particle array)."""
        self.particles = Particles(*(a[order] for a in self.particles))
        self.ids, self.rest_x, self.height = self.ids[order], self.rest_x[order], self.height[order]
        self.rates = allocate_rates(order.size)
        self._refresh_derived()

    def state(self) -> dict[str, np.ndarray]:
        """Every per-particle array, for a checkpoint."""
        arrays = {f"particle_{name}": a.copy() for name, a in self.particles._asdict().items()}
        arrays.update(ids=self.ids.copy(), rest_x=self.rest_x.copy(), height=self.height.copy())
        arrays["drained"] = np.array(
            [
                self.drained_volume,
                self.drained_particles,
                self.returned_volume,
                self.returned_particles,
                self.return_column,
            ]
        )
        if self.before_step is not None:
            arrays["wavemaker"] = self.motion.state()
        return arrays

    def restore(self, arrays: dict[str, np.ndarray], steps: int, force_evaluations: int) -> None:
        """The state of a checkpoint (particles in the order they were saved in)."""
        fields = Particles._fields
        self.particles = Particles(*(np.ascontiguousarray(arrays[f"particle_{f}"]) for f in fields))
        self.ids, self.rest_x = arrays["ids"].copy(), arrays["rest_x"].copy()
        self.height = arrays["height"].copy()
        drained = arrays.get("drained", np.zeros(2))  # checkpoints before draining basins: none
        self.drained_volume, self.drained_particles = float(drained[0]), int(drained[1])
        if drained.size >= 5:  # checkpoints before the return: nothing returned
            self.returned_volume, self.returned_particles = float(drained[2]), int(drained[3])
            self.return_column = int(drained[4])
        if self.before_step is not None:
            self.motion.restore(arrays["wavemaker"])
        self.rates = allocate_rates(self.ids.size)
        self._refresh_derived()
        self.steps, self.force_evaluations = steps, force_evaluations

    @property
    def fresh(self) -> bool:
        """Whether the coming evaluation must depend on the present state alone: at the first
        step and wherever a checkpoint may be taken (right after a re-sort)."""
        return self.steps % REORDER_INTERVAL == 0

    def filter_density(self) -> None:
        """The case's density filter (Shepard or MLS) on the present state."""
        start, index = self.neighbour_list(self.particles)
        filter_density(
            self.density_filter[0], self.physics, self.particles, start, index, self.rates
        )
        self.rates_current = False

    def rates_and_timestep(self, t: float) -> float:
        """Rates at the current state and the stable step; applies the density filter when due.

        A one-evaluation scheme reuses the rates the previous step evaluated at its end state,
        except where they are stale (filtered densities, a re-sort) or a fresh evaluation is
        due: every REORDER_INTERVAL steps, as DualSPHysics's Verlet corrects every 40.
        """
        p = self.particles
        if self.density_filter and self.steps > 0 and self.steps % self.density_filter[1] == 0:
            self.filter_density()
        if self.scheme.evaluations == 2 or self.fresh or not self.rates_current:
            start, index = self.neighbour_list(p)
            self.rates = evaluate_rates(
                self.physics, p, start, index, self.rates, fresh=self.fresh,
                ghosts=self._ghost_list(p),
            )  # fmt: skip
            self.force_evaluations += 1
            self.rates_current = True
        r = self.rates
        return stable_timestep(
            self.physics.h, self.cfl, p.kind, r.ax, r.az, r.c, r.mu_max, self.evolves
        )

    def advance(self, t: float, dt: float) -> None:
        """One step from t to t + dt, the rates at t having been evaluated."""
        p, predicted, scheme = self.particles, self.half, self.scheme
        if self.before_step is not None:
            self.before_step(p, t, dt)
        rho0 = self.physics.eos.rho0
        scheme.predict(p, self.rates, dt, self.evolves, rho0, predicted)
        self._place_paddle(predicted, t + scheme.evaluated_at * dt)
        start, index = self.neighbour_list(predicted)
        self.rates = evaluate_rates(
            self.physics, predicted, start, index, self.rates, fresh=False,
            ghosts=self._ghost_list(predicted),
        )  # fmt: skip
        self.force_evaluations += 1
        scheme.finish(p, self.rates, dt, self.evolves, rho0, predicted)
        self._place_paddle(p, t + dt)
        # the leapfrog's rates were evaluated at the end state (its predicted velocities)
        self.rates_current = scheme.evaluations == 1
        self.steps += 1
        if self.steps % REORDER_INTERVAL == 0:
            self.reorder()


def outside(p: Particles, box: tuple[float, float, float, float]) -> np.ndarray:
    """Which particles are outside the box (x_min, x_max, z_min, z_max); NaN counts as out."""
    x_min, x_max, z_min, z_max = box
    return ~((p.x >= x_min) & (p.x <= x_max) & (p.z >= z_min) & (p.z <= z_max))
