"""Tasks as table rows, and batches of them through the vectorised core: the files of
``ssp batch`` (JSON Lines, CSV, Parquet) and the partition function Dask runs.

A task in a table is one row whose columns are its JSON fields joined by dots
(``subject.sex``, ``posture.right.upper_arm.vertical_deg``, ``hand_loads.left.magnitude_n``,
``options.support``); an empty cell (or a null) is an absent field. :func:`flatten` and
:func:`unflatten` go between the two.

:func:`analyze_records` is a partition through the batch job
(:func:`ssp_core.batch.analyze_items`) and its column encoder (:mod:`.columns`): flat
columns with an ``index`` and an ``error`` column, no per-task result dicts.

A CSV or JSON Lines file is also read in parts: :func:`scan_text` finds where its tasks
begin (one pass over its lines, none parsed) and :func:`read_text_range` reads the tasks
of a byte range alone, as a Dask worker reads its partition. :class:`ResultWriter`
writes results partition by partition, or copies in the parts workers wrote.
"""

from __future__ import annotations

import csv
import io
import math
import shutil
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import orjson

from ..errors import FormatError
from ..extras import require
from . import columns, textfile


def flatten(task: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """A task dict as {dotted name: leaf value} (lists stay whole, as JSON text)."""
    out: dict[str, Any] = {}
    for key, value in task.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, name + "."))
        elif isinstance(value, list):
            out[name] = orjson.dumps(value).decode()
        else:
            out[name] = value
    return out


def _cell(value: Any) -> Any:
    """A table cell as a JSON value: NaN, None and "" are absent; numeric text is a number."""
    if value is None:
        return None
    if isinstance(value, float):
        return None if math.isnan(value) else value
    if isinstance(value, np.generic):
        return _cell(value.item())
    if isinstance(value, str):
        text = value.strip()
        if text == "":
            return None
        if text[0] in "[{":
            try:
                return orjson.loads(text)
            except orjson.JSONDecodeError:
                return value
        try:
            return int(text) if text.lstrip("+-").isdigit() else float(text)
        except ValueError:
            return value
    return value


def unflatten(row: Mapping[str, Any]) -> dict[str, Any]:
    """A row {dotted name: cell} as a task dict, absent cells left out."""
    out: dict[str, Any] = {}
    for name, raw in row.items():
        value = _cell(raw)
        if value is None:
            continue
        node = out
        *parents, leaf = name.split(".")
        for key in parents:
            node = node.setdefault(key, {})
        node[leaf] = value
    return out


# -- a partition through the core -------------------------------------------------------------
def analyze_records(
    records: Sequence[Mapping[str, Any]], offset: int = 0, units: str = "si"
) -> dict[str, np.ndarray]:
    """Flat result columns for task dicts ``records`` numbered from ``offset``: ``index``,
    the :data:`columns.COLUMNS` (NaN / "" for an item that failed) and ``error``: the
    batch job (:func:`~ssp_core.batch.analyze_items`) and its column encoder."""
    from ..batch import analyze_items

    return columns.item_columns(analyze_items(records), offset, units)


# -- files ------------------------------------------------------------------------------------
def kind(path: str | Path) -> str:
    """ "jsonl", "csv" or "parquet" by the file's extension (FormatError otherwise)."""
    suffix = Path(path).suffix.lower()
    kinds = {".jsonl": "jsonl", ".ndjson": "jsonl", ".csv": "csv", ".parquet": "parquet",
             ".pq": "parquet"}  # fmt: skip
    if suffix not in kinds:
        raise FormatError(f"{path}: not .jsonl, .csv or .parquet")
    return kinds[suffix]


def read_tasks(path: str | Path, size: int) -> Iterator[list[dict[str, Any]]]:
    """The task dicts of a JSON Lines, CSV or Parquet file, ``size`` at a time."""
    k = kind(path)
    if k == "parquet":
        pq = require("pyarrow.parquet", "batch")

        for batch in pq.ParquetFile(path).iter_batches(batch_size=size):
            yield [unflatten(r) for r in batch.to_pylist()]
        return
    chunk: list[dict[str, Any]] = []
    with open(path, newline="", encoding=textfile.ENCODING) as f:
        for r in _text_records(k, f):
            chunk.append(r)
            if len(chunk) == size:
                yield chunk
                chunk = []
    if chunk:
        yield chunk


