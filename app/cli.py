"""``ssp``: the model from the command line (argparse; the console script of pyproject).

    ssp analyze TASK.json                   one task -> its analysis (JSON) on stdout
    ssp batch IN -o OUT [--workers N | --scheduler ADDR | --in-process]
                                            tasks (.jsonl, .csv, .parquet) -> results (same kinds)
    ssp import-3dsspp FILE [--analyze]      a 3DSSPP batch file -> tasks (JSON) on stdout
    ssp motion FILE [--rate-hz R] [--markers MAP.json] [--subject S.json] [--up +z|+y]
                    [--units m|mm] [--cutoff-hz HZ | --no-smoothing]
                    [--held-mass-kg [SIDE=]KG] [--hand-load-n [SIDE=]N[,V,H]]
                    [--max-gap-s S] [--print-request]
                                            a motion (.json, .csv, .c3d) -> its analysis
    ssp predict REQUEST.json [--motion-only]
                                            a lift's end conditions -> the predicted motion,
                                            its analysis and the prediction (docs/model.md §18)
    ssp report TASK.json -o job.html|job.pdf one task -> its printable report
    ssp serve                               the HTTP service, with the SSP_* settings

Progress bars appear on stderr only when it is a terminal. Every mistake a user can make
(a missing or unreadable file, an unwritable output, a file that is not what it says) is
one line ``ssp: …`` on stderr, never a traceback, and leaves no partial output file.
Exit statuses: ``EXIT_STATUSES`` below (``ssp --help`` prints them); 3, not available,
names the extra to install.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import orjson

EXIT_INVALID, EXIT_USAGE, EXIT_UNAVAILABLE, EXIT_PROBLEMS = 1, 2, 3, 4
EXIT_STATUSES = f"""exit status:
  0  done
  {EXIT_INVALID}  the input is invalid or unreadable, the output cannot be written, or
     (batch) no task could be analysed; the reason is on stderr
  {EXIT_USAGE}  usage: an unknown option, a file kind not accepted
  {EXIT_UNAVAILABLE}  not available in this installation (the message names the extra to install)
  {EXIT_PROBLEMS}  import-3dsspp: the file had problems (listed on stderr, by line); the
     tasks that could be read are written all the same"""


def _dump(value: Any) -> None:
    sys.stdout.buffer.write(orjson.dumps(value, option=orjson.OPT_INDENT_2) + b"\n")
    sys.stdout.flush()


def _fail(message: str, code: int = EXIT_INVALID) -> int:
    print(f"ssp: {message}", file=sys.stderr)
    return code


def _errors(exc: Any) -> str:
    from ssp_core.interop.columns import error_text  # the one error-to-text

    return error_text(exc)


class UserError(Exception):
    """A mistake of the user's, said in one line (exit status 1)."""


def _load_json(path: str) -> Any:
    """A JSON file's value (ssp_core.interop.textfile.read_json: a leading byte order
    mark dropped); orjson.JSONDecodeError if it is not JSON."""
    from ssp_core.interop import textfile  # (the core is imported late: _start_worker_server)

    return textfile.read_json(path)


def _read_json(path: str, what: str) -> Any:
    """A JSON file's value; UserError naming ``what`` if it is missing or not JSON."""
    try:
        return _load_json(path)
    except orjson.JSONDecodeError as exc:
        raise UserError(f"{path}: the {what} is not JSON ({exc})") from None


