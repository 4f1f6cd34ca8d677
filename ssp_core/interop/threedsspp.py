"""3DSSPP batch files -> this API's tasks (docs/3dsspp.md describes the mapping).

A batch file is whitespace-separated tokens: the first is ``3DSSPPBATCHFILE`` (a ``#``
may follow it), then records ``KEYWORD field … #``; a record may span lines and is
reported by the line of its keyword. A field in double quotes is text (it may hold
spaces, commas and ``#``): the ``DES`` record's task name, analyst, comments and company,
carried into every later task's note. The records set a state (units, subject, posture,
hand loads, support) that carries from frame to frame, as 3DSSPP keeps its model
between frames; ``FRM n`` starts frame n, and the records before the first ``FRM`` are
an unnumbered frame. A frame becomes one task when a posture is known at its end and
the frame itself held a record that changes the model (ANT, JOA, LOC, HAN, SUP); a
frame with a bad record, or an unknown command, becomes no task (the record's problem
says so). A ``DES`` whose units code cannot be read leaves the units unknown: no length,
mass or force is read in them (their frames give no task) until a ``DES`` sets them.

:func:`parse` is pure: text in, (tasks as JSON dicts, notes per task, problems) out.
Every task it returns has passed :meth:`ssp_core.task.Task.from_dict`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any, NamedTuple, TypedDict

import numpy as np

from .. import landmarks as lm
from ..data import constants as K
from ..errors import FormatError, InvalidInput
from ..posture import LEFT, RIGHT, limb_direction, trunk_axes
from ..task import Task
from .tables import decimal

MAGIC = "3DSSPPBATCHFILE"


class NotABatchFile(FormatError):
    """The text does not start with the token 3DSSPPBATCHFILE."""


class Problem(TypedDict):
    """One record that could not be used: its line (1-based), keyword and what is wrong."""

    line: int
    command: str
    message: str


class Note(TypedDict, total=False):
    """What the import of one task should tell its reader."""

    frame: int | None
    line: int
    source: str
    messages: list[str]
    not_used: dict[str, float]
    landmarks: dict[str, list[float]]
    landmark_frame: dict[str, str]
    description: dict[str, str]
    text: list[str]


class Imported(NamedTuple):
    tasks: list[dict[str, Any]]
    notes: list[Note]
    problems: list[Problem]


# -- the file's units -----------------------------------------------------------------------
@dataclass(frozen=True)
class Units:
    name: str
    length_m: float  # metres per length unit of the file
    mass_kg: float
    force_n: float
    words: str


ENGLISH = Units("english", K.M_PER_IN, K.KG_PER_LB, K.N_PER_LBF, "English (in, lb)")
METRIC = Units("metric", K.M_PER_CM, 1.0, 1.0, "metric (cm, kg, N)")
_UNITS = {0: ENGLISH, 1: METRIC}

# ANT percentile codes
_PERCENTILES = {0: 95.0, 1: 50.0, 2: 5.0}
_SEXES = {0: "male", 1: "female"}
# SUP feet support
_SUPPORTS = {0: "both", 1: "left", 2: "right"}

# -- JOA: the 42 angles ---------------------------------------------------------------------
_SIDE_FIELDS = (
    "hand_horizontal", "hand_vertical", "hand_rotation",
    "forearm_horizontal", "forearm_vertical",
    "upper_arm_horizontal", "upper_arm_vertical",
    "clavicle_horizontal", "clavicle_vertical",
    "upper_leg_horizontal", "upper_leg_vertical",
    "lower_leg_horizontal", "lower_leg_vertical",
    "foot_horizontal", "foot_vertical",
)  # fmt: skip
JOA_FIELDS: tuple[str, ...] = (
    *(f"left_{f}" for f in _SIDE_FIELDS),
    *(f"right_{f}" for f in _SIDE_FIELDS),
    "head_flexion",
    "upper_neck_flexion", "upper_neck_axial_rotation", "upper_neck_lateral_bending",
    "lower_neck_flexion", "lower_neck_axial_rotation", "lower_neck_lateral_bending",
    "trunk_flexion", "trunk_axial_rotation", "trunk_lateral_bending",
    "pelvis_rotation", "pelvis_lateral_bending",
)  # fmt: skip
JOA = {name: k for k, name in enumerate(JOA_FIELDS)}
_USED_PREFIXES = ("forearm", "upper_arm", "upper_leg", "lower_leg")
JOA_NOT_USED: tuple[str, ...] = tuple(
    f
    for f in JOA_FIELDS
    if not (f.startswith("trunk_") or any(f.split("_", 1)[1].startswith(p) for p in _USED_PREFIXES))
)

# -- LOC: the 39 landmarks, 1-based as 3DSSPP numbers them ---------------------------------
#: 3DSSPP's number of each of this model's 12 joint centres. The left arm's seven are
#: 12-18 (12 shoulder, 14 elbow, 17 grip centre), the right arm's 19-25 in the same order
#: (19 shoulder, 21 elbow, 24 grip centre); the left leg's seven 26-32 (26 hip, 27 knee,
#: 29 ankle) and the right leg's 33-39 in the same order (33 hip, 34 knee, 36 ankle).
LOC_INDEX: dict[str, int] = {
    "left_shoulder": 12, "left_elbow": 14, "left_hand": 17,
    "right_shoulder": 19, "right_elbow": 21, "right_hand": 24,
    "left_hip": 26, "left_knee": 27, "left_ankle": 29,
    "right_hip": 33, "right_knee": 34, "right_ankle": 36,
}  # fmt: skip
LOC_COUNT = 39
_LOC_TAKE = np.array([LOC_INDEX[name] - 1 for name in lm.LANDMARKS])

# the records and how many numeric fields each takes (None: any number of any tokens)
_FIELDS: dict[str, tuple[int, ...] | None] = {
    "DES": None,  # the units code, checked by the record itself
    "ANT": (2, 4),
    "JOA": (len(JOA_FIELDS),),
    "HAN": (6,),
    "LOC": (3 * LOC_COUNT,),
    "SUP": None,
    "AUT": None,
    "FRM": None,
    "COM": None,
    "PAU": None,
    "EXP": None,
}
_IGNORED = ("COM", "PAU", "EXP")
_MODEL_RECORDS = ("ANT", "JOA", "LOC", "HAN", "SUP")
#: records whose state a later frame would inherit (the posture is per frame: JOA, LOC)
_STATE_RECORDS = ("ANT", "HAN", "SUP")
#: a quoted text field (its quotes stripped: group 1), a "#", or a plain token; a quote
#: left open runs to the end of its line
_TOKEN = re.compile(r'"([^"]*)"?|#|[^\s#"]+')
#: the line ends of a batch file: CR LF, LF or a lone CR, and nothing else (str.splitlines
#: also ends a line at a form feed, U+0085, U+2028, …, which a quoted text may hold and
#: which would shift every later line number)
_LINE_END = re.compile(r"\r\n|\r|\n")
#: the DES record's text fields, in order (3DSSPP's task description)
DES_TEXT_FIELDS = ("task_name", "analyst", "comments", "company")

# the unit-length geometry a JOA posture is drawn with to go through §13: any sizes do
# (angles depend only on directions) as long as every segment is far over the 2 cm
# separation §13 needs
_HALF_HIPS_M, _TRUNK_M, _HALF_SHOULDERS_M, _LIMB_M = 0.1, 0.5, 0.2, 0.4
# what each derived landmark's error means in a JOA record (1-based field numbers)
_JOA_WORDS = {
    "right_shoulder": "the trunk (fields 38-40)",
    "right_elbow": "the right upper arm (fields 21-22)",
    "right_hand": "the right forearm (fields 19-20)",
    "right_knee": "the right upper leg (fields 25-26)",
    "right_ankle": "the right lower leg (fields 27-28)",
    "left_elbow": "the left upper arm (fields 6-7)",
    "left_hand": "the left forearm (fields 4-5)",
    "left_knee": "the left upper leg (fields 10-11)",
    "left_ankle": "the left lower leg (fields 12-13)",
}


@dataclass
class _Record:
    line: int
    command: str
    fields: list[str]
    texts: list[str] = field(default_factory=list)  # the quoted fields, in order


@dataclass
class _Frame:
    number: int | None
    line: int
    changed: bool = False
    bad: bool = False


@dataclass
class _State:
    units: Units | None = None
    units_unknown_line: int = 0  # the line of a DES whose units code could not be read
    description: dict[str, str] = field(default_factory=dict)  # DES's text fields
    texts: dict[str, list[str]] = field(default_factory=dict)  # other records' text, by command
    subject: dict[str, Any] | None = None
    subject_line: int = 0
    posture: dict[str, Any] | None = None
    posture_line: int = 0
    posture_note: Note = field(default_factory=lambda: Note())
    hand_loads: dict[str, Any] | None = None
    hand_line: int = 0
    support: str | None = None
    support_line: int = 0
    messages: dict[str, str] = field(default_factory=dict)  # standing notes by topic
    # ANT, HAN, SUP records that could not be read, by command -> line: until the same
    # command is read again, no frame is analysed with a subject, loads or support guessed
    unread: dict[str, int] = field(default_factory=dict)
    task_name: str | None = None  # DES's first quoted text: each later task's name


def records(text: str) -> tuple[list[_Record], list[Problem]]:
    """The records of a batch file; NotABatchFile if its first token is not the magic."""
    tokens: list[tuple[int, str, bool]] = []  # (line, token, quoted)
    for n, text_line in enumerate(_LINE_END.split(text), start=1):
        # "#" is a token of its own wherever it stands: it ends a record even when
        # written against a field ("90#", "3DSSPPBATCHFILE#"); inside quotes it is text
        for m in _TOKEN.finditer(text_line):
            quoted = m.group(1) is not None
            tokens.append((n, m.group(1) if quoted else m.group(), quoted))
    if not tokens or tokens[0][2] or tokens[0][1].upper() != MAGIC:
        first = tokens[0][1][:40] if tokens else "(nothing)"
        raise NotABatchFile(f"a 3DSSPP batch file starts with {MAGIC}; this one with {first!r}")
    k = 1
    if k < len(tokens) and tokens[k][1] == "#" and not tokens[k][2]:
        k += 1
    out: list[_Record] = []
    problems: list[Problem] = []
    current: _Record | None = None
    for line, tok, quoted in tokens[k:]:
        if current is None:
            if tok == "#" and not quoted:
                continue  # an empty record
            current = _Record(line, tok.upper(), [])
        elif quoted:
            current.texts.append(tok)
        elif tok == "#":
            out.append(current)
            current = None
        else:
            current.fields.append(tok)
    if current is not None:
        problems.append(
            {
                "line": current.line,
                "command": current.command,
                "message": "the record has no closing # before the end of the file; ignored",
            }
        )
    return out, problems


def _numbers(rec: _Record) -> list[float]:
    out = []
    for k, tok in enumerate(rec.fields, start=1):
        # a plain ASCII decimal: float() would also read "1_0" as 10 and "\uff11" as 1
        number = decimal(tok)
        if number is None:
            raise FormatError(f"field {k} is {tok[:20]!r}, not a number")
        v = float(number)
        if not math.isfinite(v):
            raise FormatError(f"field {k} is {tok[:20]!r}, not a finite number")
        out.append(v)
    return out


def _code(v: float, table: dict[int, Any], what: str) -> Any:
    if v != int(v) or int(v) not in table:
        raise FormatError(f"{what} is {v:g}; accepted: {', '.join(map(str, table))}")
    return table[int(v)]


def _wrap_deg(a: float) -> float:
    """An azimuth (deg) into (-180, 180]."""
    r = math.fmod(a, 360.0)
    if r > 180.0:
        r -= 360.0
    elif r <= -180.0:
        r += 360.0
    return r


def joa_landmarks(angles: np.ndarray) -> np.ndarray:
    """JOA angles (n, 42), degrees -> 12 joint centres (n, 12, 3), metres, Z up.

    Each used segment's angles are a direction (vertical = elevation of the proximal ->
    distal vector, horizontal = azimuth from that side's lateral direction toward forward:
    (side cos V cos H, cos V sin H, sin V)); the trunk's are this model's trunk angles.
    The centres are those directions drawn at fixed lengths from hips on the X axis, so
    that :func:`ssp_core.landmarks.derive_posture` gives this model's angles (§13).
    """
    a = np.radians(np.asarray(angles, dtype=float))
    n = a.shape[0]
    sin, cos = np.sin(a), np.cos(a)
    f, r, b = JOA["trunk_flexion"], JOA["trunk_axial_rotation"], JOA["trunk_lateral_bending"]
    t, line = trunk_axes(sin[:, [f, b, r]], cos[:, [f, b, r]])
    p = np.zeros((n, len(lm.LANDMARKS), 3))
    L = lm.LANDMARK
    centre = _TRUNK_M * t
    for side, sign in (("right", RIGHT), ("left", LEFT)):
        hip = np.array([sign * _HALF_HIPS_M, 0.0, 0.0])
        p[:, L[f"{side}_hip"]] = hip
        p[:, L[f"{side}_shoulder"]] = centre + sign * _HALF_SHOULDERS_M * line
        prev = p[:, L[f"{side}_shoulder"]]
        for seg, joint in (("upper_arm", "elbow"), ("forearm", "hand"), (None, None)):
            if seg is None:
                break
            h, v = JOA[f"{side}_{seg}_horizontal"], JOA[f"{side}_{seg}_vertical"]
            u = limb_direction(sin[:, v], cos[:, v], sin[:, h], cos[:, h], sign)
            prev = p[:, L[f"{side}_{joint}"]] = prev + _LIMB_M * u
        prev = p[:, L[f"{side}_hip"]]
        for seg, joint in (("upper_leg", "knee"), ("lower_leg", "ankle")):
            h, v = JOA[f"{side}_{seg}_horizontal"], JOA[f"{side}_{seg}_vertical"]
            u = limb_direction(sin[:, v], cos[:, v], sin[:, h], cos[:, h], sign)
            prev = p[:, L[f"{side}_{joint}"]] = prev + _LIMB_M * u
    return p


def loc_landmarks(values: np.ndarray, units: Units) -> np.ndarray:
    """LOC values (n, 117) in the file's length unit -> the 12 joint centres (n, 12, 3), m."""
    pts = np.asarray(values, dtype=float).reshape(-1, LOC_COUNT, 3) * units.length_m
    return pts[:, _LOC_TAKE]


