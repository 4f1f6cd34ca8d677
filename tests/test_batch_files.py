"""ssp batch's task files as users bring them (Excel, pandas, hand-edited CSV): what is
refused and how, read whole in process and by byte ranges as Dask workers read them —
the same answers and the same one-line errors both ways — and what a run that exits 1
leaves behind (nothing). Also the 3DSSPP reader's numbers and line ends."""

from __future__ import annotations

import contextlib
import json
import re
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from app import cli, examples
from ssp_core.errors import FormatError
from ssp_core.interop import columns, scale, tables, threedsspp

from .test_interop_3dsspp import JOA

N_TASKS = 120  # three partitions of 50 on Dask (--partition 50)
MODES = (["--in-process"], ["--workers", "2", "--partition", "50"])


def _task(k: int) -> dict[str, Any]:
    t = json.loads(json.dumps(examples.WE1))
    t["posture"]["trunk"]["flexion_deg"] = 40 + k % 50
    return t


def _csv_lines(tmp_path: Path, n: int = N_TASKS) -> list[str]:
    """A task CSV's lines (ends kept): the header is line 1, task k is line k + 2."""
    f = tmp_path / "base.csv"
    tables.write_tasks(f, [_task(k) for k in range(n)])
    return f.read_text().splitlines(keepends=True)


@pytest.fixture(scope="module")
def dask_client() -> Iterator[Any]:
    with scale.client(2, processes=False) as c:
        yield c


Run = Callable[..., list[tuple[int, str]]]


@pytest.fixture
def run(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], dask_client: Any
) -> Run:
    """``run(inp, out)``: ssp batch in process and on two Dask workers (this module's
    cluster, for ``--workers 2``), each run's (exit status, stderr)."""
    monkeypatch.setattr(cli, "_start_worker_server", lambda: None)
    monkeypatch.setattr(scale, "client", lambda *_: contextlib.nullcontext(dask_client))

    def go(inp: Path, out: Path, *flags: str) -> list[tuple[int, str]]:
        got = []
        for mode in MODES:
            code = cli.main(["batch", str(inp), "-o", str(out), *mode, *flags])
            got.append((code, capsys.readouterr().err))
        return got

    return go


def _refused(run: Run, inp: Path, tmp_path: Path, message: str) -> str:
    """The file is refused with one line naming it and ``message`` (a regex), the same
    line both ways; an older output is left as it was and nothing is left beside it."""
    out = tmp_path / "older.csv"
    out.write_text("an older result\n")
    before = sorted(p.name for p in tmp_path.iterdir())
    got = run(inp, out, "-q")
    assert got[0] == got[1], got  # the same error in process and on Dask
    code, err = got[0]
    assert code == 1 and "Traceback" not in err and err.count("\n") == 1, err
    assert err.startswith(f"ssp: {inp}: ") and re.search(message, err), err
    assert out.read_text() == "an older result\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    return err


def _ranges(path: Path, step: int = 50) -> list[dict[str, Any]]:
    """The tasks of a text file read range by range, as the Dask workers read them."""
    lay = scale.layout(path, step)
    assert lay.text is not None
    got = []
    for s in scale.spans(lay, 2, step):
        got += tables.read_text_range(path, s.byte_start, s.byte_stop, s.line, lay.text.fieldnames)
    return got


def _whole(path: Path) -> list[dict[str, Any]]:
    return [t for part in tables.read_tasks(path, 1000) for t in part]


# -- defect 1: rows of the wrong length, and files that are not comma-separated ---------------
def test_a_row_with_more_or_fewer_cells_than_the_header_is_refused_by_line(
    tmp_path: Path, run: Run
) -> None:
    lines = _csv_lines(tmp_path)
    width = lines[0].count(",") + 1
    inp = tmp_path / "t.csv"
    more = [*lines]
    more[6] = more[6].rstrip("\r\n") + ",7\r\n"  # line 7: one cell too many
    inp.write_text("".join(more))
    _refused(
        run, inp, tmp_path, f"^ssp: {inp}: line 7 has {width + 1} cells; the header has {width}\n$"
    )
    fewer = [*lines]
    fewer[99] = fewer[99].replace(",", ";", 2)  # line 100: two cells short, as long
    inp.write_text("".join(fewer))
    _refused(run, inp, tmp_path, f"line 100 has {width - 2} cells; the header has {width}")
    # read by ranges without the scan's check, a worker refuses it the same way
    good = tmp_path / "good.csv"
    good.write_text("".join(lines))
    lay = scale.layout(good, 50)
    assert lay.text is not None
    middle = scale.spans(lay, 2, 50)[1]  # tasks 50-99: lines 52-101
    assert middle.line == 52
    assert (
        len(
            tables.read_text_range(
                good, middle.byte_start, middle.byte_stop, 52, lay.text.fieldnames
            )
        )
        == 50
    )
    with pytest.raises(FormatError, match=f"^line 100 has {width - 2} cells"):
        tables.read_text_range(inp, middle.byte_start, middle.byte_stop, 52, lay.text.fieldnames)


