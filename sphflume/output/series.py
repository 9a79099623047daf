"""CSV time series that grow during a run: wave gauges, wall pressures, overtopping volumes.

The file layout is plain CSV whose first line is the header, so that every tool reads it with
its default arguments (``pandas.read_csv(path)``, ``numpy.genfromtxt(path, names=True,
delimiter=",")``, a spreadsheet)::

    t,eta_1,eta_2
    0.0,0.0,0.0
    0.05,0.0012345678901234567,-3.2e-05

What the columns mean and their units are not in the file (a comment line above the header is
what default readers take for the header): the run's ``summary.json`` lists them under
``series``. Files of older versions, with ``#`` comment lines above the header, still load.

Values are written with ``repr(float)``, the shortest text that reads back to the identical
double, so resuming a run from the file loses nothing. Non-finite values appear as ``nan``,
``inf`` and ``-inf``, which ``float()``, numpy and pandas all parse.

Rows are buffered in memory and :meth:`CsvSeries.flush` rewrites the whole file atomically.
A run killed at any moment therefore leaves the previously flushed, complete file: never a half
written row, which an append-mode file would leave behind. Each row is formatted once, when it is
added, so a flush costs one join and one write of the text: O(total rows).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TypeAlias

import numpy as np

from sphflume.output.atomic import atomic_write_text

__all__ = ["CsvSeries"]

_TIME_COLUMN = "t"
_COMMENT = "#"
_SEPARATOR = ","

#: One row: values in column order, or a mapping from every column name to its value.
Row: TypeAlias = Sequence[float] | Mapping[str, float]


class CsvSeries:
    """A CSV time series buffered in memory and rewritten atomically on :meth:`flush`.

    Parameters
    ----------
    path
        The CSV file. Its folder must exist when :meth:`flush` is called. Nothing is written
        before the first flush.
    columns
        All column names, the first being ``"t"`` (the time, in seconds). Names must not
        contain commas, line breaks or surrounding spaces.
    description
        What the series holds (units, gauge positions...), for the run's summary; it is not
        written into the file.

    Examples
    --------
    >>> series = CsvSeries("gauges.csv", ["t", "eta_1"], "free surface elevation [m]")
    >>> series.append([0.0, 0.0])
    >>> series.flush()  # doctest: +SKIP
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        columns: Sequence[str],
        description: str | None = None,
    ) -> None:
        self._path = Path(path)
        self._columns = tuple(columns)
        self._description = description
        _check_columns(self._columns)
        self._rows: list[tuple[float, ...]] = []
        # Formatted text of each row, kept alongside the values so a flush formats nothing.
        self._lines: list[str] = []
        self._dirty = True  # the file does not hold the current rows yet

    # ---------------------------------------------------------------------------- resume

    @classmethod
    def load(cls, path: str | os.PathLike[str], description: str | None = None) -> CsvSeries:
        """Read an existing series file back, e.g. to continue it after a restart.

        Parameters
        ----------
        path
            A file written by :meth:`flush`.
        description
            The series' description (else that of an older file's comment lines, if any).

        Returns
        -------
        CsvSeries
            The series with the file's columns and rows (the ``#`` comment lines of an older
            file above its header become the description); it is not dirty, so an immediate
            :meth:`flush` leaves the file as it is.
        """
        path = Path(path)
        lines = path.read_text(encoding="utf-8").splitlines()
        comment_lines = []
        while lines and lines[0].startswith(_COMMENT):
            comment_lines.append(lines.pop(0)[len(_COMMENT) :].removeprefix(" "))
        if not lines:
            raise ValueError(f"{path}: no header line")
        columns = lines.pop(0).split(_SEPARATOR)
        if description is None and comment_lines:
            description = "\n".join(comment_lines)
        series = cls(path, columns, description)
        for number, line in enumerate(lines, start=len(comment_lines) + 2):
            fields = line.split(_SEPARATOR)
            if len(fields) != len(columns):
                raise ValueError(f"{path}:{number}: {len(fields)} fields, expected {len(columns)}")
            try:
                series._add(tuple(float(field) for field in fields), line)
            except ValueError as error:
                raise ValueError(f"{path}:{number}: {error}") from None
        series._dirty = False
        return series

    def truncate_after(self, t: float) -> int:
        """Drop the rows later than ``t``, e.g. those written after the checkpoint resumed from.

        Parameters
        ----------
        t
            Rows whose time is greater than ``t`` are removed (in memory; call :meth:`flush`).

        Returns
        -------
        int
            Number of rows removed.
        """
        keep = [index for index, row in enumerate(self._rows) if row[0] <= t]
        removed = len(self._rows) - len(keep)
        if removed:
            self._rows = [self._rows[index] for index in keep]
            self._lines = [self._lines[index] for index in keep]
            self._dirty = True
        return removed

    # ---------------------------------------------------------------------------- adding rows

    def append(self, row: Row) -> None:
        """Buffer one row.

        Parameters
        ----------
        row
            One value per column, in column order, or a mapping from every column name to its
            value. Values are stored as floats.
        """
        values = self._values(row)
        self._add(values, _SEPARATOR.join(repr(value) for value in values))
        self._dirty = True

    def extend(self, rows: Iterable[Row]) -> None:
        """Buffer several rows, see :meth:`append`."""
        for row in rows:
            self.append(row)

    def flush(self) -> None:
        """Rewrite the file atomically with the header and all rows, if anything changed."""
        if not self._dirty:
            return
        header = _SEPARATOR.join(self._columns)
        atomic_write_text(self._path, "\n".join([header, *self._lines]) + "\n")
        self._dirty = False

    # ---------------------------------------------------------------------------- access

    @property
    def path(self) -> Path:
        """The CSV file."""
        return self._path

    @property
    def columns(self) -> tuple[str, ...]:
        """The column names, ``"t"`` first."""
        return self._columns

    @property
    def description(self) -> str | None:
        """What the series holds (not written into the file)."""
        return self._description

    @property
    def rows(self) -> list[tuple[float, ...]]:
        """A copy of the rows, flushed or not."""
        return list(self._rows)

    @property
    def last_time(self) -> float | None:
        """Time of the last row, ``None`` when empty."""
        return self._rows[-1][0] if self._rows else None

    def __len__(self) -> int:
        return len(self._rows)

    def to_array(self) -> np.ndarray:
        """The rows as a float array of shape ``(len(self), len(self.columns))``."""
        return np.array(self._rows, dtype=np.float64).reshape(len(self._rows), len(self._columns))

    def column(self, name: str) -> np.ndarray:
        """The values of one column as a float array."""
        return self.to_array()[:, self._columns.index(name)]

    # ---------------------------------------------------------------------------- helpers

    def _values(self, row: Row) -> tuple[float, ...]:
        """Row values in column order, as floats."""
        if isinstance(row, Mapping):
            missing = [name for name in self._columns if name not in row]
            unknown = [name for name in row if name not in self._columns]
            if missing or unknown:
                raise ValueError(f"row keys: missing {missing}, unknown {unknown}")
            row = [row[name] for name in self._columns]
        values = tuple(float(value) for value in row)
        if len(values) != len(self._columns):
            raise ValueError(f"row has {len(values)} values, expected {len(self._columns)}")
        if not math.isfinite(values[0]):
            raise ValueError(f"time must be finite, got {values[0]}")
        return values

    def _add(self, values: tuple[float, ...], line: str) -> None:
        self._rows.append(values)
        self._lines.append(line)


def _check_columns(columns: tuple[str, ...]) -> None:
    """Reject column lists that would not read back identically."""
    if not columns or columns[0] != _TIME_COLUMN:
        raise ValueError(f"the first column must be {_TIME_COLUMN!r}, got {list(columns)}")
    if len(set(columns)) != len(columns):
        raise ValueError(f"duplicate column names in {list(columns)}")
    for name in columns:
        breaks_layout = any(c in name for c in ",\r\n") or name.startswith(_COMMENT)
        if not name or name != name.strip() or breaks_layout:
            raise ValueError(f"invalid column name {name!r}")
