"""Particle snapshots for ParaView: one VTU file per output time, gathered by a ``.pvd`` collection.

File layout
-----------
A snapshot is a VTK XML unstructured grid written with meshio (binary, zlib-compressed). The
flume is 2D in the x–z plane, so a particle at ``(x, z)`` becomes the point ``(x, 0, z)`` and each
point gets one ``VTK_VERTEX`` cell (ParaView then renders and filters particles without a
``Glyph``). Point data arrays, whose names are a contract with post-processing scripts:

========== ====== ============ ===========================================
name       comps  units        meaning
========== ====== ============ ===========================================
velocity   3      m/s          ``(u, 0, w)``
pressure   1      Pa           pressure
density    1      kg/m^3       density
kind       1      1            particle kind code, see :data:`PARTICLE_KINDS`
========== ====== ============ ===========================================

plus any ``extra`` arrays.

Metadata
--------
meshio 5.3 writes no field data at all, so the file is completed afterwards (in the same atomic
write) with a ``<FieldData>`` block that VTK's ``vtkXMLUnstructuredGridReader`` reads back:

* ``TimeValue`` (Float64, 1 tuple): simulated time in seconds. ParaView uses this name as the
  time of a file opened on its own.
* every array with a known unit (``Points`` m, ``velocity`` m/s, ``pressure`` Pa, ``density``
  kg/m^3) carries VTK's per-array ``UNITS_LABEL`` information key (``<InformationKey
  name="UNITS_LABEL" location="vtkDataArray">``), read back with
  ``array.GetInformation().Get(vtkDataArray.UNITS_LABEL())``.

String field data (a ``units`` table) would be the more visible record, but meshio's own reader
rejects String arrays, and users read these files with meshio as well as with ParaView.
``kind`` codes: 0 = fluid, 1 = wall, 2 = paddle, 3 = retired (fluid that left the domain,
parked at rest below it).
"""

from __future__ import annotations

import math
import os
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from typing import NamedTuple
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np
from numpy.typing import ArrayLike

from sphflume.output.atomic import atomic_path, atomic_write_text

__all__ = [
    "PARTICLE_KINDS",
    "UNITS",
    "PvdCollection",
    "PvdEntry",
    "read_pvd",
    "write_snapshot",
]

#: Integer code of each particle kind in the ``kind`` array.
PARTICLE_KINDS: dict[str, int] = {"fluid": 0, "wall": 1, "paddle": 2, "retired": 3}

#: Units of the coordinates, the time and the fixed point data arrays ("1": dimensionless).
UNITS: dict[str, str] = {
    "Points": "m",
    "TimeValue": "s",
    "velocity": "m/s",
    "pressure": "Pa",
    "density": "kg/m^3",
    "kind": "1",
}

_FIXED_ARRAYS = ("velocity", "pressure", "density", "kind")
# meshio writes attribute values unescaped, so names are restricted to characters that need no
# escaping in XML; "=" is excluded because it separates name and unit in the ``units`` array.
_ARRAY_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*")
_SNAPSHOT_FOLDER = "snapshots"


# --------------------------------------------------------------------------------------------
# Single snapshot
# --------------------------------------------------------------------------------------------


def _column(values: ArrayLike, name: str, n: int | None) -> np.ndarray:
    """Return ``values`` as a 1D float64 array, checking its length against ``n`` if given."""
    array = np.asarray(values, dtype=np.float64)
    if array.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {array.shape}")
    if n is not None and array.shape[0] != n:
        raise ValueError(f"{name} has {array.shape[0]} values, expected {n}")
    return array


def _kind_codes(kind: ArrayLike, n: int) -> np.ndarray:
    """Return the particle kinds as int32 codes, rejecting non-integers and unknown codes."""
    raw = np.asarray(kind)
    if raw.shape != (n,):
        raise ValueError(f"kind must have shape ({n},), got {raw.shape}")
    with np.errstate(invalid="ignore"):  # NaN or huge floats: rejected just below
        codes = raw.astype(np.int32)
    if not np.array_equal(codes, raw):
        raise ValueError("kind must hold integer codes")
    unknown = np.setdiff1d(codes, list(PARTICLE_KINDS.values()))
    if unknown.size:
        raise ValueError(f"unknown particle kind codes {unknown.tolist()}; known: {PARTICLE_KINDS}")
    return codes