@pytest.mark.parametrize(("sep", "name"), [(";", "semicolon"), ("\t", "tab")])
def test_a_semicolon_or_tab_separated_file_is_named_as_such(
    tmp_path: Path, run: Run, sep: str, name: str
) -> None:
    """German Excel saves "CSV" with semicolons and decimal commas."""
    rows = [r.rstrip("\r\n").split(",") for r in _csv_lines(tmp_path, 3)]
    rows[1][2] = "29,4"  # a decimal comma
    inp = tmp_path / "excel.csv"
    inp.write_text("".join(sep.join(r) + "\r\n" for r in rows), encoding="utf-8")
    err = _refused(run, inp, tmp_path, f"line 1, the header: no commas but {name}s")
    assert f"looks {name}-separated; ssp reads comma-separated values" in err
    assert 'save as "CSV UTF-8 (Comma delimited)"' in err


# -- defects 2, 3: the header's names --------------------------------------------------------
def _with_header(tmp_path: Path, change: Callable[[list[list[str]]], None]) -> Path:
    rows = [r.rstrip("\r\n").split(",") for r in _csv_lines(tmp_path, 60)]
    change(rows)
    inp = tmp_path / "t.csv"
    inp.write_text("".join(",".join(r) + "\n" for r in rows))
    return inp


def test_a_column_that_is_also_the_start_of_another_is_refused(tmp_path: Path, run: Run) -> None:
    def parent(rows: list[list[str]]) -> None:
        rows[0].insert(0, "subject")
        for r in rows[1:]:
            r.insert(0, "")  # even empty: the header is wrong

    inp = _with_header(tmp_path, parent)
    _refused(run, inp, tmp_path, "the header: both 'subject' \\(column 1\\) and 'subject.sex'")
    # and a row that gives both (a caller's own rows) is the same kind of error
    with pytest.raises(FormatError, match=r"'subject' and 'subject\.sex'"):
        tables.unflatten({"subject": "x", "subject.sex": "male"})
    with pytest.raises(FormatError, match=r"'options\.support' and 'options'"):
        tables.unflatten({"options.support": "both", "options": "5"})
    assert tables.unflatten({"subject": "", "subject.sex": "male"}) == {"subject": {"sex": "male"}}


def test_a_column_named_twice_is_refused_in_csv_and_parquet(tmp_path: Path, run: Run) -> None:
    def twice(rows: list[list[str]]) -> None:
        rows[0].append("subject.percentile")
        for r in rows[1:]:
            r.append("95")

    inp = _with_header(tmp_path, twice)
    width = len(_csv_lines(tmp_path, 1)[0].split(","))
    _refused(
        run,
        inp,
        tmp_path,
        f"the column 'subject.percentile' is there twice \\(columns 2 and {width + 1}\\)",
    )
    src = tables.flatten(_task(0))
    names = [*src, "subject.percentile"]
    arrays = [pa.array([v] * 60) for v in src.values()] + [pa.array([95] * 60)]
    pfile = tmp_path / "dup.parquet"
    pq.write_table(pa.Table.from_arrays(arrays, names=names), pfile, row_group_size=25)
    _refused(
        run,
        pfile,
        tmp_path,
        "the Parquet file's columns: the column 'subject.percentile' is there twice",
    )


