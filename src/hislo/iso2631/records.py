"""Reading seat acceleration records: CSV (and Parquet) with time and x, y, z columns.

Default columns: ``time_s, x_m_s2, y_m_s2, z_m_s2``. The unit of each acceleration column is
taken from its name's suffix (``_m_s2`` = m/s^2, ``_g`` = standard gravity, ``_mm_s2``) or
from ``unit=`` ("m/s^2", "g"); the time column may end in ``_s`` or ``_ms``. A file in g with
columns ``x_g, y_g, z_g`` is recognised without options. Every problem is a
:class:`~hislo.errors.DataFileError` naming the file, the column and the data row
(1 = first row after the header).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hislo.errors import DataFileError, HisloError, did_you_mean
from hislo.units import G0, UNITS

DEFAULT_TIME_COLUMN = "time_s"
DEFAULT_COLUMNS = ("x_m_s2", "y_m_s2", "z_m_s2")
_SUFFIX_UNITS = {"_m_s2": "m/s^2", "_mm_s2": "mm/s^2", "_g": "g"}
_ACCEL_FACTORS = {"m/s^2": 1.0, "m/s2": 1.0, "mm/s^2": 1e-3, "g": G0}


@dataclass(frozen=True)
class SeatRecord:
    """A uniformly sampled three-axis seat record.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
    accel_m_s2 : ndarray, shape (n, 3)
        x, y, z acceleration [m/s^2].
    fs_hz : float
    source : str
        File it was read from.
    columns : tuple of str
        The file's time and acceleration column names used.
    """

    time_s: np.ndarray
    accel_m_s2: np.ndarray
    fs_hz: float
    source: str = ""
    columns: tuple[str, ...] = ()

    @property
    def duration_s(self) -> float:
        """Record length n / fs [s]."""
        return self.accel_m_s2.shape[0] / self.fs_hz


def _accel_factor(column: str, unit: str | None, path: str) -> float:
    if unit is not None:
        if unit not in _ACCEL_FACTORS:
            hint = did_you_mean(unit, _ACCEL_FACTORS)
            if unit in UNITS:
                hint = f"'{unit}' is not an acceleration unit; {hint}"
            raise DataFileError(f"{path}: unit = {unit!r} is not valid: allowed one of "
                                f"{', '.join(_ACCEL_FACTORS)}. {hint}")
        return _ACCEL_FACTORS[unit]
    for suffix in sorted(_SUFFIX_UNITS, key=len, reverse=True):
        if column.lower().endswith(suffix):
            return _ACCEL_FACTORS[_SUFFIX_UNITS[suffix]]
    raise DataFileError(
        f"{path}: column {column!r} has no known unit: name it with a unit suffix "
        f"(_m_s2, _mm_s2 or _g) or give unit='m/s^2' / unit='g' (--unit on the command line)")


def _time_factor(column: str, path: str) -> float:
    low = column.lower()
    if low.endswith("_ms"):
        return 1e-3
    if low.endswith("_s") or low in ("t", "time"):
        return 1.0
    raise DataFileError(f"{path}: time column {column!r} has no known unit: "
                        "name it time_s (seconds) or time_ms (milliseconds)")


def _pick_columns(header: list[str], time_column: str, columns, path: str):
    if time_column == DEFAULT_TIME_COLUMN and time_column not in header and \
            "time_ms" in header:
        time_column = "time_ms"
    if tuple(columns) == DEFAULT_COLUMNS and not set(columns) <= set(header):
        if {"x_g", "y_g", "z_g"} <= set(header):
            columns = ("x_g", "y_g", "z_g")
    missing = [c for c in (time_column, *columns) if c not in header]
    if missing:
        hints = "; ".join(f"{m!r}: {did_you_mean(m, header)}" for m in missing)
        raise DataFileError(f"{path}: missing column(s) {', '.join(map(repr, missing))} "
                            f"(the file has {', '.join(map(repr, header))}). {hints}")
    return time_column, tuple(columns)


def comment_lines(path: str) -> int:
    """Number of leading lines starting with ``#`` (a meter's metadata preamble)."""
    n = 0
    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            n += 1
    return n


def _read_csv_table(path: str, names: list[str]) -> dict[str, np.ndarray]:
    """Read the chosen columns of a CSV as float64 (pyarrow, fast); clear errors."""
    import pyarrow as pa
    import pyarrow.csv as pacsv

    try:
        table = pacsv.read_csv(
            path, read_options=pacsv.ReadOptions(skip_rows=comment_lines(path)),
            convert_options=pacsv.ConvertOptions(
                include_columns=names, column_types={n: pa.float64() for n in names}))
    except pa.ArrowInvalid as exc:
        _locate_bad_cell(path, names, exc)
        raise DataFileError(f"{path}: cannot read as CSV: {exc}") from None
    return {n: table.column(n).to_numpy(zero_copy_only=False) for n in names}


def _locate_bad_cell(path: str, names: list[str], exc: Exception) -> None:
    """Scan the file with the csv module to name the row and column of a bad cell."""
    import csv

    with open(path, newline="", encoding="utf-8", errors="replace") as fh:
        for _ in range(comment_lines(path)):
            fh.readline()
        reader = csv.reader(fh)
        header = next(reader, [])
        idx = {n: header.index(n) for n in names if n in header}
        for row_no, row in enumerate(reader, start=1):
            if not row:
                continue
            for n, i in idx.items():
                cell = row[i].strip() if i < len(row) else ""
                try:
                    float(cell)
                except ValueError:
                    shown = cell if cell else "(empty)"
                    raise DataFileError(
                        f"{path}: data row {row_no}, column {n!r}: {shown!r} is not a number"
                        f" (line {row_no + 1} of the file)") from None
    raise DataFileError(f"{path}: cannot read as CSV: {exc}")