def _writable(path: str) -> None:
    """UserError unless a file can be created at ``path``."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise UserError(f"{path}: is a directory, not an output file")
    if not parent.is_dir():
        raise UserError(f"{path}: cannot write: the directory {parent} does not exist")
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise UserError(f"{path}: cannot write: permission denied")


def cmd_analyze(args: argparse.Namespace) -> int:
    import ssp_core

    try:
        task = ssp_core.Task.from_dict(_load_json(args.file))
        _dump(ssp_core.encode.analysis(ssp_core.analyze(task)))
    except orjson.JSONDecodeError as exc:
        return _fail(f"{args.file}: not JSON: {exc}")
    except ssp_core.InvalidInput as exc:
        return _fail(f"{args.file}: {_errors(exc)}")
    return 0


# ssp_core.interop.scale.WORKER_MODULES and WORKER_ENVIRON, written out: reading them
# would import the core (tests/test_interop_cli.py checks that they agree)
_WORKER_MODULES = ("distributed", "ssp_core.interop.scale", "pyarrow.parquet")
_WORKER_ENVIRON = {
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MALLOC_TRIM_THRESHOLD_": "65536",
}


def _start_worker_server() -> None:
    """The server local Dask workers fork from (scale.start_worker_server), started
    before this process imports anything of the core (1.5 s; :func:`main` calls this
    first), so that the server's import and this process's run side by side. The
    environment stays set here too: this process computes nothing with BLAS."""
    from multiprocessing import forkserver

    os.environ.update(_WORKER_ENVIRON)
    forkserver.set_forkserver_preload(list(_WORKER_MODULES))
    forkserver.ensure_running()


def _may_use_local_workers(args: argparse.Namespace) -> bool:
    """Whether ``ssp batch`` may start a LocalCluster (it does for a large input)."""
    return args.command == "batch" and not args.in_process and args.scheduler is None


def cmd_batch(args: argparse.Namespace) -> int:
    from ssp_core.interop import scale, tables

    try:
        tables.kind(args.input)
        tables.kind(args.output)
    except ValueError as exc:
        return _fail(str(exc), EXIT_USAGE)
    if not Path(args.input).is_file():
        raise UserError(f"{args.input}: no such file")
    _writable(args.output)
    show = sys.stderr.isatty() and not args.quiet
    try:
        if tables.kind(args.input) == "parquet":  # what the workers' rows would hide
            tables.parquet_columns(args.input)
        # a small input runs here: a cluster's start and the partitions' trips cost more
        in_process = args.in_process or (
            args.workers is None
            and args.scheduler is None
            and scale.count_tasks(args.input) <= scale.SMALL_INPUT_TASKS
        )
        # the results go to a file of this run's own, renamed to the output only when
        # the run has answered its tasks: one that cannot (no task, an unreadable input)
        # leaves an older output as it was
        with scale.atomic(args.output) as results:
            if in_process:
                done = scale.run_local(args.input, results, units=args.units,
                                       partition=args.partition, progress=show)  # fmt: skip
            else:
                # where the tasks are, read while the workers' server imports the core
                lay = scale.layout(args.input, args.partition)
                if lay.tasks == 0:
                    raise UserError(_no_tasks(args))
                with scale.client(args.workers, args.scheduler) as c:
                    done = scale.run_dask(args.input, results, c, units=args.units,
                                          partition=args.partition, progress=show,
                                          lay=lay)  # fmt: skip
            if done.tasks == 0:
                raise UserError(_no_tasks(args))
    except ValueError as exc:  # a line or row that is not a task file's
        raise UserError(f"{args.input}: {exc}") from None
    except OSError as exc:  # this run's own files are the output's
        if exc.filename is None or not _is_output_side(exc.filename, args.output):
            raise
        where = Path(args.output).absolute().parent
        raise UserError(
            f"{args.output}: cannot write: {exc.strerror or exc} (a file in {where})"
        ) from None
    if done.analysed == 0:  # every task's error is in the output, the first one here
        print(
            f"ssp: {args.input}: 0 tasks analysed, {done.failed} failed "
            f"({_first_error(Path(args.output))}) -> {args.output}",
            file=sys.stderr,
        )
        return EXIT_INVALID
    if not args.quiet:
        print(
            f"ssp: {done.analysed} tasks analysed, {done.failed} failed -> {args.output}",
            file=sys.stderr,
        )
    return 0


def _no_tasks(args: argparse.Namespace) -> str:
    what = "is empty" if Path(args.input).stat().st_size == 0 else "holds no task"
    return f"{args.input}: the file {what}; {args.output} not written"


def _first_error(results: Path) -> str:
    """The first row's task and error of a results file whose every row failed."""
    from ssp_core.interop import tables

    k = tables.kind(results)
    if k == "parquet":
        import pyarrow.parquet as pq

        first = pq.ParquetFile(results).read_row_group(0, columns=["index", "error"])
        index, error = first.column("index")[0].as_py(), first.column("error")[0].as_py()
    elif k == "csv":
        import csv

        with open(results, newline="", encoding="utf-8") as f:
            row = next(csv.DictReader(f))
        index, error = row["index"], row["error"]
    else:
        with open(results, "rb") as f:
            row = orjson.loads(f.readline())
        index, error = row["index"], row["error"]
    return f"task {index}: {error}"


def _is_output_side(filename: str | bytes | int, output: str) -> bool:
    """Whether ``filename`` is one of the files a run writes beside ``output``: its
    temporary results (scale.atomic: ``.STEM.PID.partial.EXT``, one inside the other)
    and their parts."""
    if not isinstance(filename, str):
        return False
    out = Path(output).absolute()
    stem = out.stem.lstrip(".") + "."
    path = Path(filename).absolute()
    return any(
        p.parent == out.parent and p.name[:1] == "." and p.name.lstrip(".").startswith(stem)
        for p in (path, *path.parents)
    )


