"""Motion files -> a motion request (``POST /v1/motions``'s JSON): frames from JSON, CSV
or C3D.

- JSON: the request itself.
- CSV (comma-separated, UTF-8; the first line is the header): one row per frame; either
  a column per landmark coordinate (``right_hand_x``, ``right_hand_y``, ``right_hand_z``,
  … for the 12 joint centres of docs/model.md §13) or a column per posture angle
  (``trunk_flexion_deg``, ``right_upper_arm_vertical_deg``, …: the posture's JSON path
  joined by ``_``); optional load columns, the same on no frame unless given
  (:data:`LOAD_COLUMNS`): ``held_mass_kg.right`` and ``held_mass_kg.left`` (a mass held
  in that hand) and ``hand_loads.right.magnitude_n``, ``….vertical_deg``,
  ``….horizontal_deg`` (the three of a hand together; the same for ``left``). Anything
  else is refused, once, naming the column: an unknown or misspelt column, a column
  named twice, a row with more or fewer cells than the header, a row of empty cells.
- C3D (read with ezc3d): the points named in a marker map ``{joint centre: label or
  [labels]}`` (a list is the mean of its markers: a virtual joint centre between two
  markers), the file's point rate and units (mm or m).

A landmark coordinate the capture lost in a frame (an empty CSV cell or one that says
``NaN``, as MATLAB and pandas write a lost marker; a C3D marker without data) is
``null`` in the request, that coordinate only: short gaps are filled and reported,
others named, by ``ssp_core.gaps`` when the motion is validated. Every other cell must
be a number: an empty angle, held-mass or hand-load cell is refused naming its line and
column (a held mass of nothing is 0, written out).
"""

from __future__ import annotations

import csv
import difflib
import io
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import landmarks as lm
from ..data import constants as K
from ..errors import FormatError
from ..extras import require
from ..motion import HeldMass
from ..task import HandLoad, HandLoads
from . import textfile
from .tables import DECIMAL, EXCEL_CSV, separator_of, unflatten

#: CSV columns of the landmark form, in LANDMARKS order, x y z each
LANDMARK_COLUMNS: tuple[str, ...] = tuple(f"{n}_{ax}" for n in lm.LANDMARKS for ax in "xyz")
#: CSV columns of the angle form, in landmarks.ANGLES order
ANGLE_COLUMNS: tuple[str, ...] = tuple(p.strip("/").replace("/", "_") for p in lm.ANGLES)
#: optional CSV columns of either form: a frame's held masses and hand loads (dotted JSON
#: paths into the frame)
HELD_MASS_COLUMNS: tuple[str, ...] = tuple(f"held_mass_kg.{s}" for s in HeldMass.model_fields)
HAND_LOAD_COLUMNS: tuple[str, ...] = tuple(
    f"hand_loads.{s}.{f}" for s in HandLoads.model_fields for f in HandLoad.model_fields
)
LOAD_COLUMNS = HELD_MASS_COLUMNS + HAND_LOAD_COLUMNS
#: what a landmark cell says for a coordinate the capture lost (compared lower-case)
GAP_CELLS = frozenset({"", "nan"})
#: the motion file kinds, by extension
KINDS = {".json": "json", ".csv": "csv", ".c3d": "c3d"}
_FORMS = {"landmarks": LANDMARK_COLUMNS, "posture": ANGLE_COLUMNS}
_FORM_WORDS = {
    "landmarks": "a column per landmark coordinate (right_hand_x, right_hand_y, …)",
    "posture": "a column per posture angle (trunk_flexion_deg, …)",
}
_SCALE = {"m": 1.0, "mm": K.MM_PER_M}  # lab units per metre


def kind(path: str | Path) -> str:
    """ "json", "csv" or "c3d" by the file's extension (FormatError otherwise)."""
    found = KINDS.get(Path(path).suffix.lower())
    if found is None:
        raise FormatError(
            f"a motion file is .json, .csv or .c3d (by its extension); "
            f"{Path(path).suffix or 'no extension'} is not one of them"
        )
    return found