def _extra_array(name: str, values: ArrayLike, n: int) -> np.ndarray:
    """Validate one extra point array; in-plane (n, 2) vectors become (x, 0, z) like velocity."""
    if not _ARRAY_NAME.fullmatch(name):
        raise ValueError(f"extra array name {name!r} must match {_ARRAY_NAME.pattern}")
    if name in _FIXED_ARRAYS or name in UNITS:
        raise ValueError(f"extra array name {name!r} is reserved")
    array = np.asarray(values)
    if array.dtype == np.bool_:
        array = array.astype(np.uint8)  # VTK XML has no boolean type
    if array.dtype.kind not in "iuf":
        raise TypeError(f"extra array {name!r} has unsupported dtype {array.dtype}")
    if array.ndim not in (1, 2) or array.shape[0] != n:
        raise ValueError(f"extra array {name!r} must have shape ({n},) or ({n}, k)")
    if array.ndim == 2 and array.shape[1] == 2:
        zeros = np.zeros_like(array[:, 0])
        array = np.column_stack([array[:, 0], zeros, array[:, 1]])
    return np.ascontiguousarray(array)


def _field_data_xml(time: float, units: Mapping[str, str]) -> str:
    """The ``<FieldData>`` block: the simulated time as ``TimeValue``."""
    return "".join(
        [
            "<FieldData>",
            '<DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">',
            repr(float(time)),
            "</DataArray>",
            "</FieldData>",
        ]
    )


def _units_label(unit: str) -> ET.Element:
    """VTK's per-array ``UNITS_LABEL`` information key, as vtkXMLWriter writes it."""
    element = ET.Element("InformationKey", name="UNITS_LABEL", location="vtkDataArray")
    element.text = unit
    element.tail = "\n"
    return element


def _add_metadata(path: Path, time: float, units: Mapping[str, str]) -> None:
    """Insert field data and per-array unit keys into the VTU file meshio wrote at ``path``."""
    tree = ET.parse(path)
    grid = tree.getroot().find("UnstructuredGrid")
    if grid is None:  # would mean meshio changed its output layout
        raise RuntimeError(f"{path}: no <UnstructuredGrid> element in meshio's output")
    for section in ("Piece/Points", "Piece/PointData"):
        for array in grid.iterfind(f"{section}/DataArray"):
            unit = units.get(array.get("Name", ""), "")
            if unit:
                # vtkXMLWriter puts the key after the array's data; the reader expects the same.
                array.append(_units_label(unit))
    field_data = ET.fromstring(_field_data_xml(time, units))
    field_data.tail = "\n"
    grid.insert(0, field_data)
    tree.write(path, encoding="utf-8", xml_declaration=True)