def cmd_import(args: argparse.Namespace) -> int:
    from ssp_core.interop import textfile, threedsspp

    try:
        imported = threedsspp.parse(Path(args.file).read_text(encoding=textfile.ENCODING))
    except threedsspp.NotABatchFile as exc:
        return _fail(f"{args.file}: {exc}")
    except UnicodeDecodeError as exc:
        return _fail(f"{args.file}: byte {exc.start} is not UTF-8 text")
    for p in imported.problems:
        print(f"{args.file}:{p['line']}: {p['command']}: {p['message']}", file=sys.stderr)
    if imported.problems:
        n = len(imported.problems)
        print(
            f"ssp: {args.file}: {n} problem{'s' if n > 1 else ''}; "
            f"{len(imported.tasks)} tasks written",
            file=sys.stderr,
        )
    out: dict[str, Any] = imported._asdict()
    if args.analyze:
        import ssp_core

        tasks = [ssp_core.Task.from_dict(t) for t in imported.tasks]
        results = ssp_core.encode.analyses(ssp_core.analyze_batch(tasks)) if tasks else []
        out["items"] = [
            {"index": i, "error": {"errors": r.errors}}
            if isinstance(r, ssp_core.InvalidInput)
            else {"index": i, "result": r}
            for i, r in enumerate(results)
        ]
    _dump(out)
    return EXIT_PROBLEMS if imported.problems else 0


def cmd_motion(args: argparse.Namespace) -> int:
    from ssp_core.errors import FormatError
    from ssp_core.interop import frames

    if Path(args.file).is_dir():
        raise UserError(f"{args.file}: is a directory, not a motion file")
    try:
        kind = frames.kind(args.file)
    except FormatError as exc:
        return _fail(f"{args.file}: {exc}", EXIT_USAGE)
    _check_motion_options(args, kind)
    if not Path(args.file).is_file():
        raise UserError(f"{args.file}: no such file")
    markers = subject = None
    if args.markers:
        try:
            markers = frames.marker_map(_read_json(args.markers, "marker map"))
        except FormatError as exc:
            raise UserError(f"{args.markers}: {exc}") from None
    if args.subject:
        subject = _read_json(args.subject, "subject")
        if not isinstance(subject, dict):
            raise UserError(
                f'{args.subject}: the subject is a JSON object ({{"sex": "female", '
                f'"percentile": 50}}), not {type(subject).__name__}'
            )
    smoothing = (
        {"method": "none"}
        if args.no_smoothing
        else {"method": "butterworth", "cutoff_hz": args.cutoff_hz}
        if args.cutoff_hz is not None
        else None
    )
    try:
        csv = kind == "csv"  # a C3D's rate and units: checked against the file's, below
        req = frames.read(args.file, rate_hz=args.rate_hz if csv else None, markers=markers,
                          subject=subject, up=args.up, units=args.units if csv else None,
                          smoothing=smoothing)  # fmt: skip
        _check_file_values(req, args, kind)
        _apply_loads(req, args)
    except UnicodeDecodeError as exc:
        return _fail(
            f"{args.file}: byte {exc.start} is not UTF-8 text (ssp reads UTF-8; in Excel, "
            'save as "CSV UTF-8 (Comma delimited)")'
        )
    except orjson.JSONDecodeError as exc:
        return _fail(f"{args.file}: not JSON: {exc}")
    except ValueError as exc:
        return _fail(f"{args.file}: {exc}")
    if args.max_gap_s is not None:
        req["max_gap_s"] = args.max_gap_s
    if args.print_request:
        _dump(req)
        return 0
    import ssp_core

    try:  # the motion model (docs/model.md §14) and its JSON shape
        _dump(ssp_core.encode.motion(ssp_core.analyze_motion(req)))
    except ssp_core.InvalidInput as exc:
        return _fail(f"{args.file}: {_motion_errors(exc, args, kind)}")
    return 0


# what each motion option is for: the file kinds it applies to (docs/model.md §14)
_MOTION_OPTIONS = {
    "subject": ("--subject", ("csv", "c3d")),
    "up": ("--up", ("csv", "c3d")),
    "units": ("--units", ("csv", "c3d")),
    "markers": ("--markers", ("c3d",)),
    "cutoff_hz": ("--cutoff-hz", ("csv", "c3d")),
    "no_smoothing": ("--no-smoothing", ("csv", "c3d")),
}