def request(
    frames: Sequence[Mapping[str, Any]],
    rate_hz: float,
    subject: Mapping[str, Any],
    landmark_frame: Mapping[str, str] | None = None,
    options: Mapping[str, Any] | None = None,
    smoothing: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """A motion request from its parts."""
    out: dict[str, Any] = {"subject": dict(subject), "rate_hz": rate_hz, "frames": list(frames)}
    if landmark_frame is not None:
        out["landmark_frame"] = dict(landmark_frame)
    if options:
        out["options"] = dict(options)
    if smoothing is not None:
        out["smoothing"] = dict(smoothing)
    return out


def _listed(names: Sequence[str], most: int = 6) -> str:
    shown = ", ".join(names[:most])
    return shown + (f" and {len(names) - most} more" if len(names) > most else "")


def _unknown_words(unknown: Sequence[str], known: Sequence[str]) -> str:
    """The unknown columns, each with the known one it most looks like."""
    words = []
    for name in unknown:
        if name.lower() in known:
            words.append(f"{name} (names are lower case: {name.lower()})")
            continue
        close = difflib.get_close_matches(name, known, n=1, cutoff=0.8)
        words.append(f"{name} (did you mean {close[0]}?)" if close else name)
    return _listed(words)


def _header(header: list[str], line: int) -> tuple[list[str], str]:
    """The header's column names (surrounding spaces dropped) and the form they give;
    FormatError saying what is wrong with it."""
    sep = separator_of(header)
    if sep is not None:
        raise FormatError(
            f"line {line} is separated by {sep}s; ssp reads comma-separated values ({EXCEL_CSV})"
        )
    names = [h.strip() for h in header]
    twice = [n for n, c in Counter(n for n in names if n).items() if c > 1]
    if twice:
        where = "; ".join(
            f"{n} in columns {', '.join(str(i + 1) for i, m in enumerate(names) if m == n)}"
            for n in twice
        )
        raise FormatError(f"the header names a column twice: {where}; give each column once")
    given = set(names) - {""}
    matched = {form: len(given & set(cols)) for form, cols in _FORMS.items()}
    if not any(matched.values()):
        lowered = {n.lower() for n in given}
        hint = (
            "; column names are lower case (right_hand_x, not RIGHT_HAND_X)"
            if lowered & (set(LANDMARK_COLUMNS) | set(ANGLE_COLUMNS))
            else f"; line {line} is {','.join(header)[:40]!r}, not a header (a comment?): "
            "delete the lines above the header"
            if header[0].lstrip().startswith("#")
            else f"; line {line} names {_listed(sorted(given), 3) or 'no column'}"
        )
        raise FormatError(
            "the first line must be the header: "
            f"{_FORM_WORDS['landmarks']} or {_FORM_WORDS['posture']}" + hint
        )
    if all(len(cols) == matched[form] for form, cols in _FORMS.items()):
        raise FormatError("the header has both landmark and posture angle columns; give one form")
    form = max(_FORMS, key=lambda f: (matched[f] == len(_FORMS[f]), matched[f]))
    cols = _FORMS[form]
    known = (*cols, *LOAD_COLUMNS)
    missing = [c for c in cols if c not in given]
    unknown = [n for n in names if n and n not in known]
    accepted = (
        f"accepted: {_FORM_WORDS[form]}, and optionally {', '.join(HELD_MASS_COLUMNS)}, "
        "hand_loads.right.magnitude_n, hand_loads.right.vertical_deg, "
        "hand_loads.right.horizontal_deg (and the same for left)"
    )
    other = _FORMS["posture" if form == "landmarks" else "landmarks"]
    if missing:
        raise FormatError(
            f"the header's columns are of the {form} form, and it lacks "
            f"{_listed(missing)}"
            + (f"; unknown {_unknown_words(unknown, [*known, *other])}" if unknown else "")
            + f"; {accepted}"
        )
    if unknown:
        one = len(unknown) == 1
        raise FormatError(
            f"{'column' if one else 'columns'} {_unknown_words(unknown, [*known, *other])} "
            f"{'is not a known column' if one else 'are not known columns'}; {accepted}"
        )
    for side in HandLoads.model_fields:
        group = [c for c in HAND_LOAD_COLUMNS if c.startswith(f"hand_loads.{side}.")]
        have = [c for c in group if c in given]
        if have and len(have) < len(group):
            lacking = [c for c in group if c not in given]
            raise FormatError(
                f"a hand load is its magnitude and direction: {', '.join(have)} needs "
                f"{', '.join(lacking)} too"
            )
    return names, form


def _number(cell: str, line: int, column: str, *, gap: bool, units: str) -> float | None:
    """A cell's number (None for a gap, where ``gap``); FormatError naming line and
    column otherwise."""
    if gap and cell.lower() in GAP_CELLS:
        return None  # a marker the capture lost: a gap (ssp_core.gaps)
    where = f"line {line}, column {column}"
    if cell == "":
        empty = (
            "give 0 for nothing held"
            if column in HELD_MASS_COLUMNS
            else "give 0 (magnitude_n) for no load"
            if column in HAND_LOAD_COLUMNS
            else "every posture angle needs a number"
        )
        raise FormatError(f"{where}: empty; {empty}")
    if not DECIMAL.fullmatch(cell):  # (tables: float() would take 1_000, infinity, １２)
        raise FormatError(
            f"{where}: {cell[:20]!r} is not a number"
            + (
                " (an empty cell or NaN is a gap)"
                if gap
                else " (only a landmark coordinate may be missing)"
                if cell.lower() in GAP_CELLS
                else ""
            )
        )
    value = float(cell)
    if not math.isfinite(value):
        raise FormatError(f"{where}: {cell[:20]!r} is too large to be a number")
    if gap:
        bound = K.LANDMARK_COORDINATE_MAX_M * _SCALE[units]
        if abs(value) > bound:
            raise FormatError(
                f"{where}: {cell[:20]} {units} is more than {bound:g} {units} from the lab "
                f"origin (accepted: coordinates within ±{bound:g} {units}"
                + (f", {K.LANDMARK_COORDINATE_MAX_M:g} m" if units != "m" else "")
                + f"; are the units {units}?)"
            )
    return value


def csv_frames(text: str, units: str = "m") -> tuple[list[dict[str, Any]], str]:
    """The frames of a motion CSV and its form ("landmarks" or "posture"); ``units``
    those of landmark columns ("m" or "mm"). FormatError names the line (the file's
    own, counting blank lines) and column of what cannot be read."""
    if units not in _SCALE:
        raise FormatError(f"the units are {units!r}; accepted: m, mm")
    reader = csv.reader(io.StringIO(text, newline=""))
    header: list[str] | None = None
    last = 0  # the reader's line count after the previous record
    frames: list[dict[str, Any]] = []
    names: list[str] = []
    form = ""
    cols: tuple[str, ...] = ()
    try:
        for row in reader:
            line, last = last + 1, reader.line_num
            if not row:
                continue  # a blank line
            if header is None:
                header = row
                names, form = _header(header, line)
                cols = _FORMS[form]
                continue
            cells = [c.strip() for c in row]
            if not any(cells):
                raise FormatError(
                    f"line {line}: every cell is empty (an empty row, as a spreadsheet "
                    "leaves them?); delete it: each row is a frame, and a row left out "
                    "would shift the time of every frame after it"
                )
            if len(cells) > len(names) and any(cells[len(names) :]):
                extra = next(c for c in cells[len(names) :] if c)
                raise FormatError(
                    f"line {line}: {len(cells)} cells, more than the header's {len(names)} "
                    f"columns (the first extra one is {extra[:20]!r})"
                )
            if len(cells) < len(names) and any(names[len(cells) :]):
                raise FormatError(
                    f"line {line}: {len(cells)} cells, fewer than the header's {len(names)} "
                    "columns (a row cut short?)"
                )
            by_name: dict[str, str] = {}
            for i, (name, cell) in enumerate(zip(names, cells, strict=False)):
                if name:
                    by_name[name] = cell
                elif cell:
                    raise FormatError(
                        f"line {line}, column {i + 1}: {cell[:20]!r} under no column name "
                        "in the header"
                    )
            is_lm = form == "landmarks"
            values = [_number(by_name[c], line, c, gap=is_lm, units=units) for c in cols]
            if is_lm:
                frame: dict[str, Any] = {
                    "landmarks": {
                        n: None
                        if values[3 * i : 3 * i + 3] == [None] * 3
                        else values[3 * i : 3 * i + 3]
                        for i, n in enumerate(lm.LANDMARKS)
                    }
                }
            else:
                frame = {"posture": lm.posture_dict(np.array(values))}
            loads = {
                c: _number(by_name[c], line, c, gap=False, units=units)
                for c in LOAD_COLUMNS
                if c in by_name
            }
            frame.update(unflatten(loads))  # (numbers already: kept as they are)
            frames.append(frame)
    except csv.Error as exc:  # e.g. a NUL byte, or a field past the csv module's limit
        raise FormatError(f"line {reader.line_num}: not readable as CSV ({exc})") from None
    if header is None:
        raise FormatError(
            "the CSV is empty (no header, no frames); its first line must be the header: "
            f"{_FORM_WORDS['landmarks']} or {_FORM_WORDS['posture']}"
        )
    if not frames:
        raise FormatError("the CSV has a header and no frames (one row per frame)")
    return frames, form


def marker_map(value: Any) -> dict[str, tuple[str, ...]]:
    """A C3D marker map ``{joint centre: label or [labels]}`` checked: an object naming
    each of the 12 joint centres (and nothing else) with a label, or a non-empty list of
    labels, each a non-empty string. FormatError names what is wrong."""
    if not isinstance(value, Mapping):
        raise FormatError(
            "the marker map is a JSON object {joint centre: marker label or [labels]}, "
            f"not {type(value).__name__}"
        )
    unknown = [k for k in value if k not in lm.LANDMARKS]
    if unknown:
        raise FormatError(
            f"{_unknown_words(unknown, lm.LANDMARKS)} "
            f"{'is not a joint centre' if len(unknown) == 1 else 'are not joint centres'}; "
            f"accepted: {', '.join(lm.LANDMARKS)}"
        )
    missing = [name for name in lm.LANDMARKS if name not in value]
    if missing:
        raise FormatError(f"the marker map names no marker for {', '.join(missing)}")
    out = {}
    for name in lm.LANDMARKS:
        wanted = value[name]
        group = [wanted] if isinstance(wanted, str) else wanted
        if (
            not isinstance(group, list | tuple)
            or not group
            or not all(isinstance(s, str) and s.strip() for s in group)
        ):
            raise FormatError(
                f"{name}: {_json_text(wanted)} is not a marker label; accepted: a label "
                '("RWRA") or a non-empty list of labels (["RWRA", "RWRB"]: their mean)'
            )
        out[name] = tuple(s.strip() for s in group)
    return out


def _json_text(value: Any) -> str:
    import orjson

    try:
        return orjson.dumps(value).decode()[:40]
    except TypeError:
        return repr(value)[:40]


def c3d_frames(
    path: str | Path, markers: Mapping[str, Any]
) -> tuple[list[dict[str, Any]], float, str]:
    """The landmark frames of a C3D file (frames, point rate in Hz, units "m" or "mm")."""
    ezc3d = require("ezc3d", "c3d")

    groups = marker_map(markers)
    try:
        c = ezc3d.c3d(str(path))
    except Exception as exc:  # ezc3d raises RuntimeError, IOError, … for a damaged file
        raise FormatError(f"not a readable C3D file ({exc})") from None
    point = c["parameters"].get("POINT", {})

    def param(name: str) -> list[Any]:
        value = list(point.get(name, {}).get("value", []))
        if not value:
            raise FormatError(f"the C3D file has no POINT:{name} parameter")
        return value

    labels = [str(s).strip() for s in param("LABELS")]
    rate = float(param("RATE")[0])
    unit = str(param("UNITS")[0]).strip().lower()
    # ezc3d reads a file cut short without a word (and adjusts its own header): the
    # frames it read against the count the file's header declares (words 4 and 5, the
    # first and last frame; Intel byte order, as the writers in use write it)
    read_n = int(np.asarray(c["data"]["points"]).shape[-1])
    with open(path, "rb") as f:
        head = f.read(10)
    first, last = int.from_bytes(head[6:8], "little"), int.from_bytes(head[8:10], "little")
    want_n = last - first + 1 if last < 0xFFFF else 0  # more frames: POINT:FRAMES, not checked
    if read_n < want_n:
        raise FormatError(
            f"the C3D file is cut short: it declares {want_n} frames and holds {read_n}"
        )
    if unit not in _SCALE:
        raise FormatError(f"the C3D point units are {unit!r}; accepted: mm, m")
    points = np.asarray(c["data"]["points"], dtype=float)[:3]  # (3, markers, frames)
    centres = []
    for name in lm.LANDMARKS:
        idx = []
        for label in groups[name]:
            if label not in labels:
                raise FormatError(f"{name}: no marker {label!r} in the file")
            idx.append(labels.index(label))
        centres.append(points[:, idx, :].mean(axis=1))  # (3, frames)
    xyz = np.stack(centres, axis=0).transpose(2, 0, 1)  # (frames, 12, 3)
    bound = K.LANDMARK_COORDINATE_MAX_M * _SCALE[unit]
    far = np.isfinite(xyz) & (np.abs(xyz) > bound)
    if far.any():
        at, which, _ = (int(v) for v in np.argwhere(far)[0])
        raise FormatError(
            f"frame {at}, {lm.LANDMARKS[which]}: a coordinate more than {bound:g} {unit} from the "
            f"lab origin (accepted: coordinates within ±{bound:g} {unit}, "
            f"{K.LANDMARK_COORDINATE_MAX_M:g} m)"
        )
    # a marker without data in a frame (ezc3d reads it as NaN) is a gap there
    lost = ~np.isfinite(xyz).all(axis=2)
    frames = [
        {
            "landmarks": {
                n: None if lost[f, i] else xyz[f, i].tolist() for i, n in enumerate(lm.LANDMARKS)
            }
        }
        for f in range(xyz.shape[0])
    ]
    return frames, rate, unit


def read(
    path: str | Path,
    *,
    rate_hz: float | None = None,
    markers: Mapping[str, Any] | None = None,
    subject: Mapping[str, Any] | None = None,
    up: str | None = None,
    units: str | None = None,
    smoothing: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """A motion request from a JSON, CSV or C3D file (by extension, :func:`kind`).

    A JSON file is the request itself: the parts below are its own, and giving one it
    holds is a FormatError (the file and the caller would disagree), except ``rate_hz``
    for a file without one. A CSV file needs ``rate_hz``; ``subject`` (default male P50),
    ``up`` ("+z"), ``units`` ("m") and ``smoothing`` (the model's default) are for it. A
    C3D file needs ``markers`` (:func:`marker_map`) and gives its own rate and units:
    ``rate_hz`` or ``units`` other than the file's is a FormatError.
    """
    p = Path(path)
    what = kind(p)
    if what == "json":
        req: Any = textfile.read_json(p)
        if not isinstance(req, dict):
            raise FormatError(
                f"a JSON motion is an object (the body of POST /v1/motions), not "
                f"{type(req).__name__}"
            )
        given = {"subject": subject, "up": up, "units": units, "markers": markers,
                 "smoothing": smoothing}  # fmt: skip
        for name, value in given.items():
            if value is not None:
                raise FormatError(
                    f"{name} is for a CSV or C3D motion; a JSON motion gives its own "
                    "(subject, landmark_frame, smoothing)"
                )
        if rate_hz is not None:
            if "rate_hz" in req:
                raise FormatError(
                    f"the JSON motion gives its own rate_hz ({_json_text(req['rate_hz'])}); "
                    f"a second one ({rate_hz:g}) would replace it"
                )
            req["rate_hz"] = rate_hz
        return dict(req)
    subj = dict(subject if subject is not None else {"sex": "male", "percentile": 50.0})
    if what == "csv":
        if markers is not None:
            raise FormatError("a marker map is for a C3D file, not a CSV")
        if rate_hz is None:
            raise FormatError("a CSV motion needs its frame rate (rate_hz)")
        text = p.read_text(encoding=textfile.ENCODING)
        lab = {k: v for k, v in (("up", up), ("units", units)) if v is not None}
        return csv_request(text, rate_hz, subj, lab, smoothing)
    if markers is None:
        raise FormatError("a C3D motion needs a marker map (--markers MAP.json)")
    frames, rate, unit = c3d_frames(p, markers)
    if rate_hz is not None and rate_hz != rate:
        raise FormatError(
            f"the C3D file's point rate is {rate:g} Hz; a rate_hz of {rate_hz:g} would "
            "change its time base (a C3D file gives its own rate)"
        )
    if units is not None and units != unit:
        raise FormatError(
            f"the C3D file's point units are {unit}; units {units} would scale its "
            "coordinates (a C3D file gives its own units)"
        )
    return request(frames, rate, subj, {"up": up or "+z", "units": unit}, smoothing=smoothing)


def csv_request(
    text: str,
    rate_hz: float,
    subject: Mapping[str, Any],
    landmark_frame: Mapping[str, str] | None = None,
    smoothing: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """A motion request from a CSV text (one row per frame, as :func:`csv_frames` reads
    it); landmark columns are in ``landmark_frame`` (``up``, ``units``; default Z up,
    metres), which a CSV of posture angles does not take."""
    frame = dict(landmark_frame or {})
    frames, form = csv_frames(text, frame.get("units", "m"))
    if form == "posture" and frame:
        given = " and ".join(f"{k} {v}" for k, v in frame.items())
        raise FormatError(
            f"{given} {'applies' if len(frame) == 1 else 'apply'} to landmark columns; this "
            "CSV gives posture angles (leave it out)"
        )
    if form == "landmarks":
        frame = {"up": "+z", "units": "m", **frame}
    return request(
        frames, rate_hz, subject, frame if form == "landmarks" else None, smoothing=smoothing
    )
