"""The ssp command line: analyze, batch (in process and on a two-worker Dask cluster),
import-3dsspp, motion (JSON, CSV, C3D written here with ezc3d)."""

from __future__ import annotations

import csv
import itertools
import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import ssp_core
from app import cli
from ssp_core import landmarks as lm
from ssp_core.errors import FormatError
from ssp_core.interop import frames, scale, tables, threedsspp

from .test_interop_3dsspp import FILE


def _tasks() -> list[dict]:
    tasks = threedsspp.parse(FILE).tasks
    out = []
    for k in range(40):  # varied flexion and loads
        t = json.loads(json.dumps(tasks[k % 3]))
        t["posture"]["trunk"]["flexion_deg"] = 40.0 + k
        out.append(t)
    out.insert(5, {"subject": {"sex": "male", "percentile": 50}})  # no posture: an error row
    return out


def test_analyze_prints_the_analysis(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    task = _tasks()[0]
    f = tmp_path / "task.json"
    f.write_text(json.dumps(task))
    assert cli.main(["analyze", str(f)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out == ssp_core.encode.analysis(ssp_core.analyze(task))
    f.write_text(json.dumps({"subject": {}}))
    assert cli.main(["analyze", str(f)]) == 1
    assert "/subject" in capsys.readouterr().err


def test_import_3dsspp(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    f = tmp_path / "b.txt"
    f.write_text(FILE)
    # the file has problems: exit status 4, the tasks that parsed written all the same
    assert cli.main(["import-3dsspp", str(f), "--analyze"]) == 4
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert len(out["tasks"]) == 3 and len(out["items"]) == 3
    assert f"{f}:" in captured.err  # the problems, by line, on stderr


def test_batch_in_process_round_trips_every_format(tmp_path: Path) -> None:
    tasks = _tasks()
    for ext in ("jsonl", "csv", "parquet"):
        tables.write_tasks(tmp_path / f"in.{ext}", tasks)
        back = [t for part in tables.read_tasks(tmp_path / f"in.{ext}", 7) for t in part]
        assert back == tasks, ext
    expected = tables.analyze_records(tasks)
    for ext in ("jsonl", "csv", "parquet"):
        out = tmp_path / f"out-{ext}.csv"
        assert (
            cli.main(
                [
                    "batch",
                    str(tmp_path / f"in.{ext}"),
                    "-o",
                    str(out),
                    "--in-process",
                    "--partition",
                    "7",
                    "-q",
                ]
            )
            == 0
        )
        rows = list(csv.DictReader(out.open()))
        assert len(rows) == len(tasks)
        assert rows[5]["error"] != "" and rows[5]["l5s1_compression_n"] == ""
        got = np.array([float(r["l5s1_compression_n"] or "nan") for r in rows])
        np.testing.assert_allclose(got, expected["l5s1_compression_n"], rtol=1e-15)


def test_dask_writes_the_same_bytes_as_in_process(tmp_path: Path) -> None:
    """Every input kind to every output kind, on two workers and in process: the same
    file byte for byte (the error row in its slot), whatever the partitions."""
    tasks = _tasks()
    tables.write_tasks(tmp_path / "in.parquet", tasks, row_group_size=10)
    tables.write_tasks(tmp_path / "in.csv", tasks)
    tables.write_tasks(tmp_path / "in.jsonl", tasks)
    outs = ("parquet", "csv", "jsonl")
    for ext in outs:
        scale.run_local(tmp_path / "in.parquet", tmp_path / f"local.{ext}", partition=9)
    with scale.client(2, processes=False) as c:
        assert len(c.scheduler_info()["workers"]) == 2
        for src in ("parquet", "csv", "jsonl"):
            for ext in outs:
                out = tmp_path / f"dask-{src}.{ext}"
                n, failed = scale.run_dask(tmp_path / f"in.{src}", out, c, partition=9)
                assert (n, failed) == (len(tasks), 1), (src, ext)  # the task without a posture
                assert out.read_bytes() == (tmp_path / f"local.{ext}").read_bytes(), (src, ext)
    assert not list(tmp_path.glob("*.parts"))  # the parts are gone
    t = pq.read_table(tmp_path / "dask-csv.parquet")
    assert t.column("index").to_pylist() == list(range(len(tasks)))
    assert t.column("error").to_pylist()[5] != ""
    assert [g.num_rows for g in (pq.ParquetFile(tmp_path / "dask-csv.parquet").metadata.row_group(k)
            for k in range(5))] == [9, 9, 9, 9, 5]  # fmt: skip


def test_the_partitions_cover_every_task_once() -> None:
    """Partitions: in order, none across a row group, at most ``partition`` tasks, and
    shorter towards the end."""
    lay = scale.Layout(40_000, (5_000,) * 8, None)
    spans = scale.spans(lay, 2, 5_000)
    assert spans[0].first == 0 and spans[-1].stop == 40_000
    assert all(a.stop == b.first for a, b in itertools.pairwise(spans))
    assert all(s.first // 5_000 == (s.stop - 1) // 5_000 == s.group for s in spans)
    assert all(s.row == s.first - 5_000 * s.group for s in spans)
    sizes = [s.stop - s.first for s in spans]
    assert max(sizes) == 5_000 and sizes[-1] <= scale.GRANULE
    assert sizes[-4:] == sorted(sizes[-4:], reverse=True)


@pytest.mark.parametrize("block_bytes", [tables.BLOCK_BYTES, 7])
def test_text_files_are_cut_where_their_tasks_begin(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, block_bytes: int
) -> None:
    """A text file read by byte ranges gives what reading it whole gives: a CSV cell
    with a line end in it, blank lines, CRLF and lone CR line ends (and the scan reads
    in blocks that end anywhere, within a CRLF too)."""
    monkeypatch.setattr(tables, "BLOCK_BYTES", block_bytes)
    tasks = _tasks()
    lines = [json.dumps(t) for t in tasks]
    jsonl = tmp_path / "t.jsonl"
    jsonl.write_bytes(("\r\n".join(lines[:20]) + "\n\n  \n" + "\r".join(lines[20:])).encode())
    csv_path = tmp_path / "t.csv"
    tables.write_tasks(csv_path, tasks)
    text = csv_path.read_text().splitlines(keepends=True)
    text.insert(3, "\r\n")  # a blank line
    quoted = "".join(text).replace("\nmale,", '\n"ma\nle",', 1)  # a line end in a cell
    assert quoted.count("\n") == len(text) + 1
    csv_path.write_text(quoted)
    for path in (jsonl, csv_path):
        whole = [t for part in tables.read_tasks(path, 1000) for t in part]
        lay = scale.layout(path, 4)  # a mark every 4 tasks
        assert lay.tasks == len(whole) == len(tasks)
        got = []
        for s in scale.spans(lay, 2, 4):
            fieldnames = lay.text.fieldnames if lay.text else None
            got += tables.read_text_range(path, s.byte_start, s.byte_stop, s.line, fieldnames)
        assert got == whole, path


def test_a_broken_line_is_named_on_dask_too(tmp_path: Path) -> None:
    inp = tmp_path / "t.jsonl"
    tables.write_tasks(inp, _tasks()[:30])
    inp.write_text(inp.read_text().replace("\n", "\n{broken\n", 1) + "\n")
    with scale.client(2, processes=False) as c, pytest.raises(FormatError, match="line 2 "):
        scale.run_dask(inp, tmp_path / "r.csv", c, partition=4)
    assert not list(tmp_path.glob(".*")) and not (tmp_path / "r.csv").exists()


def _standing_points() -> np.ndarray:
    task = threedsspp.parse(FILE).tasks[0]
    bodies = ssp_core.anthropometry.Bodies(
        *ssp_core.anthropometry.from_percentile("male", np.array([50.0]))
    )
    return lm.landmarks_of_posture(bodies, lm.posture_row(task["posture"])[None])[0]


def test_motion_csv_and_json(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    pts = _standing_points()
    f = tmp_path / "m.csv"
    with f.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                *frames.LANDMARK_COLUMNS,
                "hand_loads.right.magnitude_n",
                "hand_loads.right.vertical_deg",
                "hand_loads.right.horizontal_deg",
            ]
        )
        for k in range(3):
            w.writerow([*(pts + 0.01 * k).ravel().tolist(), 10 * k, -90, 90])
    assert cli.main(["motion", str(f), "--rate-hz", "30", "--print-request"]) == 0
    req = json.loads(capsys.readouterr().out)
    assert req["rate_hz"] == 30 and len(req["frames"]) == 3
    assert req["landmark_frame"] == {"up": "+z", "units": "m"}
    assert req["frames"][2]["hand_loads"]["right"]["magnitude_n"] == 20
    np.testing.assert_allclose(
        req["frames"][1]["landmarks"]["left_knee"], pts[lm.LANDMARK["left_knee"]] + 0.01
    )
    # the angle form
    g = tmp_path / "a.csv"
    row = lm.posture_row(threedsspp.parse(FILE).tasks[0]["posture"])
    g.write_text(",".join(frames.ANGLE_COLUMNS) + "\n" + ",".join(map(str, row)) + "\n")
    req = frames.read(g, rate_hz=10)
    assert lm.posture_row(req["frames"][0]["posture"]).tolist() == row.tolist()
    with pytest.raises(ValueError, match="rate"):
        frames.read(g)


def test_motion_c3d(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    ezc3d = pytest.importorskip("ezc3d")
    pts_m = _standing_points()
    # two markers either side of each joint centre (a virtual point between them), in mm
    labels, data = [], []
    for k, name in enumerate(lm.LANDMARKS):
        for d, tag in ((-0.02, "A"), (0.02, "B")):
            labels.append(f"{name[:6]}{k}{tag}")
            data.append((pts_m[k] + [d, 0, 0]) * 1000.0)
    n_frames = 12  # a motion has at least 10 frames
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [50.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = labels
    points = np.ones((4, len(labels), n_frames))
    points[:3] = np.array(data).T[:, :, None]
    c["data"]["points"] = points
    c.add_parameter("POINT", "UNITS", ["mm"])
    path = tmp_path / "m.c3d"
    c.write(str(path))
    markers = {name: [f"{name[:6]}{k}A", f"{name[:6]}{k}B"] for k, name in enumerate(lm.LANDMARKS)}
    mfile = tmp_path / "markers.json"
    mfile.write_text(json.dumps(markers))
    assert cli.main(["motion", str(path), "--markers", str(mfile), "--print-request"]) == 0
    req = json.loads(capsys.readouterr().out)
    assert req["rate_hz"] == 50.0 and len(req["frames"]) == n_frames
    assert req["landmark_frame"] == {"up": "+z", "units": "mm"}
    got = np.array([req["frames"][0]["landmarks"][n] for n in lm.LANDMARKS]) / 1000.0
    np.testing.assert_allclose(got, pts_m, atol=1e-4)  # C3D stores float32
    # the posture of those landmarks is the task's
    d = lm.derive_posture(got[None])
    assert d.errors[0] is None
    # the motion analysed where the core has motions; else refused clearly (exit 3)
    code = cli.main(["motion", str(path), "--markers", str(mfile)])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    body = json.loads(captured.out)
    assert body["frames"] == n_frames
    # the same as the motion request analysed directly
    want = ssp_core.encode.motion(ssp_core.analyze_motion(req))
    assert body["static"]["peaks"] == json.loads(json.dumps(want["static"]["peaks"]))


def test_usage_errors(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert cli.main(["batch", str(tmp_path / "in.txt"), "-o", str(tmp_path / "o.csv")]) == 2
    assert "not .jsonl, .csv or .parquet" in capsys.readouterr().err
    f = tmp_path / "not.txt"
    f.write_text("hello")
    assert cli.main(["import-3dsspp", str(f)]) == 1
    assert "3DSSPPBATCHFILE" in capsys.readouterr().err
    args = cli.parser().parse_args(["serve"])
    assert args.run is cli.cmd_serve
    for bad in ("0", "-3", "many"):  # a partition of no task would never end
        with pytest.raises(SystemExit) as exit_:
            cli.main(["batch", "in.csv", "-o", "out.csv", "--in-process", "--partition", bad])
        assert exit_.value.code == 2 and "--partition" in capsys.readouterr().err


# --- careless hands: what a user can do wrong, and what the command line answers -------


def _one_line_error(capsys, code: int, want: int = 1) -> str:  # type: ignore[no-untyped-def]
    err = capsys.readouterr().err
    assert code == want, err
    assert "Traceback" not in err and err.startswith("ssp: ")
    return err


def test_no_traceback_for_a_users_mistakes(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    missing = str(tmp_path / "nowhere.json")
    for argv in (
        ["analyze", missing],
        ["import-3dsspp", missing],
        ["motion", missing],
        ["batch", str(tmp_path / "nowhere.jsonl"), "-o", str(tmp_path / "o.csv")],
    ):
        assert "nowhere" in _one_line_error(capsys, cli.main(argv))
    tasks = tmp_path / "t.jsonl"
    tables.write_tasks(tasks, _tasks()[:3])
    err = _one_line_error(
        capsys, cli.main(["batch", str(tasks), "-o", str(tmp_path / "no" / "dir" / "o.csv")])
    )
    assert "does not exist" in err
    # a marker map that is not JSON, and a C3D cut short
    (tmp_path / "map.json").write_text("right_hand: RWRA")
    c3d = tmp_path / "cut.c3d"
    c3d.write_bytes(b"\x02P" + bytes(300))
    err = _one_line_error(
        capsys, cli.main(["motion", str(c3d), "--markers", str(tmp_path / "map.json")])
    )
    assert "marker map is not JSON" in err
    (tmp_path / "map.json").write_text(json.dumps({n: n for n in lm.LANDMARKS}))
    err = _one_line_error(
        capsys, cli.main(["motion", str(c3d), "--markers", str(tmp_path / "map.json")])
    )
    assert "not a readable C3D file" in err


def test_a_truncated_c3d_is_refused_in_one_line(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    ezc3d = pytest.importorskip("ezc3d")
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [50.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = list(lm.LANDMARKS)
    c["data"]["points"] = np.ones((4, len(lm.LANDMARKS), 200))
    c.add_parameter("POINT", "UNITS", ["mm"])
    full, cut = tmp_path / "full.c3d", tmp_path / "cut.c3d"
    c.write(str(full))
    data = full.read_bytes()
    cut.write_bytes(data[: len(data) // 2])  # the copy stopped half way
    markers = tmp_path / "m.json"
    markers.write_text(json.dumps({n: n for n in lm.LANDMARKS}))
    err = _one_line_error(capsys, cli.main(["motion", str(cut), "--markers", str(markers)]))
    assert err.startswith(f"ssp: {cut}: the C3D file is cut short: it declares 200 frames")


def test_a_broken_json_lines_line_is_named_and_no_output_is_left(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    lines = [json.dumps(t) for t in _tasks()[:6]]
    lines[3] = lines[3][:40]  # line 4 cut off
    inp, out = tmp_path / "t.jsonl", tmp_path / "r.csv"
    inp.write_text("\n".join(lines) + "\n")
    out.write_text("an older result\n")
    argv = ["batch", str(inp), "-o", str(out), "--partition", "2", "-q"]
    err = _one_line_error(capsys, cli.main(argv))
    assert "line 4 is not JSON" in err and "column" not in err
    # the older output untouched, and no partial file beside it
    assert out.read_text() == "an older result\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "t.jsonl"]


def test_batch_counts_analysed_and_failed(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    inp, out = tmp_path / "t.jsonl", tmp_path / "r.jsonl"
    tables.write_tasks(inp, _tasks()[:8])  # item 5 has no posture
    assert cli.main(["batch", str(inp), "-o", str(out)]) == 0
    assert capsys.readouterr().err == f"ssp: 7 tasks analysed, 1 failed -> {out}\n"
    tables.write_tasks(inp, [{"subject": {"sex": "male", "percentile": 50}}] * 2)
    assert cli.main(["batch", str(inp), "-o", str(out), "-q"]) == 1  # none analysed
    assert "0 tasks analysed, 2 failed" in capsys.readouterr().err


def test_a_small_input_runs_in_process_unless_told(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    inp, out = tmp_path / "t.csv", tmp_path / "r.csv"
    tables.write_tasks(inp, _tasks()[:4])
    assert scale.count_tasks(inp) == 4
    asked: list[tuple[int | None, str | None]] = []

    def no_cluster(workers, scheduler):  # type: ignore[no-untyped-def]
        asked.append((workers, scheduler))
        raise RuntimeError("a cluster was started")

    monkeypatch.setattr(scale, "client", no_cluster)
    assert cli.main(["batch", str(inp), "-o", str(out), "-q"]) == 0
    assert asked == [] and len(list(csv.DictReader(out.open()))) == 4
    with pytest.raises(RuntimeError, match="cluster"):
        cli.main(["batch", str(inp), "-o", str(out), "-q", "--workers", "2"])
    assert asked == [(2, None)]


def test_import_with_problems_exits_4_and_still_writes(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from .test_interop_3dsspp import METRIC

    f = tmp_path / "metric.txt"
    f.write_text(METRIC)
    assert cli.main(["import-3dsspp", str(f)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tasks"][0]["subject"]["stature_m"] == pytest.approx(1.75)
    f.write_text(METRIC.replace("HAN 49", "HAM 49"))
    assert cli.main(["import-3dsspp", str(f)]) == 4
    captured = capsys.readouterr()
    assert len(json.loads(captured.out)["tasks"]) == 1
    assert f"{f}:11: HAM: unknown command 'HAM'; no task for frame 2" in captured.err


def test_help_documents_the_exit_statuses(capsys) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    out = capsys.readouterr().out
    assert "exit status:" in out and "4  import-3dsspp" in out


def test_motion_loads_on_the_command_line(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    pts = _standing_points()
    f = tmp_path / "m.csv"
    with f.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(frames.LANDMARK_COLUMNS)
        for k in range(12):
            w.writerow((pts + 0.001 * k).ravel().tolist())
    argv = ["motion", str(f), "--rate-hz", "30", "--print-request",
            "--held-mass-kg", "5", "--hand-load-n", "left=20,-80,100"]  # fmt: skip
    assert cli.main(argv) == 0
    req = json.loads(capsys.readouterr().out)
    for frame in req["frames"]:
        assert frame["held_mass_kg"] == {"right": 5.0, "left": 5.0}
        assert frame["hand_loads"] == {
            "left": {"magnitude_n": 20.0, "vertical_deg": -80.0, "horizontal_deg": 100.0}
        }
    # analysed, the held masses weigh on the back
    heavy = cli.main(["motion", str(f), "--rate-hz", "30", "--held-mass-kg", "right=10"])
    heavy_body = json.loads(capsys.readouterr().out)
    assert heavy == 0
    assert cli.main(["motion", str(f), "--rate-hz", "30"]) == 0
    light_body = json.loads(capsys.readouterr().out)
    peak = "l5s1_compression_n"
    assert (
        heavy_body["static"]["peaks"][peak]["value"] > light_body["static"]["peaks"][peak]["value"]
    )
    # the file and the command line giving the same load is refused, not merged
    g = tmp_path / "loads.csv"
    g.write_text(
        f.read_text()
        .replace("\n", ",2\n")
        .replace("left_ankle_z,2", "left_ankle_z,held_mass_kg.right", 1)
    )
    err = _one_line_error(
        capsys, cli.main(["motion", str(g), "--rate-hz", "30", "--held-mass-kg", "5"])
    )
    assert "frame 0 gives held_mass_kg itself" in err
    err = _one_line_error(
        capsys, cli.main(["motion", str(f), "--rate-hz", "30", "--hand-load-n", "middle=5"])
    )
    assert "right or left" in err


def test_the_cli_starts_the_dask_worker_server_as_scale_would() -> None:
    """app/cli.py writes out scale's module list and environment (to start the server
    before it imports the core): the two must agree."""
    from app import cli
    from ssp_core.interop import scale

    assert cli._WORKER_MODULES == scale.WORKER_MODULES
    assert cli._WORKER_ENVIRON == scale.WORKER_ENVIRON


def test_the_workers_server_starts_before_the_core_is_imported(tmp_path: Path) -> None:
    """ssp batch starts the server its local workers fork from before this process
    imports anything of ssp_core, so that the server's import of the core and this
    process's run side by side (not one after the other)."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from app import cli\n"
        "seen = []\n"
        "cli._start_worker_server = lambda: seen.append('ssp_core' in sys.modules)\n"
        "code = cli.main(sys.argv[1:])\n"
        "print(seen, code)\n"
    )
    missing = str(tmp_path / "missing.parquet")
    for flags, started in ((["--workers", "2"], "[False]"), (["--in-process"], "[]")):
        out = subprocess.run(
            [sys.executable, "-c", code, "batch", missing, "-o", str(tmp_path / "r.csv"), *flags],
            capture_output=True,
            text=True,
            check=True,
        )
        assert out.stdout.split() == [started, "1"], out  # started (or not), then no such file


def test_ssp_batch_on_two_worker_processes_writes_what_in_process_writes(tmp_path: Path) -> None:
    """The command as a user runs it (a fresh process, a LocalCluster of two forked
    worker processes): the same bytes as --in-process, the error row in its slot."""
    import subprocess
    import sys

    tasks = _tasks()
    tables.write_tasks(tmp_path / "in.csv", tasks)
    code = "import sys\nfrom app.cli import main\nsys.exit(main(sys.argv[1:]))"
    for mode in (["--in-process"], ["--workers", "2"]):
        out = tmp_path / f"out{len(mode)}.parquet"
        argv = [sys.executable, "-c", code, "batch", str(tmp_path / "in.csv"), "-o", str(out)]
        done = subprocess.run([*argv, "--partition", "8", *mode], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        assert done.stderr.endswith(f"ssp: {len(tasks) - 1} tasks analysed, 1 failed -> {out}\n")
    a, b = (tmp_path / "out1.parquet").read_bytes(), (tmp_path / "out2.parquet").read_bytes()
    assert a == b
    assert pq.read_table(tmp_path / "out2.parquet").column("error").to_pylist()[5] != ""


BOM = b"\xef\xbb\xbf"  # as Excel's "CSV UTF-8" and Windows Notepad begin a file


def test_files_that_begin_with_a_byte_order_mark_read_as_without_it(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """The mark is dropped and nothing else (ssp_core.interop.textfile): a batch CSV or
    JSON Lines file, in process and by byte ranges as Dask workers read them, a task
    file, a motion CSV and a 3DSSPP file give what the same file without it gives. (It
    once stayed on a CSV's first column, "\\ufeffsubject.sex", and every task failed.)"""
    tasks = _tasks()
    plain_csv, plain_jsonl = tmp_path / "plain.csv", tmp_path / "plain.jsonl"
    tables.write_tasks(plain_csv, tasks)
    tables.write_tasks(plain_jsonl, tasks)
    for plain in (plain_csv, plain_jsonl):
        marked = tmp_path / f"marked{plain.suffix}"
        # Excel also ends its lines with CRLF
        marked.write_bytes(BOM + plain.read_bytes().replace(b"\n", b"\r\n"))
        whole = [t for part in tables.read_tasks(marked, 1000) for t in part]
        assert whole == [t for part in tables.read_tasks(plain, 1000) for t in part], plain
        lay = scale.layout(marked, 4)
        got = []
        for s in scale.spans(lay, 2, 4):
            fieldnames = lay.text.fieldnames if lay.text else None
            got += tables.read_text_range(marked, s.byte_start, s.byte_stop, s.line, fieldnames)
        assert got == whole, plain
        outs = []
        for inp in (plain, marked):
            out = tmp_path / f"{inp.stem}-{plain.suffix[1:]}-out.csv"
            assert cli.main(["batch", str(inp), "-o", str(out), "--in-process"]) == 0
            outs.append(out.read_bytes())
        assert outs[0] == outs[1]
    task = tmp_path / "task.json"
    task.write_bytes(BOM + json.dumps(tasks[0]).encode())
    capsys.readouterr()
    assert cli.main(["analyze", str(task)]) == 0
    assert json.loads(capsys.readouterr().out) == ssp_core.encode.analysis(
        ssp_core.analyze(tasks[0])
    )
    outs = []
    for name, raw in (("plain.txt", FILE.encode()), ("marked.txt", BOM + FILE.encode())):
        (tmp_path / name).write_bytes(raw)
        assert cli.main(["import-3dsspp", str(tmp_path / name)]) == 4  # FILE's own problems
        outs.append(capsys.readouterr())
    assert outs[0].out == outs[1].out
    assert outs[0].err.replace("plain.txt", "marked.txt") == outs[1].err