def _check_motion_options(args: argparse.Namespace, kind: str) -> None:
    """UserError for an option that does not apply to the file's kind (it would be
    ignored) or that the kind needs and was not given."""
    for dest, (option, kinds) in _MOTION_OPTIONS.items():
        if getattr(args, dest) in (None, False) or kind in kinds:
            continue
        why = (
            "a JSON motion gives its own subject, landmark_frame and smoothing (set them "
            "in the file)"
            if kind == "json"
            else "it is for a C3D file's markers"
        )
        raise UserError(f"{args.file}: {option} does not apply to a {kind.upper()} file: {why}")
    if kind == "csv" and args.rate_hz is None:
        raise UserError(f"{args.file}: a CSV motion needs its frame rate: --rate-hz HZ")
    if kind == "c3d" and args.markers is None:
        raise UserError(
            f"{args.file}: a C3D motion needs a marker map: --markers MAP.json "
            "({joint centre: marker label or [labels]})"
        )


def _check_file_values(req: dict[str, Any], args: argparse.Namespace, kind: str) -> None:
    """--rate-hz, --units and --max-gap-s against what the file gives itself: the same
    value, or none in the file (then the option gives it); never a silent replacement."""
    if kind == "c3d":
        rate, unit = req["rate_hz"], req["landmark_frame"]["units"]
        if args.rate_hz is not None and args.rate_hz != rate:
            raise UserError(
                f"{args.file}: --rate-hz {args.rate_hz:g} is not the C3D file's own point "
                f"rate, {rate:g} Hz (a C3D file gives its rate; leave --rate-hz out)"
            )
        if args.units is not None and args.units != unit:
            raise UserError(
                f"{args.file}: --units {args.units} is not the C3D file's own point units, "
                f"{unit} (a C3D file gives its units; leave --units out)"
            )
    if kind == "json":
        given = (("rate_hz", "--rate-hz", args.rate_hz), ("max_gap_s", "--max-gap-s",
                 args.max_gap_s))  # fmt: skip
        for key, option, value in given:
            if value is None:
                continue
            if key in req:
                raise UserError(
                    f"{args.file}: the JSON motion gives its own {key} "
                    f"({orjson.dumps(req[key]).decode()[:20]}); {option} would replace it "
                    "(give it in one place)"
                )
            if key == "rate_hz":
                req[key] = value


def _motion_errors(exc: Any, args: argparse.Namespace, kind: str) -> str:
    """The motion's errors in one line, a field the command line set named by its option
    (the default smoothing cut-off that a low rate refuses: what to give instead)."""
    from ssp_core.data import constants as K

    own = {"/max_gap_s": "--max-gap-s"} if args.max_gap_s is not None else {}
    if kind != "json":
        own["/rate_hz"] = "--rate-hz"
    parts = []
    for e in exc.errors:
        pointer, message, accepted = e["pointer"], e["message"], e["accepted"]
        if kind != "json" and pointer == "/smoothing/cutoff_hz":
            pointer = (
                "--cutoff-hz"
                if args.cutoff_hz is not None
                else (f"the default smoothing cut-off ({K.BUTTERWORTH_CUTOFF_DEFAULT_HZ:g} Hz)")
            )
            accepted += "; give --cutoff-hz HZ, or --no-smoothing"
        pointer = own.get(pointer, pointer)
        parts.append(f"{pointer}: {message} (accepted: {accepted})")
    return "; ".join(parts)


def _side_value(text: str, option: str) -> tuple[tuple[str, ...], list[float]]:
    """``[SIDE=]a[,b,…]`` -> the sides (right, left, or both) and the numbers."""
    side, _, value = text.rpartition("=")
    sides = {"": ("right", "left"), "right": ("right",), "left": ("left",)}
    if side not in sides:
        raise ValueError(f"{option} {text}: the side is right or left (or none for both)")
    try:
        numbers = [float(v) for v in value.split(",")]
    except ValueError:
        raise ValueError(f"{option} {text}: not a number") from None
    return sides[side], numbers