def test_a_column_without_a_name_is_refused_and_the_index_named(tmp_path: Path, run: Run) -> None:
    def index(rows: list[list[str]]) -> None:  # pandas' to_csv without index=False
        rows[0].insert(0, "")
        for k, r in enumerate(rows[1:]):
            r.insert(0, str(k))

    inp = _with_header(tmp_path, index)
    err = _refused(run, inp, tmp_path, "the header: column 1 has no name")
    assert "index=False" in err

    def blank(rows: list[list[str]]) -> None:  # a trailing comma on the header
        rows[0].append("")
        for r in rows[1:]:
            r.append("")

    width = len(_csv_lines(tmp_path, 1)[0].split(","))
    _refused(run, _with_header(tmp_path, blank), tmp_path, f"column {width + 1} has no name")


# -- defect 4: what the csv module cannot read ------------------------------------------------
def test_a_cell_over_the_csv_limit_is_refused_by_line(tmp_path: Path, run: Run) -> None:
    lines = _csv_lines(tmp_path)
    lines[80] = lines[80].replace("male,", '"' + "x" * 200_000 + '",', 1)  # line 81
    inp = tmp_path / "t.csv"
    inp.write_text("".join(lines))
    _refused(run, inp, tmp_path, "line 81: a cell is over 131072 characters long")


def test_an_unterminated_quote_is_an_error_not_a_swallowed_row(tmp_path: Path, run: Run) -> None:
    lines = _csv_lines(tmp_path)
    lines[60] = lines[60].replace("male,", '"male,', 1)  # line 61: the quote never closes
    inp = tmp_path / "t.csv"
    inp.write_text("".join(lines))
    _refused(run, inp, tmp_path, "line 61: a quoted cell is not closed")
    lines[60] = lines[60].replace('"male,', '"male"x,', 1)  # text after the closing quote
    inp.write_text("".join(lines))
    _refused(run, inp, tmp_path, "line 61: a quoted cell goes on after its closing quote")


# -- defect 5: text that is not UTF-8 ---------------------------------------------------------
@pytest.mark.parametrize("ext", ["csv", "jsonl"])
def test_text_that_is_not_utf8_is_named_by_line_both_ways(
    tmp_path: Path, run: Run, ext: str
) -> None:
    tasks = [_task(k) for k in range(N_TASKS)]
    tasks[90]["name"] = "Café"
    inp = tmp_path / f"t.{ext}"
    tables.write_tasks(inp, tasks)
    inp.write_bytes(inp.read_bytes().replace("Café".encode(), "Café".encode("latin-1")))
    line = 92 if ext == "csv" else 91
    err = _refused(
        run, inp, tmp_path, f"line {line} is not UTF-8 text \\(byte 0xe9 at column \\d+\\)"
    )
    assert "position" not in err


def test_a_broken_json_line_is_refused_by_the_scan_before_any_worker(
    tmp_path: Path, run: Run
) -> None:
    """On Dask a worker's failure is logged by Dask with its traceback: the scan (in this
    process) checks each line's JSON, so no worker ever meets a broken line."""
    inp = tmp_path / "t.jsonl"
    tables.write_tasks(inp, [_task(k) for k in range(N_TASKS)])
    lines = inp.read_text().splitlines(keepends=True)
    lines[80] = lines[80][:40] + "\n"  # line 81 cut off
    inp.write_text("".join(lines))
    with pytest.raises(FormatError, match=r"^line 81 is not JSON"):
        scale.layout(inp, 50)
    _refused(run, inp, tmp_path, "line 81 is not JSON \\(a task per line\\)")


# -- defect 6: cells by their field's type ----------------------------------------------------
def test_cells_are_read_by_their_fields_type(tmp_path: Path) -> None:
    assert tables.field_types("name") == {"string", "null"}
    assert tables.field_types("subject.sex") == {"string"}
    assert "object" in tables.field_types("options.limits") and "string" in tables.field_types(
        "options.limits"
    )
    assert tables.field_types("options.strength.tables.elbow_flexion.mean_nm") == {"number"}
    assert tables.field_types("landmarks.right_hand") == {"array"}
    assert tables.field_types("no.such.field") is None
    cases = {  # cell -> what it becomes, as a name and as an angle
        "2024": ("2024", 2024),
        "0012": ("0012", 12),
        "[1,2]": ("[1,2]", "[1,2]"),
        "-1.5e2": ("-1.5e2", -150.0),
        "2_9.4": ("2_9.4", "2_9.4"),
        "１２": ("１２", "１２"),
        "nan": ("nan", "nan"),
        "inf": ("inf", "inf"),
        "0x1f": ("0x1f", "0x1f"),
    }
    for cell, (as_name, as_angle) in cases.items():
        row = {"name": cell, "posture.trunk.flexion_deg": cell}
        assert tables.unflatten(row) == {
            "name": as_name,
            "posture": {"trunk": {"flexion_deg": as_angle}},
        }, cell
    got = tables.unflatten(
        {
            "landmarks.right_hand": "[0.1, 0.2, 0.9]",
            "options.limits": '{"action_n": 3000, "maximum_n": 6000}',
            "options.support": "[both]",
        }
    )
    assert got == {
        "landmarks": {"right_hand": [0.1, 0.2, 0.9]},
        "options": {"limits": {"action_n": 3000, "maximum_n": 6000}, "support": "[both]"},
    }
    assert tables.unflatten({"options.limits": "niosh"}) == {"options": {"limits": "niosh"}}


