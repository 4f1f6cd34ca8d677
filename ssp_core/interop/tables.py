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
import functools
import math
import re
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


#: a number in a table's cell or a 3DSSPP file's field: a plain ASCII decimal (a sign,
#: digits, a fraction, an exponent), not all that Python's int and float take ("2_9.4"
#: is 29.4 to them, "\uff11\uff12" 12, "nan" and "infinity" numbers)
DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_WHOLE = re.compile(r"[+-]?[0-9]+")


def decimal(text: str) -> int | float | None:
    """``text`` as a number if it is a plain ASCII decimal (:data:`DECIMAL`; digits alone
    an int), else None."""
    if DECIMAL.fullmatch(text) is None:
        return None
    return int(text) if _WHOLE.fullmatch(text) else float(text)


@functools.cache
def _schema_types() -> tuple[dict[tuple[str, ...], frozenset[str]], tuple[tuple[str, ...], ...]]:
    """The JSON types of every field of a task by its path (``("subject", "sex")``;
    ``"*"`` for any key of a map), from the Task JSON schema; and the paths with a ``*``."""
    from ..task import Task

    schema = Task.model_json_schema()
    defs = schema.get("$defs", {})
    found: dict[tuple[str, ...], set[str]] = {}

    def walk(node: Mapping[str, Any], path: tuple[str, ...], seen: frozenset[str]) -> None:
        ref = node.get("$ref")
        if isinstance(ref, str):
            name = ref.rsplit("/", 1)[-1]
            if name in seen:  # a recursive model: its fields are there already
                return
            seen, node = seen | {name}, defs[name]
        for key in ("anyOf", "oneOf", "allOf"):
            for sub in node.get(key, ()):
                walk(sub, path, seen)
        kind_ = node.get("type")
        types = found.setdefault(path, set())
        if isinstance(kind_, str):
            types.add(kind_)
        elif isinstance(kind_, list):
            types.update(kind_)
        elif "enum" in node or "const" in node:
            values = node.get("enum", [node.get("const")])
            types.update("string" if isinstance(v, str) else "number" for v in values)
        for name_, sub in node.get("properties", {}).items():
            walk(sub, (*path, name_), seen)
        extra = node.get("additionalProperties")
        if isinstance(extra, Mapping):
            walk(extra, (*path, "*"), seen)

    walk(schema, (), frozenset())
    table = {p: frozenset(t) for p, t in found.items() if p}
    return table, tuple(p for p in table if "*" in p)


@functools.lru_cache(maxsize=4096)
def field_types(name: str) -> frozenset[str] | None:
    """The JSON types (``"string"``, ``"number"``, ``"object"``, …) of the task field of
    the dotted column ``name``; None for a column that is no field of a task."""
    table, patterns = _schema_types()
    path = tuple(name.split("."))
    if path in table:
        return table[path]
    for p in patterns:
        if len(p) == len(path) and all(a in ("*", b) for a, b in zip(p, path, strict=True)):
            return table[p]
    return None


_COMPOUND = frozenset({"array", "object"})


def _cell(value: Any, types: frozenset[str] | None = None) -> Any:
    """A table cell as the JSON value of a field of JSON types ``types`` (None: a column
    that is no task field): NaN, None and "" (or blanks) are absent; a typed value
    (Parquet's numbers, booleans, structs) stays as it is. Text stays text in a field
    that takes a string (a name "2024" is a name); it is a number only where the field
    takes no string and the text is a plain decimal (:data:`DECIMAL`), and JSON ("[…",
    "{…") only where the field takes an array or an object."""
    if value is None:
        return None
    if isinstance(value, float):
        return None if math.isnan(value) else value
    if isinstance(value, np.generic):
        return _cell(value.item(), types)
    if not isinstance(value, str):
        return value
    text = value.strip()
    if text == "":
        return None
    if text[0] in "[{" and (types is None or types & _COMPOUND):
        try:
            return orjson.loads(text)
        except orjson.JSONDecodeError:
            return value
    if types is not None and "string" in types:
        return value
    number = decimal(text)
    return value if number is None else number


def unflatten(row: Mapping[str, Any]) -> dict[str, Any]:
    """A row {dotted name: cell} as a task dict, absent cells left out (each cell read by
    its field's type, :func:`field_types`). Two columns that give one field (``subject``
    and ``subject.sex``) are a FormatError naming both."""
    out: dict[str, Any] = {}
    for name, raw in row.items():
        value = _cell(raw, field_types(name))
        if value is None:
            continue
        node = out
        *parents, leaf = name.split(".")
        for key in parents:
            node = node.setdefault(key, {})
            if not isinstance(node, dict):
                raise FormatError(_overlap(name, row))
        if leaf in node:
            raise FormatError(_overlap(name, row))
        node[leaf] = value
    return out