def _header(path: str) -> list[str]:
    with open(path, encoding="utf-8", errors="replace") as fh:
        first = fh.readline()
        while first.startswith("#"):
            first = fh.readline()
    if not first.strip():
        raise DataFileError(f"{path}: the file is empty (expected a header line like "
                            f"'{DEFAULT_TIME_COLUMN},{','.join(DEFAULT_COLUMNS)}')")
    import csv

    return [h.strip() for h in next(csv.reader([first]))]


def read_record(path: str | os.PathLike, time_column: str = DEFAULT_TIME_COLUMN,
                columns=DEFAULT_COLUMNS, unit: str | None = None) -> SeatRecord:
    """Read a seat record from CSV (``.csv``, ``.txt``) or Parquet (``.parquet``).

    Leading lines that start with ``#`` (a meter's metadata) are skipped; the next line is
    the header.

    Parameters
    ----------
    path : path
    time_column : str
        Name of the time column (unit from its suffix: ``_s`` or ``_ms``).
    columns : 3 str
        Names of the x, y, z acceleration columns.
    unit : str, optional
        Unit of the acceleration columns ("m/s^2", "mm/s^2" or "g"), overriding suffixes.

    Returns
    -------
    SeatRecord

    Raises
    ------
    DataFileError
        Missing file or columns, empty file, a non-numeric/NaN cell (row and column named),
        non-monotonic, duplicated or non-uniform time (row named), unknown unit.
    """
    path = str(path)
    if not os.path.isfile(path):
        raise DataFileError(f"{path}: no such file")
    columns = tuple(columns)
    if len(columns) != 3:
        raise DataFileError(f"{path}: columns = {columns!r}: give three names (x, y, z)")
    suffix = Path(path).suffix.lower()
    if suffix == ".parquet":
        import pyarrow.parquet as pq

        try:
            schema_names = pq.read_schema(path).names
        except Exception as exc:  # noqa: BLE001 - any pyarrow failure is a bad file
            raise DataFileError(f"{path}: cannot read as Parquet: {exc}") from None
        time_column, columns = _pick_columns(schema_names, time_column, columns, path)
        table = pq.read_table(path, columns=[time_column, *columns])
        data = {n: np.asarray(table.column(n).to_numpy(zero_copy_only=False), dtype=float)
                for n in (time_column, *columns)}
    else:
        if os.path.getsize(path) == 0:
            raise DataFileError(f"{path}: the file is empty (expected a header line like "
                                f"'{DEFAULT_TIME_COLUMN},{','.join(DEFAULT_COLUMNS)}')")
        header = _header(path)
        time_column, columns = _pick_columns(header, time_column, columns, path)
        data = _read_csv_table(path, [time_column, *columns])
    return _to_record(data, time_column, columns, unit, path)


def _to_record(data, time_column, columns, unit, path) -> SeatRecord:
    n = len(data[time_column])
    if n == 0:
        raise DataFileError(f"{path}: no data rows after the header")
    if n < 2:
        raise DataFileError(f"{path}: only one data row; a record needs at least two samples")
    for name in (time_column, *columns):
        col = np.asarray(data[name], dtype=float)
        bad = np.flatnonzero(~np.isfinite(col))
        if bad.size:
            raise DataFileError(f"{path}: data row {bad[0] + 1}, column {name!r}: "
                                f"{'empty' if math.isnan(col[bad[0]]) else col[bad[0]]!r} "
                                f"value (NaN or missing); {bad.size} such row(s) in this column")
    t = np.asarray(data[time_column], dtype=float) * _time_factor(time_column, path)
    accel = np.column_stack([np.asarray(data[c], dtype=float) * _accel_factor(c, unit, path)
                             for c in columns])
    from hislo.iso2631.evaluate import sample_rate_from_time

    try:
        fs = sample_rate_from_time(t)
    except HisloError as exc:
        # time_s[i] -> data row i + 1
        field = getattr(exc, "field", "")
        row = field[field.find("[") + 1: field.find("]")] if "[" in field else "?"
        row_no = int(row) + 1 if row.isdigit() else row
        raise DataFileError(f"{path}: data row {row_no}, column {time_column!r}: "
                            f"{exc.value!r} s: {exc.allowed}"
                            + (f". {exc.hint}" if getattr(exc, 'hint', None) else "")) from None
    return SeatRecord(time_s=t, accel_m_s2=accel, fs_hz=fs, source=path,
                      columns=(time_column, *columns))


def write_record_csv(path: str | os.PathLike, time_s, accel_m_s2) -> Path:
    """Write a record with the default columns (``time_s, x_m_s2, y_m_s2, z_m_s2``), atomically."""
    from hislo.io import write_csv_atomic

    a = np.asarray(accel_m_s2, dtype=float)
    return write_csv_atomic(path, {DEFAULT_TIME_COLUMN: np.asarray(time_s, dtype=float),
                                   **{c: a[:, i] for i, c in enumerate(DEFAULT_COLUMNS)}})