def _text_records(
    k: str, f: Iterable[str], first_line: int = 1, fieldnames: Sequence[str] | None = None
) -> Iterator[dict[str, Any]]:
    """The task dicts of the text (lines) ``f`` of a CSV (its header read from ``f``
    unless ``fieldnames`` are given) or JSON Lines file whose first line is the file's
    line ``first_line``."""
    if k == "csv":
        return (unflatten(r) for r in csv.DictReader(f, fieldnames=fieldnames))
    return _json_lines(f, first_line)


def _json_lines(f: Iterable[str], first_line: int = 1) -> Iterator[Any]:
    """Each non-blank line's JSON; a broken line is a FormatError naming the file's line."""
    for k, line in enumerate(f, start=first_line):
        if line.strip():
            try:
                yield orjson.loads(line)
            except orjson.JSONDecodeError:
                raise FormatError(f"line {k} is not JSON (a task per line)") from None


# -- a text file in ranges of bytes (the partitions of ssp batch on Dask) ---------------------
BLOCK_BYTES = 1 << 22  # read 4 MiB at a time while scanning


class TextLayout(NamedTuple):
    """Where the tasks of a CSV or JSON Lines file are: ``marks`` (task number, byte
    offset, line number) of the first task after every ``step`` tasks, and the end of
    the file (``tasks``, its size, its line count + 1); ``fieldnames`` is a CSV's header."""

    kind: str
    tasks: int
    step: int
    marks: tuple[tuple[int, int, int], ...]
    fieldnames: tuple[str, ...] | None


def _lines(path: str | Path) -> Iterator[bytes]:
    """The lines of a file as bytes, ends kept, split as text mode with ``newline=""``
    splits them (``\n``, ``\r\n`` or a lone ``\r``)."""
    carry = b""
    with open(path, "rb") as f:
        while block := f.read(BLOCK_BYTES):
            lines = (carry + block).splitlines(keepends=True)
            # the last line goes on with the next block unless it ends in "\n" (a "\r"
            # may be the first half of a "\r\n")
            carry = b"" if lines[-1].endswith(b"\n") else lines.pop()
            yield from lines
    if carry:
        yield carry


def scan_text(path: str | Path, step: int) -> TextLayout:
    """The :class:`TextLayout` of a CSV or JSON Lines file: one pass over its lines (a
    CSV's records parsed, for a quoted cell may hold a line end), no task parsed."""
    k = kind(path)
    marks: list[tuple[int, int, int]] = []
    pos = line = 0  # bytes and lines read so far
    n = 0

    def counted(lines: Iterator[bytes]) -> Iterator[str]:
        nonlocal pos, line
        for raw in lines:
            pos += len(raw)
            line += 1
            yield textfile.decode(raw) if line == 1 else raw.decode("utf-8")

    fieldnames: tuple[str, ...] | None = None
    lines = _lines(path)
    if k == "csv":
        reader = csv.reader(counted(lines))
        # csv.DictReader's header: the first record that is not an empty line
        for row in reader:
            if row:
                fieldnames = tuple(row)
                break
        start, first = pos, line + 1
        for row in reader:
            if row:  # DictReader skips empty lines
                if n % step == 0:
                    marks.append((n, start, first))
                n += 1
            start, first = pos, line + 1
    else:
        for raw in lines:
            line += 1
            if raw.decode("utf-8").strip():  # what _json_lines skips
                if n % step == 0:
                    marks.append((n, pos, line))
                n += 1
            pos += len(raw)
    marks.append((n, pos, line + 1))
    return TextLayout(k, n, step, tuple(marks), fieldnames)


def read_text_range(
    path: str | Path,
    byte_start: int,
    byte_stop: int,
    first_line: int = 1,
    fieldnames: Sequence[str] | None = None,
) -> list[dict[str, Any]]:
    """The task dicts in bytes ``byte_start`` to ``byte_stop`` of a CSV or JSON Lines
    file, whole lines (or CSV records) from a :class:`TextLayout`'s marks, the first of
    them its line ``first_line``; a CSV's ``fieldnames`` are its header (the layout's)."""
    with open(path, "rb") as f:
        f.seek(byte_start)
        raw = f.read(byte_stop - byte_start)
    # the file's start may hold a byte order mark, as read_tasks drops it
    part = textfile.decode(raw) if byte_start == 0 else raw.decode("utf-8")
    with io.StringIO(part, newline="") as lines:
        return list(_text_records(kind(path), lines, first_line, fieldnames))