def _apply_loads(req: dict[str, Any], args: argparse.Namespace) -> None:
    """--held-mass-kg and --hand-load-n on every frame (a frame that gives its own is an
    error: the file and the command line would disagree). Each value is checked here,
    once, against the model's ranges (not once per frame)."""
    from ssp_core.motion import HeldMass
    from ssp_core.task import HandLoad
    from ssp_core.validation import validate

    def checked(model: Any, value: dict[str, Any], option: str, text: str) -> None:
        try:
            validate(model, value)
        except ValueError as exc:  # ssp_core.InvalidInput
            e = exc.errors[0]  # type: ignore[attr-defined]
            name = e["pointer"].rpartition("/")[2] + " " if model is HandLoad else ""
            raise ValueError(
                f"{option} {text}: {name}{e['message']} (accepted: {e['accepted']})"
            ) from None

    given: dict[str, dict[str, Any]] = {"held_mass_kg": {}, "hand_loads": {}}
    for text in args.held_mass_kg or []:
        sides, v = _side_value(text, "--held-mass-kg")
        if len(v) != 1:
            raise ValueError(f"--held-mass-kg {text}: one mass in kg")
        checked(HeldMass, dict.fromkeys(sides, v[0]), "--held-mass-kg", text)
        given["held_mass_kg"].update(dict.fromkeys(sides, v[0]))
    for text in args.hand_load_n or []:
        sides, v = _side_value(text, "--hand-load-n")
        if len(v) not in (1, 3):
            raise ValueError(
                f"--hand-load-n {text}: the magnitude in N, or magnitude,vertical_deg,"
                "horizontal_deg"
            )
        vert, hor = (v[1], v[2]) if len(v) == 3 else (-90.0, 90.0)  # straight down
        load = {"magnitude_n": v[0], "vertical_deg": vert, "horizontal_deg": hor}
        checked(HandLoad, load, "--hand-load-n", text)
        given["hand_loads"].update({s: dict(load) for s in sides})
    frames = req.get("frames")
    if not isinstance(frames, list):
        return  # the validation names /frames
    for key, value in given.items():
        if not value:
            continue
        for k, frame in enumerate(frames):
            if not isinstance(frame, dict):
                continue
            if frame.get(key) is not None:
                raise ValueError(
                    f"frame {k} gives {key} itself; --{key.replace('_', '-')} would replace "
                    "it (give the loads in one place)"
                )
            frame[key] = {s: (dict(v) if isinstance(v, dict) else v) for s, v in value.items()}


def cmd_predict(args: argparse.Namespace) -> int:
    import ssp_core
    from ssp_core import predict

    try:
        answer = predict.predict_lift(_load_json(args.file))
    except orjson.JSONDecodeError as exc:
        return _fail(f"{args.file}: not JSON: {exc}")
    except ssp_core.InvalidInput as exc:
        return _fail(f"{args.file}: {_errors(exc)}")
    for w in answer["warnings"]:
        print(f"ssp: warning {w['code']}: {w['message']}", file=sys.stderr)
    _dump(answer["motion"] if args.motion_only else answer)
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    import ssp_core
    from ssp_core.interop.scale import atomic

    from . import report

    out = Path(args.output)
    fmt = out.suffix.lower().lstrip(".")
    if fmt not in report.FORMATS:
        return _fail(f"{args.output}: the report is .html or .pdf", EXIT_USAGE)
    _writable(args.output)
    try:
        task = ssp_core.Task.from_dict(_read_json(args.file, "task"))
        document = report.render(task, fmt)
    except ssp_core.InvalidInput as exc:
        return _fail(f"{args.file}: {_errors(exc)}")
    with atomic(out) as tmp:  # no partial report if the write fails
        tmp.write_bytes(document)
    return 0