def test_a_numeric_name_is_analysed_and_odd_digits_are_not_numbers(
    tmp_path: Path, run: Run
) -> None:
    tasks = [_task(k) for k in range(N_TASKS)]
    for k, name in ((0, "2024"), (1, "0012"), (2, "[1,2]")):
        tasks[k]["name"] = name
    inp = tmp_path / "t.csv"
    tables.write_tasks(inp, tasks)
    assert _whole(inp)[:3] == tasks[:3] == _ranges(inp)[:3]
    tasks[68]["posture"]["trunk"]["flexion_deg"] = "2_9.4"  # int() and float() take these
    tasks[99]["posture"]["trunk"]["flexion_deg"] = "４９"  # full-width digits
    tables.write_tasks(inp, tasks)
    assert _whole(inp) == _ranges(inp)
    out = tmp_path / "r.jsonl"
    outs = []
    for (code, err), _mode in zip(run(inp, out), MODES, strict=True):
        assert code == 0 and err.startswith(f"ssp: {N_TASKS - 2} tasks analysed, 2 failed"), err
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    rows = [json.loads(line) for line in outs[0].splitlines()]
    assert [r["error"] for r in rows[:3]] == [""] * 3
    assert "/posture/trunk/flexion_deg: must be a number" in rows[68]["error"]
    assert "/posture/trunk/flexion_deg: must be a number" in rows[99]["error"]


def test_parquet_values_keep_their_types(tmp_path: Path) -> None:
    task = _task(0)
    flat = tables.flatten(task)
    cols = {**{k: pa.array([v]) for k, v in flat.items()}, "name": pa.array(["2024"])}
    cols["subject.percentile"] = pa.array(["50"])  # text in a number's column: a number
    f = tmp_path / "t.parquet"
    pq.write_table(pa.table(cols), f)
    (got,) = _whole(f)
    assert got["name"] == "2024" and got["subject"]["percentile"] == 50
    assert got["posture"] == task["posture"]


# -- defect 7: --workers ----------------------------------------------------------------------
@pytest.mark.parametrize("bad", ["0", "-1"])
def test_workers_must_be_a_positive_whole_number(
    capsys: pytest.CaptureFixture[str], bad: str
) -> None:
    with pytest.raises(SystemExit) as exit_:
        cli.main(["batch", "in.csv", "-o", "out.csv", "--workers", bad])
    assert exit_.value.code == 2 and "--workers" in capsys.readouterr().err


# -- defect 8: a run that exits 1 writes nothing ----------------------------------------------
@pytest.mark.parametrize("ext", ["csv", "jsonl", "parquet"])
def test_an_input_without_tasks_is_an_error_and_writes_nothing(
    tmp_path: Path, run: Run, ext: str
) -> None:
    empty, header = tmp_path / "empty.csv", tmp_path / "header.csv"
    empty.write_bytes(b"")
    header.write_text(_csv_lines(tmp_path, 1)[0])
    (tmp_path / "base.csv").unlink()
    for inp, what in ((empty, "is empty"), (header, "holds no task")):
        out = tmp_path / f"new.{ext}"
        for code, err in run(inp, out):
            assert (code, err) == (1, f"ssp: {inp}: the file {what}; {out} not written\n")
            assert not out.exists()
        _refused(run, inp, tmp_path, f"the file {what}")