def write_tasks(
    path: str | Path, tasks: Sequence[Mapping[str, Any]], row_group_size: int | None = None
) -> None:
    """Tasks to a JSON Lines, CSV or Parquet file (flat dotted columns for the last two;
    a Parquet row group is a partition of ``ssp batch`` on Dask)."""
    k = kind(path)
    if k == "jsonl":
        with open(path, "wb") as f:
            for t in tasks:
                f.write(orjson.dumps(t) + b"\n")
        return
    rows = [flatten(t) for t in tasks]
    names = list(dict.fromkeys(name for r in rows for name in r))
    if k == "csv":
        with open(path, "w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, names)
            w.writeheader()
            w.writerows(rows)
        return
    pa = require("pyarrow", "batch")
    pq = require("pyarrow.parquet", "batch")

    # every column over every row (from_pylist would take the first row's keys only)
    table = pa.table({name: [r.get(name) for r in rows] for name in names})
    pq.write_table(table, path, row_group_size=row_group_size)


def to_arrow(cols: Mapping[str, np.ndarray]) -> Any:
    """Result columns as a pyarrow Table (text as strings, numbers as float64)."""
    pa = require("pyarrow", "batch")

    arrays = {}
    for name, v in cols.items():
        if v.dtype == object:
            arrays[name] = pa.array(v.tolist(), type=pa.string())
        else:
            arrays[name] = pa.array(v)
    return pa.table(arrays)


class ResultWriter:
    """Result columns appended partition by partition to a JSON Lines, CSV or Parquet file.

    A Parquet file is written in row groups of ``row_group_rows`` (all in one if None),
    whatever the partitions' sizes: the same results give the same bytes however they
    were cut. ``header`` False leaves out a CSV's header (a part of a file). A part
    written elsewhere (:meth:`append_part`) is copied in as it is."""

    def __init__(
        self,
        path: str | Path,
        units: str = "si",
        row_group_rows: int | None = None,
        header: bool = True,
    ) -> None:
        self.kind = kind(path)
        self.path = Path(path)
        self.units = units
        self.row_group_rows = row_group_rows
        self._pq: Any = None
        self._f: Any = None
        self._pending: list[Any] = []  # Parquet: tables not yet in a row group
        self._pending_rows = 0
        if self.kind == "csv":
            self._f = open(path, "w", newline="", encoding="utf-8")  # noqa: SIM115
            self._csv = csv.writer(self._f)
            if header:
                self._csv.writerow(columns.header(units))
        elif self.kind == "jsonl":
            self._f = open(path, "wb")  # noqa: SIM115

    def write(self, cols: Mapping[str, np.ndarray]) -> None:
        if self.kind == "parquet":
            self.write_table(to_arrow(cols))
            return
        if self.kind == "csv":
            self._csv.writerows(columns.csv_rows(cols))
            return
        names = list(cols)
        for row in zip(*(cols[n].tolist() for n in names), strict=True):
            rec = {n: (None if isinstance(v, float) and math.isnan(v) else v)
                   for n, v in zip(names, row, strict=True)}  # fmt: skip
            self._f.write(orjson.dumps(rec) + b"\n")

    def write_table(self, table: Any) -> None:
        """Parquet: the rows of an Arrow table (:func:`to_arrow`'s schema)."""
        self._pending.append(table)
        self._pending_rows += table.num_rows
        size = self.row_group_rows
        while size is not None and self._pending_rows >= size:
            self._flush(size)

    def _flush(self, rows: int) -> None:
        pa = require("pyarrow", "batch")
        pq = require("pyarrow.parquet", "batch")

        pending = pa.concat_tables(self._pending)
        group, rest = pending.slice(0, rows), pending.slice(rows)
        if self._pq is None:
            self._pq = pq.ParquetWriter(self.path, group.schema)
        self._pq.write_table(group.combine_chunks())  # one row group, one chunk per column
        self._pending = [rest] if rest.num_rows else []
        self._pending_rows = rest.num_rows

    def append_part(self, part: str | Path) -> None:
        """A part's rows after those written: a CSV part (no header) or JSON Lines part
        copied byte for byte, a Parquet output's part (an Arrow IPC file) re-cut."""
        if self.kind == "parquet":
            ipc = require("pyarrow.ipc", "batch")

            with ipc.open_file(part) as reader:
                self.write_table(reader.read_all())
            return
        self._f.flush()
        out = self._f.buffer if self.kind == "csv" else self._f
        with open(part, "rb") as f:
            shutil.copyfileobj(f, out)

    def close(self) -> None:
        if self.kind == "parquet" and self._pending_rows:
            self._flush(self._pending_rows)
        if self._pq is not None:
            self._pq.close()
        if self._f is not None:
            self._f.close()