def cmd_serve(args: argparse.Namespace) -> int:
    from app.__main__ import main as serve

    serve()
    return 0


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of at least 1")
    return value


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ssp",
        description="3-D static strength prediction.",
        epilog=EXIT_STATUSES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = p.add_subparsers(dest="command", required=True)

    a = sub.add_parser("analyze", help="one task (JSON file) -> its analysis on stdout")
    a.add_argument("file")
    a.set_defaults(run=cmd_analyze)

    b = sub.add_parser("batch", help="many tasks -> results (.jsonl, .csv, .parquet)")
    b.add_argument("input")
    b.add_argument("-o", "--output", required=True)
    b.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        help="Dask LocalCluster workers (default: every core, for an input of more than "
        "20 000 tasks; a smaller one runs in this process)",
    )
    b.add_argument("--scheduler", default=None, help="address of a Dask scheduler")
    b.add_argument("--in-process", action="store_true", help="no Dask: this process only")
    b.add_argument(
        "--partition",
        type=_positive_int,
        default=5000,
        help="tasks per partition at most (and per row group of a Parquet output)",
    )
    b.add_argument("--units", choices=("si", "english"), default="si")
    b.add_argument("-q", "--quiet", action="store_true")
    b.set_defaults(run=cmd_batch)

    i = sub.add_parser("import-3dsspp", help="a 3DSSPP batch file -> tasks (JSON)")
    i.add_argument("file")
    i.add_argument("--analyze", action="store_true", help="also analyse the tasks")
    i.set_defaults(run=cmd_import)

    m = sub.add_parser(
        "motion",
        help="a motion (.json, .csv, .c3d) -> its analysis",
        description="A motion file -> its analysis (docs/model.md §14). A JSON file is the "
        "motion request itself (POST /v1/motions); the options that describe a CSV or C3D "
        "file (--subject, --up, --units, --markers, --cutoff-hz, --no-smoothing) are refused "
        "with it, and --rate-hz and --max-gap-s only fill what it does not give. A C3D "
        "file gives its own rate and units.",
    )
    m.add_argument("file", help="the motion: .json, .csv (comma-separated, UTF-8) or .c3d")
    m.add_argument(
        "--rate-hz",
        type=float,
        default=None,
        help="frame rate, Hz (a CSV needs it; a C3D gives its own, which it must match)",
    )
    m.add_argument("--markers", default=None, help="C3D: JSON map of joint centre -> marker(s)")
    m.add_argument(
        "--subject", default=None, help="CSV, C3D: JSON file of the subject (default male P50)"
    )
    m.add_argument(
        "--up", choices=("+z", "+y"), default=None, help="CSV, C3D: the lab's up axis (+z)"
    )
    m.add_argument(
        "--units",
        choices=("m", "mm"),
        default=None,
        help="CSV: the landmark columns' units (m); a C3D gives its own",
    )
    smoothing = m.add_mutually_exclusive_group()
    smoothing.add_argument(
        "--cutoff-hz",
        type=float,
        default=None,
        metavar="HZ",
        help="CSV, C3D: the smoothing's Butterworth cut-off (default 6 Hz; below half the rate)",
    )
    smoothing.add_argument(
        "--no-smoothing",
        action="store_true",
        help="CSV, C3D: the postures as given, not smoothed",
    )
    m.add_argument(
        "--held-mass-kg",
        action="append",
        metavar="[SIDE=]KG",
        help="a mass held in each hand (right=KG or left=KG for one), on every frame",
    )
    m.add_argument(
        "--hand-load-n",
        action="append",
        metavar="[SIDE=]N[,V,H]",
        help="a force on each hand (right=… or left=… for one), N, straight down unless "
        "its vertical and horizontal angles (deg) follow, on every frame",
    )
    m.add_argument(
        "--max-gap-s",
        type=float,
        default=None,
        help="the longest gap of a landmark that is filled (default 0.1 s)",
    )
    m.add_argument(
        "--print-request",
        action="store_true",
        help="write the motion request instead of analysing it",
    )
    m.set_defaults(run=cmd_motion)

    pr = sub.add_parser("predict", help="a lift's end conditions -> its predicted motion")
    pr.add_argument("file", help="the body of POST /v1/motions:predict (JSON)")
    pr.add_argument(
        "--motion-only",
        action="store_true",
        help="write only the motion (a POST /v1/motions body, for ssp motion)",
    )
    pr.set_defaults(run=cmd_predict)
    r = sub.add_parser("report", help="one task (JSON file) -> its report (.html or .pdf)")
    r.add_argument("file", help="the task, as POST /v1/analyses takes it")
    r.add_argument("-o", "--output", required=True, help="job.html or job.pdf")
    r.set_defaults(run=cmd_report)

    s = sub.add_parser("serve", help="the HTTP service (SSP_HOST, SSP_PORT, … settings)")
    s.set_defaults(run=cmd_serve)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if _may_use_local_workers(args):  # before the first import of ssp_core, below
        _start_worker_server()
    from ssp_core.extras import MissingExtra

    try:
        code: int = args.run(args)
    except MissingExtra as exc:  # an optional part that is not installed: name its extra
        return _fail(f"{args.command}: {exc}", EXIT_UNAVAILABLE)
    except UserError as exc:
        return _fail(str(exc))
    except OSError as exc:  # a file the user named cannot be read or written
        name = exc.filename if exc.filename is not None else ""
        return _fail(f"{name}: {exc.strerror or exc}" if name else str(exc))
    except KeyboardInterrupt:
        return 130
    return code


if __name__ == "__main__":
    raise SystemExit(main())
