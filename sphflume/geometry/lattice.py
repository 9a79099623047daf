"""Initial particle layouts: a square fluid lattice below still water, wall particles on the solids.

Kinds: 0 = fluid, 1 = fixed wall, 2 = paddle (moving wall); a run adds 3 = retired, a fluid
particle that left the domain (see :meth:`sphflume.simulation.model.Model.reorder`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from sphflume.geometry.profile import FlumeProfile

FLUID, WALL, PADDLE, RETIRED = 0, 1, 2, 3
KIND_NAMES = {FLUID: "fluid", WALL: "wall", PADDLE: "paddle"}


@dataclass(frozen=True)
class Lattice:
    """Particle positions of a new run; wall particles carry their inward unit normal.

    ``x``, ``z``: positions (m); ``kind``: 0 fluid, 1 wall, 2 paddle; ``normal_x``, ``normal_z``:
    inward wall normal (0 for fluid); ``layer``: wall layer index (0 on the solid line);
    ``mirror_x``, ``mirror_z``: from a wall particle to its mirror image through the solid
    surface, twice the way to the surface's nearest point (0 for fluid).
    """

    x: np.ndarray
    z: np.ndarray
    kind: np.ndarray
    normal_x: np.ndarray
    normal_z: np.ndarray
    layer: np.ndarray
    mirror_x: np.ndarray
    mirror_z: np.ndarray

    @property
    def count(self) -> dict[str, int]:
        counts = {name: int(np.count_nonzero(self.kind == k)) for k, name in KIND_NAMES.items()}
        counts["total"] = int(self.kind.size)
        return counts


@dataclass(frozen=True)
class WallLine:
    """A polyline of solid wall, traversed with the fluid on its left."""

    points: np.ndarray
    kind: int


def wall_lines(profile: FlumeProfile, moving_paddle: bool, paddle_travel: float) -> list[WallLine]:
    """The solid outline as polylines with the fluid on their left.

    A moving paddle is a separate vertical line at the paddle's rest position, and the bed extends
    behind it by ``paddle_travel`` so the paddle never uncovers the bed.
    """
    bed = profile.bed
    top = profile.wall_top
    x0, z0 = bed[0]
    x1, z1 = bed[-1]
    tail = [(x1, top)] if top > z1 else []
    if moving_paddle:
        start = [(x0 - paddle_travel, z0)] if paddle_travel > 0.0 else []
        fixed = np.array(start + [tuple(p) for p in bed] + tail, dtype=float)
        paddle = np.array([(x0, z0), (x0, top)], dtype=float)
        return [WallLine(fixed, WALL), WallLine(paddle[::-1], PADDLE)]
    head = [(x0, top)] if top > z0 else []
    fixed = np.array(head + [tuple(p) for p in bed] + tail, dtype=float)
    return [WallLine(fixed, WALL)]


def sample_polyline(
    points: np.ndarray, spacing: float, centred: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Points along a polyline at a spacing of at most ``spacing``, corners included once.
    ``centred`` puts each segment's points at the middles of its pieces and leaves the
    corners out: on a wall along the fluid lattice, the lattice's own continuation.

    Returns positions (n, 2) and inward (left-hand) unit normals (n, 2); a corner takes the
    normalised mean of its two segments' normals.
    """
    segments = np.diff(points, axis=0)
    lengths = np.hypot(segments[:, 0], segments[:, 1])
    keep = lengths > 0.0
    points = np.vstack([points[:1], points[1:][keep]])
    segments, lengths = segments[keep], lengths[keep]
    tangents = segments / lengths[:, None]
    normals = np.column_stack([-tangents[:, 1], tangents[:, 0]])
    positions, point_normals = ([], []) if centred else ([points[:1]], [normals[:1]])
    for i, (segment, length) in enumerate(zip(segments, lengths, strict=True)):
        pieces = max(1, int(np.ceil(length / spacing - 1e-9)))
        s = np.arange(1, pieces + 1)[:, None] / pieces
        if centred:
            s = s - 0.5 / pieces
        positions.append(points[i] + s * segment)
        seg_normals = np.repeat(normals[i : i + 1], len(s), axis=0)
        if i + 1 < len(segments) and not centred:
            corner = normals[i] + normals[i + 1]
            norm = np.hypot(*corner)
            seg_normals[-1] = corner / norm if norm > 1e-12 else normals[i]
        point_normals.append(seg_normals)
    return np.vstack(positions), np.vstack(point_normals)