def write_snapshot(
    path: str | os.PathLike[str],
    time: float,
    x: ArrayLike,
    z: ArrayLike,
    u: ArrayLike,
    w: ArrayLike,
    pressure: ArrayLike,
    density: ArrayLike,
    kind: ArrayLike,
    extra: Mapping[str, ArrayLike] | None = None,
    *,
    extra_units: Mapping[str, str] | None = None,
) -> Path:
    """Write one particle snapshot as a VTU file, atomically.

    Parameters
    ----------
    path
        Destination ``.vtu`` file; its folder must exist.
    time
        Simulated time [s], stored as the ``TimeValue`` field data.
    x, z
        Particle positions [m] in the flume's x–z plane, shape ``(n,)``.
    u, w
        Velocity components [m/s] along x and z, shape ``(n,)``.
    pressure
        Pressure [Pa], shape ``(n,)``.
    density
        Density [kg/m^3], shape ``(n,)``.
    kind
        Integer particle kinds, shape ``(n,)``: codes of :data:`PARTICLE_KINDS`.
    extra
        Additional point arrays by name, shape ``(n,)`` or ``(n, k)``. An ``(n, 2)`` array is an
        in-plane vector ``(x, z)`` and is written with 3 components ``(x, 0, z)``.
    extra_units
        Units of the extra arrays by name, recorded in the file's metadata.

    Returns
    -------
    Path
        The written file.
    """
    if not math.isfinite(time):
        raise ValueError(f"time must be finite, got {time}")
    xs = _column(x, "x", None)
    n = xs.shape[0]
    named = {"z": z, "u": u, "w": w, "pressure": pressure, "density": density}
    columns = {name: _column(values, name, n) for name, values in named.items()}
    zeros = np.zeros(n)
    point_data: dict[str, np.ndarray] = {
        "velocity": np.column_stack([columns["u"], zeros, columns["w"]]),
        "pressure": columns["pressure"],
        "density": columns["density"],
        "kind": _kind_codes(kind, n),
    }
    units = dict(UNITS)
    extra_units = dict(extra_units or {})
    for name, values in (extra or {}).items():
        point_data[name] = _extra_array(name, values, n)
        units[name] = extra_units.pop(name, "")
    if extra_units:
        raise ValueError(f"extra_units given for arrays not in extra: {sorted(extra_units)}")

    mesh = meshio.Mesh(
        points=np.column_stack([xs, zeros, columns["z"]]),
        cells=[("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))] if n else [],
        point_data=point_data,
    )
    target = Path(path)
    with atomic_path(target) as temporary:
        meshio.write(temporary, mesh, file_format="vtu", binary=True, compression="zlib")
        _add_metadata(temporary, time, units)
    return target


# --------------------------------------------------------------------------------------------
# Time series collection
# --------------------------------------------------------------------------------------------


class PvdEntry(NamedTuple):
    """One dataset of a ``.pvd`` collection."""

    time: float
    """Simulated time [s] (the ``timestep`` attribute)."""
    file: str
    """Path of the VTU file relative to the ``.pvd`` file's folder, with ``/`` separators."""


def read_pvd(path: str | os.PathLike[str]) -> list[PvdEntry]:
    """Read the datasets listed in a ``.pvd`` collection file, in file order.

    Parameters
    ----------
    path
        The ``.pvd`` file.

    Returns
    -------
    list of PvdEntry
        Time and relative file of each ``<DataSet>``.
    """
    root = ET.parse(path).getroot()
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        raise ValueError(f"{path} is not a VTK collection (.pvd) file")
    return [
        PvdEntry(float(dataset.get("timestep", "0")), dataset.get("file", ""))
        for dataset in root.iter("DataSet")
    ]


def _pvd_text(entries: list[PvdEntry]) -> str:
    """The complete ``.pvd`` file listing ``entries``."""
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
        "  <Collection>",
    ]
    lines += [
        f'    <DataSet timestep="{entry.time!r}" group="" part="0" file={quoteattr(entry.file)}/>'
        for entry in entries
    ]
    lines += ["  </Collection>", "</VTKFile>", ""]
    return "\n".join(lines)


class PvdCollection:
    """A growing time series of particle snapshots that ParaView can open at any moment.

    Snapshots go to ``<folder>/snapshots/<name>_NNNNNN.vtu`` and are listed in
    ``<folder>/<name>.pvd``. The snapshot is written before the ``.pvd`` is rewritten (both
    atomically), so the collection never references a missing or partial file.

    Parameters
    ----------
    folder
        Output folder; created if missing.
    name
        Base name of the ``.pvd`` file and of the snapshots.
    overwrite
        If a collection of this name already exists: ``False`` raises ``FileExistsError`` (use
        :meth:`resume` to continue it), ``True`` deletes its snapshots and starts afresh.
    """

    def __init__(
        self, folder: str | os.PathLike[str], name: str = "particles", *, overwrite: bool = False
    ) -> None:
        if not _ARRAY_NAME.fullmatch(name):
            raise ValueError(f"collection name {name!r} must match {_ARRAY_NAME.pattern}")
        self._folder = Path(folder)
        self._name = name
        self._entries: list[PvdEntry] = []
        self._next_index = 0
        if self.pvd_path.exists():
            if not overwrite:
                raise FileExistsError(
                    f"{self.pvd_path} exists; use PvdCollection.resume() or overwrite=True"
                )
            self._entries = read_pvd(self.pvd_path)
            self.truncate_after(-math.inf)
        (self._folder / _SNAPSHOT_FOLDER).mkdir(parents=True, exist_ok=True)
        self._write_pvd()

    @classmethod
    def resume(
        cls,
        folder: str | os.PathLike[str],
        name: str = "particles",
        *,
        after: float | None = None,
    ) -> PvdCollection:
        """Continue an existing collection, e.g. when a run restarts from a checkpoint.

        Parameters
        ----------
        folder
            Output folder holding ``<name>.pvd``.
        name
            Base name of the collection.
        after
            If given, drop (and delete) the snapshots later than this time, as
            :meth:`truncate_after` does: pass the checkpoint's time.

        Returns
        -------
        PvdCollection
            The collection with the entries read from the ``.pvd`` file.
        """
        if not _ARRAY_NAME.fullmatch(name):
            raise ValueError(f"collection name {name!r} must match {_ARRAY_NAME.pattern}")
        # Bypasses __init__, which starts a new collection and refuses an existing one.
        collection = cls.__new__(cls)
        collection._folder = Path(folder)
        collection._name = name
        collection._entries = read_pvd(collection.pvd_path)
        collection._next_index = collection._index_after_entries()
        (collection._folder / _SNAPSHOT_FOLDER).mkdir(parents=True, exist_ok=True)
        if after is not None:
            collection.truncate_after(after)
        return collection

    @property
    def folder(self) -> Path:
        """The output folder."""
        return self._folder

    @property
    def pvd_path(self) -> Path:
        """The ``.pvd`` collection file."""
        return self._folder / f"{self._name}.pvd"

    @property
    def entries(self) -> tuple[PvdEntry, ...]:
        """The listed snapshots, in increasing time."""
        return tuple(self._entries)

    def add(
        self,
        time: float,
        x: ArrayLike,
        z: ArrayLike,
        u: ArrayLike,
        w: ArrayLike,
        pressure: ArrayLike,
        density: ArrayLike,
        kind: ArrayLike,
        extra: Mapping[str, ArrayLike] | None = None,
        *,
        extra_units: Mapping[str, str] | None = None,
    ) -> Path:
        """Write the next snapshot and list it in the ``.pvd`` file.

        Parameters are those of :func:`write_snapshot`; ``time`` must be later than the last
        entry's (ParaView needs increasing times; call :meth:`truncate_after` first on restart).

        Returns
        -------
        Path
            The written VTU file.
        """
        if self._entries and not time > self._entries[-1].time:
            raise ValueError(
                f"snapshot time {time!r} is not after the last one ({self._entries[-1].time!r})"
            )
        relative = f"{_SNAPSHOT_FOLDER}/{self._name}_{self._next_index:06d}.vtu"
        path = write_snapshot(
            self._folder / relative,
            time,
            x,
            z,
            u,
            w,
            pressure,
            density,
            kind,
            extra,
            extra_units=extra_units,
        )
        self._entries.append(PvdEntry(float(time), relative))
        self._next_index += 1
        self._write_pvd()
        return path

    def truncate_after(self, time: float) -> list[PvdEntry]:
        """Drop the snapshots later than ``time`` from the collection and delete their files.

        Parameters
        ----------
        time
            Entries with ``entry.time > time`` are removed.

        Returns
        -------
        list of PvdEntry
            The removed entries.
        """
        kept = [entry for entry in self._entries if entry.time <= time]
        removed = [entry for entry in self._entries if entry.time > time]
        # The pvd is rewritten first so it never lists a file that is already deleted.
        self._entries = kept
        self._next_index = self._index_after_entries()
        self._write_pvd()
        folder = self._folder.resolve()
        for entry in removed:
            path = (self._folder / entry.file).resolve()
            # A hand-edited pvd may point anywhere; only files inside the output folder go.
            if path.is_relative_to(folder):
                path.unlink(missing_ok=True)
        return removed

    def _index_after_entries(self) -> int:
        """Next snapshot number: one past the largest number among the listed files."""
        pattern = re.compile(rf"{re.escape(self._name)}_(\d+)\.vtu$")
        numbers = [int(m.group(1)) for e in self._entries if (m := pattern.search(e.file))]
        return max(numbers, default=len(self._entries) - 1) + 1

    def _write_pvd(self) -> None:
        atomic_write_text(self.pvd_path, _pvd_text(self._entries))