def _overlap(name: str, row: Iterable[str]) -> str:
    other = next(
        (n for n in row if n != name and (n.startswith(name + ".") or name.startswith(n + "."))),
        name,
    )
    return f"the columns {other!r} and {name!r} both give {min(other, name, key=len)!r}"


# -- a header's column names ------------------------------------------------------------------
EXCEL_CSV = 'in Excel, save as "CSV UTF-8 (Comma delimited)"'


def separator_of(header: Sequence[str]) -> str | None:
    """ "semicolon" or "tab" when a CSV's header, read as comma-separated, is one cell
    holding that separator (a file Excel wrote in a locale whose lists use it); else
    None. The batch and the motion readers both refuse such a file, saying so."""
    if len(header) == 1:
        for sep, name in ((";", "semicolon"), ("\t", "tab")):
            if sep in header[0]:
                return name
    return None


def check_columns(names: Sequence[str], what: str = "the header") -> None:
    """FormatError unless ``names`` are a task table's columns: each named (without blanks
    around the name), once, no part of a dotted name empty, and none also the start of
    another (``subject`` and ``subject.sex`` would both give the subject). ``what``
    begins the message."""
    seen: dict[str, int] = {}
    for k, name in enumerate(names, start=1):
        if name.strip() == "":
            index = (
                " (a table's index saved with it? with pandas: to_csv(…, index=False))"
                if k == 1
                else ""
            )
            raise FormatError(f"{what}: column {k} has no name{index}; each column is a task field")
        if name != name.strip():
            raise FormatError(
                f"{what}: the column {name!r} (column {k}) has blanks around its name"
            )
        if name in seen:
            raise FormatError(
                f"{what}: the column {name!r} is there twice (columns {seen[name]} and {k}); "
                "a field has one column"
            )
        seen[name] = k
        if "" in name.split("."):
            raise FormatError(
                f"{what}: the column {name!r} (column {k}) has an empty part between its dots"
            )
    for name in seen:
        parts = name.split(".")
        for j in range(1, len(parts)):
            prefix = ".".join(parts[:j])
            if prefix in seen:
                raise FormatError(
                    f"{what}: both {prefix!r} (column {seen[prefix]}) and {name!r} (column "
                    f"{seen[name]}): a field cannot be a value and hold {name!r} too (give "
                    f"each field of {prefix!r} its own column, or {prefix!r} alone)"
                )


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

        f = pq.ParquetFile(path)
        parquet_columns(f)
        for batch in f.iter_batches(batch_size=size):
            yield [unflatten(r) for r in batch.to_pylist()]
        return
    chunk: list[dict[str, Any]] = []
    for r in _text_records(k, _decoded(_lines(path))):
        chunk.append(r)
        if len(chunk) == size:
            yield chunk
            chunk = []
    if chunk:
        yield chunk


def parquet_columns(f: Any) -> None:
    """FormatError unless the columns of the Parquet file ``f`` (a path or a
    pyarrow ParquetFile) are a task table's (:func:`check_columns`): Arrow's rows are dicts,
    in which a second column of one name would silently replace the first."""
    pq = require("pyarrow.parquet", "batch")

    if not isinstance(f, pq.ParquetFile):
        f = pq.ParquetFile(f)
    check_columns(f.schema_arrow.names, "the Parquet file's columns")


# -- the records of a text file: one reader for a whole file and for a byte range of it -------
def _decode_line(raw: bytes, line: int, at_start: bool = False) -> str:
    """The file's line ``line`` (bytes) as text: UTF-8, a byte order mark dropped at the
    file's start (``at_start``); FormatError naming the line and column if it is not UTF-8."""
    text = textfile.unmarked(raw) if at_start else raw
    try:
        return text.decode("utf-8")
    except UnicodeDecodeError as exc:
        column = len(text[: exc.start].decode("utf-8")) + 1
        raise FormatError(
            f"line {line} is not UTF-8 text (byte 0x{text[exc.start]:02x} at column {column}); "
            f"ssp reads UTF-8 ({EXCEL_CSV})"
        ) from None


def _decoded(lines: Iterable[bytes], first_line: int = 1, at_start: bool = True) -> Iterator[str]:
    """Lines of bytes, the first of them the file's line ``first_line`` (its first line if
    ``at_start``), as text (:func:`_decode_line`)."""
    for n, raw in enumerate(lines, start=first_line):
        yield _decode_line(raw, n, at_start and n == first_line)


def _csv_rows(lines: Iterable[str], first_line: int = 1) -> Iterator[tuple[int, list[str]]]:
    """(line, cells) of each record of the CSV text ``lines`` (ends kept) whose first line
    is the file's line ``first_line``, empty lines skipped; read strictly (a quote must
    close, and nothing but a comma or the line's end follow it): what csv cannot read
    is a FormatError naming the line."""
    reader = csv.reader(lines, strict=True)
    while True:
        start = first_line + reader.line_num
        try:
            row = next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            raise FormatError(_csv_error(exc, start, first_line + reader.line_num - 1)) from None
        if row:
            yield start, row