def distance_to_polyline(x: np.ndarray, z: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Shortest distance of each point (x, z) to a polyline."""
    best = np.full(x.shape, np.inf)
    for (ax, az), (bx, bz) in zip(points[:-1], points[1:], strict=True):
        ex, ez = bx - ax, bz - az
        length2 = ex * ex + ez * ez
        if length2 == 0.0:
            t = np.zeros_like(x)
        else:
            t = np.clip(((x - ax) * ex + (z - az) * ez) / length2, 0.0, 1.0)
        best = np.minimum(best, np.hypot(x - (ax + t * ex), z - (az + t * ez)))
    return best


def fluid_lattice(profile: FlumeProfile, lines: list[WallLine], dx: float) -> np.ndarray:
    """Fluid particles at the centres of a square grid of spacing dx aligned with the paddle.

    A particle is kept when it lies inside the water's x range, above the bed, below still water,
    and at least dx/2 from every wall line.
    """
    x_lo, x_hi = profile.water_x_range
    z_lo = float(profile.bed[:, 1].min())
    x0, z0 = profile.bed[0]
    i_lo = int(np.floor((x_lo - x0) / dx))
    i_hi = int(np.ceil((x_hi - x0) / dx))
    j_lo = int(np.floor((z_lo - z0) / dx))
    j_hi = int(np.ceil((profile.still_water_level - z0) / dx))
    xs = x0 + (np.arange(i_lo, i_hi) + 0.5) * dx
    zs = z0 + (np.arange(j_lo, j_hi) + 0.5) * dx
    gx, gz = np.meshgrid(xs, zs, indexing="ij")
    gx, gz = gx.ravel(), gz.ravel()
    bed = profile.bed_levels(gx)
    inside = (gx > x_lo) & (gx < x_hi) & (gz > bed) & (gz < profile.still_water_level)
    gx, gz = gx[inside], gz[inside]
    clear = np.ones(gx.shape, dtype=bool)
    tolerance = 1e-9 * dx
    for line in lines:
        clear &= distance_to_polyline(gx, gz, line.points) >= 0.5 * dx - tolerance
    return np.column_stack([gx[clear], gz[clear]])


class WallParticles(NamedTuple):
    positions: np.ndarray
    normals: np.ndarray
    kinds: np.ndarray
    layers: np.ndarray
    mirrors: np.ndarray


def wall_particles(
    lines: list[WallLine],
    spacing: float,
    layers: int,
    set_back: float = 0.0,
    fill_corners: bool = False,
) -> WallParticles:
    """Wall particles along each line, ``set_back`` behind it; extra layers are stacked
    outwards, one spacing apart. With ``fill_corners`` they sit at the middles of each
    segment's pieces (:func:`sample_polyline`, ``centred``, no particle on a corner), the
    wedge behind each corner that turns towards the fluid by :data:`FILLED_TURN` or more is
    filled (:func:`corner_fill`), and none is left within half a spacing of another: a square
    tank's walls are then the fluid lattice continued."""
    parts = []
    for line in lines:
        points, line_normals = sample_polyline(line.points, spacing, centred=fill_corners)
        fills = []
        if fill_corners:
            for corner, incoming, outgoing in sharp_corners(line.points):
                fills.append(corner_fill(corner, incoming, outgoing, spacing, layers, set_back))
        for layer in range(layers):
            depth = set_back + layer * spacing
            mirrors = 2 * depth * line_normals
            parts.append((points - depth * line_normals, line_normals, line.kind, layer, mirrors))
        for corner, fill, fill_layers in fills:
            bisector = (corner - fill) / np.hypot(*(corner - fill).T)[:, None]
            parts.append((fill, bisector, line.kind, fill_layers, 2.0 * (corner - fill)))
    walls = WallParticles(
        np.vstack([part[0] for part in parts]),
        np.vstack([part[1] for part in parts]),
        np.concatenate([np.full(len(part[0]), part[2], dtype=np.int8) for part in parts]),
        np.concatenate([np.broadcast_to(part[3], len(part[0])).astype(np.int8) for part in parts]),
        np.vstack([part[4] for part in parts]),
    )
    if not fill_corners:
        return walls
    # the layers of the two sides of a convex corner overlap behind it; on the lattice they
    # fall on the same points, twice the wall's mass there
    keep = spaced_apart(walls.positions, 0.5 * spacing)
    return WallParticles(*(array[keep] for array in walls))


def spaced_apart(positions: np.ndarray, distance: float) -> np.ndarray:
    """Which points to keep so that none is within ``distance`` of one kept before it."""
    cells = np.floor(positions / distance).astype(np.int64)
    kept: dict[tuple[int, int], list[int]] = {}
    keep = np.zeros(len(positions), dtype=bool)
    for i, (cx, cz) in enumerate(cells):
        near = [
            k for ox in (-1, 0, 1) for oz in (-1, 0, 1) for k in kept.get((cx + ox, cz + oz), ())
        ]
        gaps = np.hypot(*(positions[near] - positions[i]).T) if near else np.array([np.inf])
        if gaps.min() >= distance * (1.0 - 1e-9):
            keep[i] = True
            kept.setdefault((cx, cz), []).append(i)
    return keep


# a corner turning towards the fluid by this much (radians) or more leaves a wedge behind it
# between its two sides' layers, open at the deepest layer by this angle times its depth (a
# tenth of a spacing at 4 layers): the square corners of a tank, a basin or a flume's end
# wall, and the toe of a structure on a beach, where water got into the wedge
FILLED_TURN = math.radians(2.0)


def sharp_corners(points: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The corners of a polyline (fluid on its left) that turn left by :data:`FILLED_TURN`
    or more: (corner, the incoming segment's direction, the outgoing one's)."""
    corners = []
    for before, corner, after in zip(points[:-2], points[1:-1], points[2:], strict=True):
        t1, t2 = corner - before, after - corner
        t1, t2 = t1 / np.hypot(*t1), t2 / np.hypot(*t2)
        if turn(t1, t2) >= FILLED_TURN:
            corners.append((corner, t1, t2))
    return corners


def turn(t1: np.ndarray, t2: np.ndarray) -> float:
    """The angle (radians) from direction t1 to t2, positive to the left (towards the fluid)."""
    return math.atan2(t1[0] * t2[1] - t1[1] * t2[0], float(t1 @ t2))


def corner_fill(
    corner: np.ndarray,
    incoming: np.ndarray,
    outgoing: np.ndarray,
    spacing: float,
    layers: int,
    set_back: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Wall particles in the wedge behind a corner that neither side's layers cover: on the
    incoming side's rows (corner + u incoming - v n_in, u and v in set_back + (0 .. layers-1)
    spacing: a square grid for a square corner), past the corner along the incoming side and
    short of it along the outgoing one, no deeper behind the outgoing side than its deepest
    layer. Returns the corner, the positions and the layer of each (the deeper of its two
    depths)."""
    depths = set_back + spacing * np.arange(layers)
    u, v = (grid.ravel() for grid in np.meshgrid(depths, depths, indexing="ij"))
    inward_in = np.array([-incoming[1], incoming[0]])
    inward_out = np.array([-outgoing[1], outgoing[0]])
    offsets = u[:, None] * incoming - v[:, None] * inward_in
    behind_out = -(offsets @ inward_out)
    inside = (offsets @ outgoing < 0.0) & (behind_out <= depths[-1] + 1e-9 * spacing)
    depth = np.maximum(v, behind_out)[inside]
    layer = np.minimum(np.round((depth - set_back) / spacing), layers - 1)
    return corner, corner + offsets[inside], layer


def build_lattice(
    profile: FlumeProfile,
    dx: float,
    *,
    moving_paddle: bool,
    paddle_travel: float = 0.0,
    wall_layers: int = 1,
    wall_set_back: float = 0.0,
    fill_corners: bool = False,
) -> Lattice:
    """The initial particles of a flume: fluid lattice plus wall (and paddle) particles."""
    lines = wall_lines(profile, moving_paddle, paddle_travel)
    fluid = fluid_lattice(profile, lines, dx)
    walls = wall_particles(lines, dx, wall_layers, wall_set_back, fill_corners)
    none = np.zeros(len(fluid))
    return Lattice(
        x=np.concatenate([fluid[:, 0], walls.positions[:, 0]]),
        z=np.concatenate([fluid[:, 1], walls.positions[:, 1]]),
        kind=np.concatenate([np.zeros(len(fluid), dtype=np.int8), walls.kinds]),
        normal_x=np.concatenate([none, walls.normals[:, 0]]),
        normal_z=np.concatenate([none, walls.normals[:, 1]]),
        layer=np.concatenate([none.astype(np.int8), walls.layers]),
        mirror_x=np.concatenate([none, walls.mirrors[:, 0]]),
        mirror_z=np.concatenate([none, walls.mirrors[:, 1]]),
    )