def _posture(points: np.ndarray, words: dict[str, str] | None) -> dict[str, Any]:
    d = lm.derive_posture(points[None], "+z", "m")
    err = d.errors[0]
    if err is not None:
        name = err.pointer.rsplit("/", 1)[-1]
        where = (
            words.get(name, name) if words is not None else f"landmark {LOC_INDEX[name]} ({name})"
        )
        raise FormatError(f"{where}: {err.message} (accepted: {err.accepted})")
    return d.posture(0)


class _Reader:
    def __init__(self) -> None:
        self.state = _State()
        self.tasks: list[dict[str, Any]] = []
        self.notes: list[Note] = []
        self.problems: list[Problem] = []
        self.frame = _Frame(None, 1)

    def problem(self, rec: _Record | None, line: int, command: str, message: str) -> None:
        self.problems.append({"line": line, "command": command, "message": message})

    @property
    def units(self) -> Units:
        if self.state.units_unknown_line:
            raise ValueError(
                f"the units are unknown (the DES record on line {self.state.units_unknown_line} "
                "has no readable units code), so its lengths, masses and forces are not read"
            )
        if self.state.units is None:
            self.state.units = ENGLISH
            self.state.messages["units"] = (
                "no DES record before the first measure: English units (in, lb) assumed, "
                "as 3DSSPP does"
            )
        return self.state.units

    # -- records ---------------------------------------------------------------------------
    def des(self, rec: _Record, v: list[float]) -> None:
        # the text first: the description stands even when the units code is bad
        names = (*DES_TEXT_FIELDS, *(f"text_{k}" for k in range(5, len(rec.texts) + 1)))
        self.state.description = {k: t for k, t in zip(names, rec.texts, strict=False)}
        self._task_name(rec)
        self.state.messages.pop("units", None)
        try:
            if len(v) != 1:
                raise ValueError(f"has {len(v)} numeric fields; DES takes 1 (the units code)")
            units = _code(v[0], _UNITS, "the units code")
        except ValueError:
            self.state.units_unknown_line = rec.line
            raise
        self.state.units, self.state.units_unknown_line = units, 0

    def _task_name(self, rec: _Record) -> None:
        """DES's first quoted text (3DSSPP's task name) names the tasks from here on."""
        if not rec.texts:
            return
        name = rec.texts[0].strip()
        if len(name) > K.TASK_NAME_MAX_LENGTH:
            self.problem(rec, rec.line, "DES", f"the task name has {len(name)} characters, "
                         f"over {K.TASK_NAME_MAX_LENGTH}; not used")  # fmt: skip
        else:
            self.state.task_name = name or None

    def ant(self, rec: _Record, v: list[float]) -> None:
        sex = _code(v[0], _SEXES, "the sex code")
        code = v[1]
        self.state.messages.pop("ant", None)
        if code == 3:
            if len(v) != 4:
                raise FormatError("percentile code 3 (data entry) needs height and weight")
            u = self.units
            self.state.subject = {
                "sex": sex,
                "stature_m": v[2] * u.length_m,
                "mass_kg": v[3] * u.mass_kg,
            }
        else:
            pct = _code(code, _PERCENTILES, "the percentile code")
            self.state.subject = {"sex": sex, "percentile": pct}
            if len(v) == 4:  # 3DSSPP too reads them only for code 3 (data entry)
                self.state.messages["ant"] = (
                    f"ANT on line {rec.line}: percentile code {code:g} is the {pct:g}th "
                    f"percentile; the height {v[2]:g} and weight {v[3]:g} given with it are "
                    "not used (only code 3, data entry, uses them)"
                )
        self.state.subject_line = rec.line

    def joa(self, rec: _Record, v: list[float]) -> None:
        posture = _posture(joa_landmarks(np.array([v]))[0], _JOA_WORDS)
        # the file's angles are integers: the round trip through §13 gives them back to
        # ~1e-14 deg, and rounding at 1e-9 deg returns them exactly
        posture = lm.posture_dict(np.round(lm.posture_row(posture), 9) + 0.0)
        self.state.posture = posture
        self.state.posture_line = rec.line
        self.state.posture_note = {
            "source": "JOA",
            "not_used": {f"{name}_deg": v[JOA[name]] for name in JOA_NOT_USED},
        }

    def loc(self, rec: _Record, v: list[float]) -> None:
        units = self.units
        points = loc_landmarks(np.array([v]), units)[0]
        posture = _posture(points, None)
        self.state.posture = posture
        self.state.posture_line = rec.line
        self.state.posture_note = {
            "source": "LOC",
            # the joint centres the posture was derived from (docs/model.md §13), for a
            # task that gives landmarks instead of angles
            "landmarks": {name: points[k].tolist() for k, name in enumerate(lm.LANDMARKS)},
            "landmark_frame": {"up": "+z", "units": "m"},
            "messages": [
                f"the other {LOC_COUNT - len(LOC_INDEX)} LOC landmarks (head, neck, "
                "wrists, hands' ends, feet, …) are not used"
            ],
        }

    def han(self, rec: _Record, v: list[float]) -> None:
        u = self.units
        loads: dict[str, Any] = {}
        for side, (mag, vert, hor) in (("left", v[0:3]), ("right", v[3:6])):
            loads[side] = {
                "magnitude_n": mag * u.force_n,
                "vertical_deg": vert,
                "horizontal_deg": _wrap_deg(hor),
            }
        self.state.hand_loads = loads
        self.state.hand_line = rec.line

    def sup(self, rec: _Record, v: list[float]) -> None:
        if not v:
            raise FormatError("SUP needs the feet support code (0 both, 1 left, 2 right)")
        self.state.support = _code(v[0], _SUPPORTS, "the feet support code")
        self.state.support_line = rec.line
        if len(v) > 1 and v[1] == 1:
            self.state.messages["seated"] = (
                "SUP position 1 (seated): this model has no seat; analysed standing on "
                "the feet given"
            )
        else:
            self.state.messages.pop("seated", None)
        if len(v) > 2:
            self.state.messages["sup"] = f"SUP fields 3-{len(v)} (seat and back rest) are not used"

    def aut(self, rec: _Record, v: list[float]) -> None:
        if v and v[0] != 0:
            self.state.messages["aut"] = (
                "AUT: 3DSSPP's automatic posture prediction is not done; the posture is "
                "the JOA or LOC record's"
            )
        else:
            self.state.messages.pop("aut", None)

    # -- frames ----------------------------------------------------------------------------
    def end_frame(self) -> None:
        fr, st = self.frame, self.state
        if fr.bad or not fr.changed:
            return
        if st.unread:
            cmd, line = min(st.unread.items(), key=lambda kv: kv[1])
            what = "frame" if fr.number is None else f"frame {fr.number}"
            self.problem(
                None,
                fr.line,
                cmd,
                f"{what}: the {cmd} record on line {line} could not be read, so this "
                "frame's model is unknown; no task",
            )
            return
        if st.posture is None:
            if fr.number is not None:
                self.problem(
                    None,
                    fr.line,
                    "FRM",
                    f"frame {fr.number} has no posture (no JOA or LOC record so far); no task",
                )
            return
        task: dict[str, Any] = {"subject": st.subject or {"sex": "male", "percentile": 50.0}}
        if st.task_name is not None:
            task["name"] = st.task_name
        note_landmarks = st.posture_note.get("landmarks")
        if note_landmarks is not None:
            # a LOC frame is joint centres: the task gives them, and the analysis derives
            # (and reports) the posture and the landmark fit itself
            task["landmarks"] = note_landmarks
            task["landmark_frame"] = st.posture_note["landmark_frame"]
        else:
            task["posture"] = st.posture
        if st.hand_loads is not None:
            task["hand_loads"] = st.hand_loads
        if st.support is not None:
            task["options"] = {"support": st.support}
        try:
            Task.from_dict(task)
        except InvalidInput as exc:
            for e in exc.errors:
                line, cmd = self._source(e["pointer"])
                where = "" if fr.number is None else f"frame {fr.number}: "
                self.problem(
                    None,
                    line,
                    cmd,
                    f"{where}{e['pointer']} {e['message']} (accepted: {e['accepted']}); no task",
                )
            return
        messages = list(st.messages.values())
        if st.subject is None:
            messages.append("no ANT record: the 50th percentile male")
        note: Note = {
            "frame": fr.number,
            "line": st.posture_line,
            **st.posture_note,  # type: ignore[typeddict-item]
        }
        note["messages"] = [*messages, *st.posture_note.get("messages", [])]
        if st.description:
            note["description"] = dict(st.description)
        texts = [f"{cmd}: {t}" for cmd, ts in st.texts.items() for t in ts]
        if texts:
            note["text"] = texts
        self.tasks.append(task)
        self.notes.append(note)

    def _source(self, pointer: str) -> tuple[int, str]:
        st = self.state
        if pointer.startswith("/hand_loads"):
            return st.hand_line, "HAN"
        if pointer.startswith("/subject"):
            return st.subject_line, "ANT"
        if pointer.startswith("/options"):
            return st.support_line, "SUP"
        return st.posture_line, str(st.posture_note.get("source", "JOA"))

    def read(self, recs: list[_Record]) -> None:
        handlers = {
            "DES": self.des, "ANT": self.ant, "JOA": self.joa, "LOC": self.loc,
            "HAN": self.han, "SUP": self.sup, "AUT": self.aut,
        }  # fmt: skip
        for rec in recs:
            cmd = rec.command
            if cmd not in _FIELDS:
                # a typo of a model record (HAM for HAN) would leave a load or a posture
                # silently missing: the frame gives no task
                where = "this frame" if self.frame.number is None else f"frame {self.frame.number}"
                self.frame.bad = True
                self.problem(
                    rec, rec.line, cmd, f"unknown command {cmd[:20]!r}; no task for {where}"
                )
                continue
            if cmd in _IGNORED:
                continue
            if rec.texts and cmd not in ("DES", "FRM"):
                self.state.texts[cmd] = list(rec.texts)
            if cmd == "FRM":
                self.end_frame()
                number = None
                if rec.fields:
                    value = decimal(rec.fields[0])
                    if isinstance(value, int):
                        number = value
                    else:
                        self.problem(
                            rec,
                            rec.line,
                            cmd,
                            f"the frame number is {rec.fields[0][:20]!r}, not an integer",
                        )
                self.frame = _Frame(number, rec.line)
                continue
            counts = _FIELDS[cmd]
            try:
                values = _numbers(rec)
                if counts is not None and len(values) not in counts:
                    want = " or ".join(map(str, counts))
                    raise FormatError(f"has {len(values)} fields; {cmd} takes {want}")
                handlers[cmd](rec, values)
            except ValueError as exc:
                where = "this frame" if self.frame.number is None else f"frame {self.frame.number}"
                consequence = (
                    "; ignored"
                    if cmd == "AUT"
                    else "; the measures after it are not read until a DES sets the units"
                    if cmd == "DES"
                    else f"; no task for {where}"
                )
                if cmd in _MODEL_RECORDS:
                    self.frame.bad = True
                if cmd in _STATE_RECORDS:
                    self.state.unread[cmd] = rec.line
                if cmd == "DES":  # never guess the units: none until a DES is read
                    self.state.units, self.state.units_unknown_line = None, rec.line
                    self.state.messages.pop("units", None)
                self.problem(rec, rec.line, cmd, f"{exc}{consequence}")
                continue
            self.state.unread.pop(cmd, None)
            if cmd in _MODEL_RECORDS:
                self.frame.changed = True
        self.end_frame()


def parse(text: str) -> Imported:
    """A batch file's text -> its tasks (JSON dicts, each valid), a note per task, problems.

    Raises :class:`NotABatchFile` when the first token is not ``3DSSPPBATCHFILE``.
    """
    recs, problems = records(text)
    reader = _Reader()
    reader.problems.extend(problems)
    reader.read(recs)
    reader.problems.sort(key=lambda p: p["line"])
    return Imported(reader.tasks, reader.notes, reader.problems)