def test_a_run_where_every_task_fails_writes_their_errors_and_exits_1(
    tmp_path: Path, run: Run
) -> None:
    """Every task failed: each one's error is in the output (a user sees them all at
    once, not one per run), the first on stderr, and the exit status is 1."""
    inp = tmp_path / "t.jsonl"
    tables.write_tasks(inp, [{"subject": {"sex": "male", "percentile": 50}}] * 60)  # no posture
    for ext in ("csv", "jsonl", "parquet"):  # the first error read back from each kind
        out = tmp_path / f"r.{ext}"
        for code, err in run(inp, out):
            assert code == 1 and "0 tasks analysed, 60 failed (task 0: /" in err, err
            assert err.rstrip().endswith(f"-> {out}")
            rows = next(iter(tables.read_tasks(out, 100)))  # the output, read back
            assert len(rows) == 60 and all(r.get("error") for r in rows)
        assert out.exists()


# -- defect 9: an output that cannot be written is named as the user named it -----------------
@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs /proc, where no file is made")
def test_an_unwritable_output_is_named_not_its_temporary_file(tmp_path: Path, run: Run) -> None:
    inp = tmp_path / "t.csv"
    tables.write_tasks(inp, [_task(k) for k in range(N_TASKS)])
    out = Path("/proc/ssp-results.csv")
    for code, err in run(inp, out):
        assert code == 1 and err.startswith(f"ssp: {out}: cannot write: "), err
        assert "partial" not in err and "Traceback" not in err


# -- defect 10: 3DSSPP's numbers and line ends ------------------------------------------------
def test_3dsspp_numbers_are_plain_ascii_decimals() -> None:
    good = threedsspp.parse(f"3DSSPPBATCHFILE # DES 1 # ANT 0 1 # {JOA} HAN 10 -90 90 10 -90 90 #")
    assert good.tasks[0]["hand_loads"]["left"]["magnitude_n"] == 10.0 and not good.problems
    for field in ("1_0", "１０", "nan", "0x10"):
        r = threedsspp.parse(
            f"3DSSPPBATCHFILE # DES 1 # ANT 0 1 # {JOA} HAN {field} -90 90 10 -90 90 #"
        )
        assert r.tasks == [], field
        assert r.problems[0]["message"].startswith(f"field 1 is {field!r}, not a"), r.problems
    r = threedsspp.parse(f"3DSSPPBATCHFILE # DES 1 # ANT 0 1 # FRM 1_0 # {JOA}")
    assert "the frame number is '1_0', not an integer" in r.problems[0]["message"]


def test_3dsspp_lines_end_only_at_cr_and_lf() -> None:
    odd = "a\x0cb\x85c\u2028d\u2029e\x1cf\x0bg"  # what str.splitlines would also split at
    text = (
        f'3DSSPPBATCHFILE #\r\nDES 1 "Box" "J. Smith" "{odd}" #\rANT 0 1 #\n{JOA}\r\n'
        "FRM 2 #\x85\u2028 HAM 1 #\n"  # HAM on line 7
    )
    r = threedsspp.parse(text)
    assert r.notes[0]["description"]["comments"] == odd  # the whole text
    assert r.notes[0]["line"] == 4  # the JOA record's
    assert [(p["line"], p["command"]) for p in r.problems] == [(7, "HAM")]


def test_3dsspp_ant_height_and_weight_with_a_percentile_are_noted_as_not_used() -> None:
    r = threedsspp.parse(
        f"3DSSPPBATCHFILE # DES 0 # ANT 0 1 70 180 # FRM 1 # {JOA} FRM 2 # ANT 1 2 # {JOA}"
    )
    assert r.tasks[0]["subject"] == {"sex": "male", "percentile": 50.0}
    (message,) = [m for m in r.notes[0]["messages"] if m.startswith("ANT")]
    assert "height 70 and weight 180" in message and "not used" in message
    assert not any(m.startswith("ANT") for m in r.notes[1]["messages"])  # a later ANT: gone


# -- defect 11: the exported columns are documented -------------------------------------------
def test_every_exported_column_is_in_the_docs_table() -> None:
    docs = (Path(__file__).parents[1] / "docs" / "3dsspp.md").read_text()
    table = docs[docs.index("| column | unit |") : docs.index("`?units=english`")]
    documented = set(re.findall(r"`([a-z0-9_]+)`", table))
    for name in columns.header():
        if name.endswith("_min_percent_capable"):  # one row for the six joints
            assert name.removesuffix("_min_percent_capable") in table, name
        else:
            assert name in documented, name