def _csv_error(exc: csv.Error, start: int, line: int) -> str:
    text = str(exc)
    if text == "unexpected end of data":
        return (
            f"line {start}: a quoted cell is not closed: its quote runs to the end of the file "
            f"(line {line})"
        )
    if text.startswith("field larger than field limit"):
        return f"line {line}: a cell is over {csv.field_size_limit()} characters long"
    if text.endswith("expected after '\"'"):
        return (
            f"line {line}: a quoted cell goes on after its closing quote (a quote inside a "
            'quoted cell is doubled: "")'
        )
    return f"line {line}: not CSV: {text}"


def _csv_header(rows: Iterator[tuple[int, list[str]]]) -> tuple[str, ...] | None:
    """A CSV's header (its first record that is not an empty line), checked
    (:func:`check_columns`); None if the file has no record."""
    for line, row in rows:
        name = separator_of(row)
        if name is not None:
            raise FormatError(
                f"line {line}, the header: no commas but {name}s: the file looks "
                f"{name}-separated; ssp reads comma-separated values ({EXCEL_CSV})"
            )
        check_columns(row, f"line {line}, the header")
        return tuple(row)
    return None


def _csv_body(
    rows: Iterator[tuple[int, list[str]]], header: Sequence[str]
) -> Iterator[tuple[int, list[str]]]:
    """The records after the header, each with as many cells as the header has names."""
    for line, row in rows:
        if len(row) != len(header):
            s = "" if len(row) == 1 else "s"
            raise FormatError(f"line {line} has {len(row)} cell{s}; the header has {len(header)}")
        yield line, row


def _text_records(
    k: str, f: Iterable[str], first_line: int = 1, fieldnames: Sequence[str] | None = None
) -> Iterator[dict[str, Any]]:
    """The task dicts of the text (lines, ends kept) ``f`` of a CSV (its header read from
    ``f`` unless ``fieldnames`` are given) or JSON Lines file whose first line is the
    file's line ``first_line``."""
    if k != "csv":
        yield from _json_lines(f, first_line)
        return
    rows = _csv_rows(f, first_line)
    header = tuple(fieldnames) if fieldnames is not None else _csv_header(rows)
    if header is None:
        return
    for _, row in _csv_body(rows, header):
        yield unflatten(dict(zip(header, row, strict=True)))


def _json_lines(f: Iterable[str], first_line: int = 1) -> Iterator[Any]:
    """Each non-blank line's JSON; a broken line is a FormatError naming the file's line."""
    for k, line in enumerate(f, start=first_line):
        if line.strip():
            yield _json_line(line, k)


def _json_line(line: str, k: int) -> Any:
    try:
        return orjson.loads(line)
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
    """The :class:`TextLayout` of a CSV or JSON Lines file: one pass over its lines, no
    task built. Every line is decoded, a CSV's records are read (a quoted cell may hold
    a line end) and checked as reading the file whole checks them, and a JSON Lines
    file's lines checked to be JSON: what the readers would refuse, the scan refuses
    first, with the same message, before any worker reads a partition."""
    k = kind(path)
    marks: list[tuple[int, int, int]] = []
    pos = line = begun = 0  # bytes and lines read so far; where the last line began
    n = 0

    def counted(lines: Iterator[bytes]) -> Iterator[str]:
        nonlocal pos, line, begun
        for raw in lines:
            begun = pos
            pos += len(raw)
            line += 1
            yield _decode_line(raw, line, line == 1)

    fieldnames: tuple[str, ...] | None = None
    lines = _lines(path)
    if k == "csv":
        rows = _csv_rows(counted(lines))
        fieldnames = _csv_header(rows)
        start, first = pos, line + 1
        for _ in _csv_body(rows, fieldnames or ()):
            if n % step == 0:
                marks.append((n, start, first))
            n += 1
            start, first = pos, line + 1
    else:
        for text in counted(lines):
            if text.strip():  # what _json_lines skips
                # its JSON checked (~3 us a line): a broken line is refused here, in one
                # line, not by a worker (whose failure Dask logs with its traceback)
                _json_line(text, line)
                if n % step == 0:
                    marks.append((n, begun, line))
                n += 1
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
    them its line ``first_line``; a CSV's ``fieldnames`` are its header (the layout's).
    Read as :func:`read_tasks` reads the whole file: the same tasks, the same errors."""
    with open(path, "rb") as f:
        f.seek(byte_start)
        raw = f.read(byte_stop - byte_start)
    # the file's start may hold a byte order mark, as read_tasks drops it
    lines = _decoded(raw.splitlines(keepends=True), first_line, at_start=byte_start == 0)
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
