"""A body-fitted 2D OpenFOAM mesh of a flume profile: vertical columns, horizontal rows, and a
bottom cell in each column cut to the exact bed segment.

Why this shape: rows that follow the bed and tilt over a steep structure face make spurious air
velocities at the still-water contact line in interFoam (v1912) and blow up even at rest; rows
kept horizontal through the free-surface band with the bed cells cut to the bed run stably. The
bed is never a staircase: each column's lowest cell has the column's bed segment as its floor,
and may have extra vertices on its sides where the neighbouring column's bed is lower.

The mesh is written directly as ``constant/polyMesh`` (points, faces, owner, neighbour,
boundary, faceZones): one layer of cells in y between the front and back ``empty`` patches.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sphflume.geometry.profile import FlumeProfile

# A row level closer than this fraction of the local row spacing to a bed point on a column
# line is left out of that line: it would only make a sliver edge.
_SLIVER = 0.25
# A column's bottom cell reaches at least this fraction of the local row spacing above the
# higher of its two bed points.
_MIN_BOTTOM = 0.5


@dataclass(frozen=True)
class MeshSpacing:
    """Cell sizes of a flume mesh (m).

    ``dx`` along x everywhere; ``dz_fine`` in z between ``fine_bottom`` and ``fine_top``
    (the free-surface band and the structure); ``dz_coarse`` below and above, with levels
    growing by at most ``growth`` from one row to the next between the two.
    """

    dx: float
    dz_fine: float
    dz_coarse: float
    fine_bottom: float
    fine_top: float
    growth: float = 1.2


@dataclass(frozen=True)
class Patch:
    name: str
    kind: str  # "patch", "wall" or "empty"
    faces: list[list[int]]


@dataclass(frozen=True)
class FlumeMesh:
    """Polygons of a 2D mesh and its faces, ready to be written as an OpenFOAM polyMesh."""

    points_xz: np.ndarray  # (n, 2)
    cells: list[list[int]]  # each a counter-clockwise polygon of point indices (x right, z up)
    internal: list[tuple[int, int, tuple[int, ...]]]  # (owner, neighbour, chain of points)
    boundary: dict[str, list[tuple[int, tuple[int, ...]]]]  # patch -> (cell, chain of points)
    zones: dict[str, list[int]]  # face zone -> indices into ``internal``

    @property
    def n_cells(self) -> int:
        return len(self.cells)

    def centres(self) -> np.ndarray:
        """Area centroids of the cells, (n_cells, 2)."""
        return np.array([_centroid(self.points_xz[c]) for c in self.cells])

    def water_fractions(self, level: float, x_range: tuple[float, float]) -> np.ndarray:
        """Fraction of each cell's area below ``level`` and inside ``x_range``."""
        out = np.empty(self.n_cells)
        for k, cell in enumerate(self.cells):
            polygon = self.points_xz[cell]
            whole = _area(polygon)
            wet = _clip(
                _clip(_clip(polygon, 1, level, below=True), 0, x_range[1], below=True),
                0,
                x_range[0],
                below=False,
            )
            out[k] = _area(wet) / whole if len(wet) >= 3 else 0.0
        return np.clip(out, 0.0, 1.0)


def row_levels(
    bottom: float, top: float, spacing: MeshSpacing, exact: tuple[float, ...]
) -> np.ndarray:
    """Horizontal row levels from ``bottom`` to ``top``: fine in the band, graded outside it,
    passing through every level of ``exact`` inside the band (the still-water level, the crest)."""
    lo = max(bottom, spacing.fine_bottom)
    hi = min(top, spacing.fine_top)
    anchors = sorted({lo, hi, *(z for z in exact if lo < z < hi)})
    band = [lo]
    for a, b in zip(anchors[:-1], anchors[1:], strict=True):
        n = max(1, int(np.ceil((b - a) / spacing.dz_fine - 1e-9)))
        band.extend(np.linspace(a, b, n + 1)[1:])
    below = _graded(lo, bottom, spacing.dz_fine, spacing.dz_coarse, spacing.growth)
    above = _graded(hi, top, spacing.dz_fine, spacing.dz_coarse, spacing.growth)
    return np.array(sorted({*below, *band, *above}))


def _graded(start: float, end: float, first: float, largest: float, growth: float) -> list[float]:
    """Levels from ``start`` towards ``end`` (either way), sizes growing from ``first`` to
    ``largest``, the last interval stretched to land on ``end``."""
    if start == end:
        return [start]
    sign = 1.0 if end > start else -1.0
    sizes, size, length = [], first, abs(end - start)
    while sum(sizes) < length - 1e-9:
        size = min(largest, size * growth)
        sizes.append(size)
    if len(sizes) > 1 and sum(sizes) - length > 0.5 * sizes[-1]:
        sizes.pop()
    sizes = np.array(sizes) * (length / sum(sizes))
    levels = [start + sign * s for s in np.concatenate([[0.0], np.cumsum(sizes)])]
    levels[-1] = end  # exactly, where a patch is found by its level
    return levels


def column_nodes(bed: np.ndarray, dx: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x of the column lines (every bed vertex among them) and the bed level just left and just
    right of each (they differ at a vertical step)."""
    xs = [bed[0, 0]]
    for x0, x1 in zip(bed[:-1, 0], bed[1:, 0], strict=True):
        if x1 > x0:
            n = max(1, int(np.ceil((x1 - x0) / dx - 1e-9)))
            xs.extend(np.linspace(x0, x1, n + 1)[1:])
    x = np.array(xs)
    left = np.empty_like(x)
    right = np.empty_like(x)
    for k, xk in enumerate(x):
        at = np.flatnonzero(bed[:, 0] == xk)
        if at.size:
            left[k], right[k] = bed[at[0], 1], bed[at[-1], 1]
        else:
            left[k] = right[k] = np.interp(xk, bed[:, 0], bed[:, 1])
    return x, left, right


def build_flume_mesh(
    profile: FlumeProfile,
    spacing: MeshSpacing,
    zone_lines: dict[str, float] | None = None,
) -> FlumeMesh:
    """The mesh of ``profile`` from the bed to ``profile.wall_top``.

    ``zone_lines`` names vertical column
    lines whose internal faces above the bed form a face zone (normals along +x), e.g. the
    overtopping line. Each zone line's x must be a bed vertex or is added as a column line.
    """
    zone_lines = zone_lines or {}
    swl = profile.still_water_level
    bed = _with_vertices(profile.bed, zone_lines.values())
    x, bed_left, bed_right = column_nodes(bed, spacing.dx)
    top = profile.wall_top
    levels = row_levels(float(min(bed[:, 1])), top, spacing, (swl, *bed[:, 1]))
    local = np.gradient(levels)
    points: list[tuple[float, float]] = []
    lines: list[list[tuple[float, int]]] = []  # per column line: (z, point index) ascending
    for xk, bl, br in zip(x, bed_left, bed_right, strict=True):
        beds = {bl, br}
        zs = sorted(
            beds
            | {
                z
                for z, dz in zip(levels, local, strict=True)
                if z > min(beds) and all(abs(z - b) > _SLIVER * dz for b in beds)
            }
        )
        line = []
        for z in zs:
            line.append((z, len(points)))
            points.append((float(xk), float(z)))
        lines.append(line)

    cells: list[list[int]] = []
    for i in range(len(x) - 1):
        floor_left, floor_right = bed_right[i], bed_left[i + 1]
        z_first = _bottom_cell_top(floor_left, floor_right, levels, local)
        if z_first is None:
            continue
        tops = [z_first, *(z for z in levels if z > z_first)]
        left_index, right_index = dict(lines[i]), dict(lines[i + 1])
        # the bottom cell: the bed segment, up the right line, across, down the left line
        polygon = [_point_at(lines[i], floor_left), _point_at(lines[i + 1], floor_right)]
        polygon += [p for z, p in lines[i + 1] if floor_right < z < z_first]
        polygon += [right_index[z_first], left_index[z_first]]
        polygon += [p for z, p in reversed(lines[i]) if floor_left < z < z_first]
        cells.append(polygon)
        for z0, z1 in zip(tops[:-1], tops[1:], strict=True):
            polygon = [left_index[z0], right_index[z0]]
            polygon += [p for z, p in lines[i + 1] if z0 < z < z1]
            polygon += [right_index[z1], left_index[z1]]
            polygon += [p for z, p in reversed(lines[i]) if z0 < z < z1]
            cells.append(polygon)

    xz = np.array(points)
    return _faces(xz, cells, x[0], top, zone_lines)


def _bottom_cell_top(
    floor_left: float, floor_right: float, levels: np.ndarray, local: np.ndarray
) -> float | None:
    """The level a column's bottom cell reaches: the first at least _MIN_BOTTOM of a row above
    the column's higher bed point (None: the column is under the top).

    Capping the bottom cells at the still-water level instead, so that at rest no cell holds
    both water and air, removes the spurious currents at the contact line in still water, but
    leaves thin cells and a triangle there in which interFoam (v1912) blew up under the first
    wave's run-up (t = 9 s, dx 0.1 m); the cells as here ran through.
    """
    highest = max(floor_left, floor_right)
    above = [
        z
        for z, dz in zip(levels, local, strict=True)
        if z > highest and z >= highest + _MIN_BOTTOM * dz
    ]
    return float(above[0]) if above else None


def _with_vertices(bed: np.ndarray, xs) -> np.ndarray:
    """The bed with a vertex added at each x of ``xs`` that is not one already."""
    out = bed
    for x0 in xs:
        if np.any(np.isclose(out[:, 0], x0, rtol=0.0, atol=1e-12)):
            continue
        k = int(np.searchsorted(out[:, 0], x0))
        z0 = float(np.interp(x0, out[:, 0], out[:, 1]))
        out = np.insert(out, k, [x0, z0], axis=0)
    return out


def _point_at(line: list[tuple[float, int]], z: float) -> int:
    for zk, p in line:
        if zk == z:
            return p
    raise ValueError(f"no point at z = {z} on a column line")


def _faces(xz, cells, x_start, top, zone_lines) -> FlumeMesh:
    """Internal faces (each the run of consecutive polygon edges that two cells share, so that
    two cells never have two faces between them) and boundary faces, in OpenFOAM's order."""
    other: dict[tuple[int, int], int] = {}  # directed edge (a, b) of a cell -> that cell
    for c, polygon in enumerate(cells):
        for a, b in zip(polygon, polygon[1:] + polygon[:1], strict=True):
            other[(a, b)] = c
    internal: list[tuple[int, int, tuple[int, ...]]] = []
    boundary: dict[str, list[tuple[int, tuple[int, ...]]]] = {
        "inlet": [],
        "atmosphere": [],
        "walls": [],
    }
    for c, polygon in enumerate(cells):
        runs = _edge_runs(polygon, [other.get((b, a)) for a, b in _edges(polygon)])
        for neighbour, chain in runs:
            if neighbour is None:
                for a, b in zip(chain[:-1], chain[1:], strict=True):
                    name = _patch_of(xz[a], xz[b], x_start, top)
                    boundary[name].append((c, (a, b)))
            elif neighbour > c:
                internal.append((c, neighbour, tuple(chain)))
    internal.sort(key=lambda f: (f[0], f[1]))
    zones = {
        name: [k for k, (_, _, chain) in enumerate(internal) if all(xz[p, 0] == x0 for p in chain)]
        for name, x0 in zone_lines.items()
    }
    return FlumeMesh(xz, cells, internal, boundary, zones)


def _edges(polygon: list[int]) -> list[tuple[int, int]]:
    return list(zip(polygon, polygon[1:] + polygon[:1], strict=True))


def _edge_runs(polygon: list[int], across: list[int | None]) -> list[tuple[int | None, list[int]]]:
    """The polygon's boundary cut into runs of consecutive edges with the same cell across
    (None: the flume's boundary), each as its chain of points, counter-clockwise."""
    n = len(polygon)
    first = next((k for k in range(n) if across[k] != across[k - 1]), 0)
    runs: list[tuple[int | None, list[int]]] = []
    for step in range(n):
        k = (first + step) % n
        a, b = polygon[k], polygon[(k + 1) % n]
        if runs and runs[-1][0] == across[k] and runs[-1][1][-1] == a and step > 0:
            runs[-1][1].append(b)
        else:
            runs.append((across[k], [a, b]))
    return runs


def _patch_of(pa, pb, x_start, top) -> str:
    if pa[0] == pb[0] == x_start:
        return "inlet"
    if pa[1] == pb[1] == top:
        return "atmosphere"
    return "walls"


def write_polymesh(mesh: FlumeMesh, folder: Path, thickness: float) -> None:
    """Write ``mesh`` as ``folder/constant/polyMesh``, extruded ``thickness`` along y."""
    out = folder / "constant" / "polyMesh"
    out.mkdir(parents=True, exist_ok=True)
    n = len(mesh.points_xz)
    xyz = np.zeros((2 * n, 3))
    xyz[:n, 0] = xyz[n:, 0] = mesh.points_xz[:, 0]
    xyz[n:, 1] = thickness
    xyz[:n, 2] = xyz[n:, 2] = mesh.points_xz[:, 1]

    faces: list[list[int]] = []
    owners: list[int] = []
    neighbours: list[int] = []
    for c0, c1, chain in mesh.internal:
        faces.append(_side(chain, n))
        owners.append(c0)
        neighbours.append(c1)
    patches: list[tuple[str, str, int, int]] = []
    for name, kind in (
        ("inlet", "patch"),
        ("atmosphere", "patch"),
        ("walls", "wall"),
    ):
        start = len(faces)
        for c, chain in mesh.boundary[name]:
            faces.append(_side(chain, n))
            owners.append(c)
        patches.append((name, kind, len(faces) - start, start))
    start = len(faces)
    for c, polygon in enumerate(mesh.cells):
        faces.append(list(polygon))  # counter-clockwise in (x, z): normal along -y, out of y = 0
        owners.append(c)
        faces.append([p + n for p in reversed(polygon)])
        owners.append(c)
    patches.append(("frontAndBack", "empty", len(faces) - start, start))

    note = f"cells {mesh.n_cells}"
    _write_list(
        out / "points", "vectorField", "points", [f"({x:.9g} {y:.9g} {z:.9g})" for x, y, z in xyz]
    )
    _write_list(
        out / "faces", "faceList", "faces", [f"{len(f)}({' '.join(map(str, f))})" for f in faces]
    )
    _write_list(out / "owner", "labelList", "owner", [str(o) for o in owners], note)
    _write_list(out / "neighbour", "labelList", "neighbour", [str(c) for c in neighbours], note)
    _write_boundary(out / "boundary", patches)
    _write_zones(out / "faceZones", mesh.zones)


def _side(chain: tuple[int, ...], n: int) -> list[int]:
    """The y-extruded face of a chain of points p0 -> pk (counter-clockwise round its owner,
    n points to a plane): p0, the chain on the back plane, pk back to p1 on the front; its
    normal points out of the owner."""
    return [chain[0], *(p + n for p in chain), *reversed(chain[1:])]


def foam_header(cls: str, obj: str, location: str | None = None, note: str | None = None) -> str:
    """The FoamFile header every OpenFOAM dictionary starts with."""
    lines = [
        "FoamFile",
        "{",
        "    version     2.0;",
        "    format      ascii;",
        f"    class       {cls};",
    ]
    if note:
        lines.append(f'    note        "{note}";')
    if location:
        lines.append(f'    location    "{location}";')
    lines += [f"    object      {obj};", "}", "// written by sphflume export openfoam", ""]
    return "\n".join(lines) + "\n"


def _write_list(path: Path, cls: str, obj: str, items: list[str], note: str | None = None) -> None:
    body = f"{len(items)}\n(\n" + "\n".join(items) + "\n)\n"
    path.write_text(foam_header(cls, obj, "constant/polyMesh", note) + body, encoding="ascii")


def _write_boundary(path: Path, patches: list[tuple[str, str, int, int]]) -> None:
    entries = []
    for name, kind, count, start in patches:
        group = "\n        inGroups    List<word> 1(wall);" if kind == "wall" else ""
        entries.append(
            f"    {name}\n    {{\n        type        {kind};{group}\n"
            f"        nFaces      {count};\n        startFace   {start};\n    }}"
        )
    _write_list(path, "polyBoundaryMesh", "boundary", entries)


def _write_zones(path: Path, zones: dict[str, list[int]]) -> None:
    entries = [
        f"{name}\n{{\n    type faceZone;\nfaceLabels List<label> {len(faces)}\n(\n"
        + "\n".join(map(str, faces))
        + f"\n);\nflipMap List<bool> {len(faces)}({' '.join('0' for _ in faces)});\n}}"
        for name, faces in zones.items()
    ]
    _write_list(path, "regIOobject", "faceZones", entries)


def _area(polygon: np.ndarray) -> float:
    x, z = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))


def _centroid(polygon: np.ndarray) -> np.ndarray:
    x, z = polygon[:, 0], polygon[:, 1]
    cross = x * np.roll(z, -1) - np.roll(x, -1) * z
    area = 0.5 * cross.sum()
    return np.array(
        [((x + np.roll(x, -1)) * cross).sum(), ((z + np.roll(z, -1)) * cross).sum()]
    ) / (6.0 * area)


def _clip(polygon: np.ndarray, axis: int, value: float, below: bool) -> np.ndarray:
    """Sutherland-Hodgman: the part of a polygon on one side of the line coordinate = value."""
    if len(polygon) == 0:
        return polygon
    inside = (polygon[:, axis] <= value) if below else (polygon[:, axis] >= value)
    out = []
    for k in range(len(polygon)):
        p, q = polygon[k], polygon[(k + 1) % len(polygon)]
        ip, iq = inside[k], inside[(k + 1) % len(polygon)]
        if ip:
            out.append(p)
        if ip != iq:
            t = (value - p[axis]) / (q[axis] - p[axis])
            out.append(p + t * (q - p))
    return np.array(out).reshape(-1, 2)
