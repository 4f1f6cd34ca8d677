"""3DSSPP batch files -> tasks (ssp_core.interop.threedsspp) and POST /v1/imports/3dsspp."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ssp_core
from ssp_core import landmarks as lm
from ssp_core.data import constants as K
from ssp_core.interop import columns, threedsspp

# the README's lifting posture: arms (V, H) = upper arm (-60, 69), forearm (-45, 104);
# 3DSSPP's legs are directions: thigh 45 deg below the horizontal, forward (135 in this
# model), shank straight down (90)
SIDE = "0 0 0  104 -45  69 -60  0 0  90 -45  90 -90  0 0"
JOA = f"JOA {SIDE}\n    {SIDE}\n    5 1 2 3 4 5 6  48 0 0  7 8 #"

FILE = f"""3DSSPPBATCHFILE #
COM English units, two frames, then metric #
DES 0 #
ANT 1 3 65 150 #
FRM 1 #
{JOA}
HAN 10 -90 90 10 -90 90 #
SUP 0 1 #
FRM 2 #
HAN 20 -90 90 20 -90 90 #
AUT 1 #
PAU #
EXP #
FRM 3 #
DES 1 #
ANT 0 0 #
HAN 100 -90 90 50 -90 90 #
FRM 4 #
JOA 1 2 3 #
HAN 1 2 #
FRM 5 #
BOGUS 1 2 #
ANT 0 7 #
"""


def test_each_command_gives_the_tasks_and_problems_it_should() -> None:
    r = threedsspp.parse(FILE)
    assert [n["frame"] for n in r.notes] == [1, 2, 3]
    t1, t2, t3 = r.tasks
    # English: height in, weight lb
    assert t1["subject"] == {
        "sex": "female",
        "stature_m": pytest.approx(65 * 0.0254),
        "mass_kg": pytest.approx(150 * 0.45359237),
    }
    assert t1["hand_loads"]["left"]["magnitude_n"] == pytest.approx(10 * 4.4482216152605)
    assert t1["posture"]["trunk"] == {
        "flexion_deg": 48.0,
        "lateral_bend_deg": 0.0,
        "axial_rotation_deg": 0.0,
    }
    right = t1["posture"]["right"]
    assert right["upper_arm"] == {"vertical_deg": -60.0, "horizontal_deg": 69.0}
    assert right["forearm"] == {"vertical_deg": -45.0, "horizontal_deg": 104.0}
    assert right["upper_leg_deg"] == 135.0 and right["lower_leg_deg"] == 90.0
    assert t1["options"] == {"support": "both"}
    assert any("seated" in m for m in r.notes[0]["messages"])
    # the state carries into frame 2: new loads only; AUT is noted
    assert t2["posture"] == t1["posture"] and t2["subject"] == t1["subject"]
    assert t2["hand_loads"]["right"]["magnitude_n"] == pytest.approx(20 * 4.4482216152605)
    assert any("AUT" in m for m in r.notes[1]["messages"])
    # metric: N as given, percentile code 0 = 95th
    assert t3["subject"] == {"sex": "male", "percentile": 95.0}
    assert t3["hand_loads"]["right"]["magnitude_n"] == 50.0
    # the angles this model does not use are listed, with their values
    not_used = r.notes[0]["not_used"]
    assert not_used["head_flexion_deg"] == 5 and not_used["pelvis_lateral_bending_deg"] == 8
    assert "left_clavicle_vertical_deg" in not_used and "trunk_flexion_deg" not in not_used
    assert "right_upper_arm_vertical_deg" not in not_used
    # bad lines: numbered, frames 4 and 5 give no task
    lines = FILE.splitlines()
    by_line = {(p["line"], p["command"]): p["message"] for p in r.problems}
    assert set(by_line) == {
        (lines.index("JOA 1 2 3 #") + 1, "JOA"),
        (lines.index("HAN 1 2 #") + 1, "HAN"),
        (lines.index("BOGUS 1 2 #") + 1, "BOGUS"),
        (lines.index("ANT 0 7 #") + 1, "ANT"),
    }
    assert "has 3 fields; JOA takes 42" in by_line[(lines.index("JOA 1 2 3 #") + 1, "JOA")]
    for t in r.tasks:
        ssp_core.Task.from_dict(t)  # every task is valid


def test_a_file_that_is_not_a_batch_file() -> None:
    with pytest.raises(threedsspp.NotABatchFile):
        threedsspp.parse("JOA 1 2 3 #")
    with pytest.raises(threedsspp.NotABatchFile):
        threedsspp.parse("")


def test_the_right_side_and_the_trunk_map_to_this_model() -> None:
    # a twisted, bent trunk and asymmetric arms: the task's posture analyses to the same
    # joint centres as the directions the file describes
    left = "0 0 0  30 10  0 -90  0 0  90 -90  90 -90  0 0"
    right = "0 0 0  -20 -30  45 0  0 0  120 -60  -90 -80  0 0"
    text = f"3DSSPPBATCHFILE # DES 1 # ANT 0 1 # JOA {left} {right} 0 0 0 0 0 0 0 80 20 10 0 0 #"
    r = threedsspp.parse(text)
    assert not r.problems, r.problems
    p = r.tasks[0]["posture"]
    assert p["trunk"] == {"flexion_deg": 80.0, "lateral_bend_deg": 10.0, "axial_rotation_deg": 20.0}
    assert p["left"]["forearm"] == {"vertical_deg": 10.0, "horizontal_deg": 30.0}
    assert p["left"]["upper_arm"]["vertical_deg"] == -90.0
    assert p["right"]["upper_arm"] == {"vertical_deg": 0.0, "horizontal_deg": 45.0}
    assert p["right"]["forearm"] == {"vertical_deg": -30.0, "horizontal_deg": -20.0}
    # the thigh (H 120, V -60): its knee->hip vector's sagittal angle
    e, a = math.radians(-60), math.radians(120)
    assert p["right"]["upper_leg_deg"] == pytest.approx(
        math.degrees(math.atan2(-math.sin(e), -math.cos(e) * math.sin(a))), abs=1e-9
    )
    # the shank pointing down and back (H -90, V -80): the ankle->knee vector leans forward
    assert p["right"]["lower_leg_deg"] == pytest.approx(80.0, abs=1e-9)


def test_a_loc_frame_gives_the_posture_of_its_joint_centres() -> None:
    # the model's own joint centres for a posture, written as 3DSSPP LOC landmarks (cm)
    task = threedsspp.parse(f"3DSSPPBATCHFILE # DES 1 # {JOA}").tasks[0]
    bodies = ssp_core.anthropometry.from_percentile("male", np.array([50.0]))
    pts_m = lm.landmarks_of_posture(
        ssp_core.anthropometry.Bodies(*bodies), lm.posture_row(task["posture"])[None]
    )[0]
    loc = np.zeros((threedsspp.LOC_COUNT, 3))
    for k, name in enumerate(lm.LANDMARKS):
        loc[threedsspp.LOC_INDEX[name] - 1] = pts_m[k] * 100.0
    values = " ".join(f"{v:.10f}" for v in loc.ravel())
    r = threedsspp.parse(
        f"3DSSPPBATCHFILE # DES 1 # ANT 0 1 # LOC {values} # HAN 0 -90 0 0 -90 0 #"
    )
    assert not r.problems, r.problems
    loc_task = r.tasks[0]
    if "landmarks" in loc_task:  # tasks that take joint centres carry them
        assert loc_task["landmark_frame"] == {"up": "+z", "units": "m"}
        got = lm.derive_posture(
            np.array([[loc_task["landmarks"][n] for n in lm.LANDMARKS]])
        ).angles_deg[0]
    else:
        got = lm.posture_row(loc_task["posture"])
    np.testing.assert_allclose(got, lm.posture_row(task["posture"]), atol=1e-6)
    note = r.notes[0]
    assert note["source"] == "LOC" and note["landmark_frame"] == {"up": "+z", "units": "m"}
    np.testing.assert_allclose(note["landmarks"]["right_knee"], pts_m[lm.LANDMARK["right_knee"]])
    # a LOC record with a knee on its hip: the problem names 3DSSPP's landmark number
    loc[threedsspp.LOC_INDEX["right_knee"] - 1] = loc[threedsspp.LOC_INDEX["right_hip"] - 1]
    bad = " ".join(f"{v:.6f}" for v in loc.ravel())
    r = threedsspp.parse(f"3DSSPPBATCHFILE # DES 1 # LOC {bad} #")
    assert not r.tasks and "landmark 34" in r.problems[0]["message"]


def test_angles_out_of_this_models_range_are_problems_on_their_line() -> None:
    bad = JOA.replace("48 0 0", "48 0 75")  # lateral bend 75 > 60
    r = threedsspp.parse(f"3DSSPPBATCHFILE #\nDES 1 #\n{bad}")
    assert not r.tasks
    assert r.problems[0]["line"] == 3 and r.problems[0]["command"] == "JOA"


# -- HTTP ------------------------------------------------------------------------------------
def test_import_over_http(client) -> None:  # type: ignore[no-untyped-def]
    headers = {"content-type": "text/plain; charset=utf-8"}
    r = client.post("/v1/imports/3dsspp", content=FILE, headers=headers)
    assert r.status_code == 200
    body = r.json()
    assert len(body["tasks"]) == len(body["notes"]) == 3 and len(body["problems"]) == 4
    assert "items" not in body
    r = client.post("/v1/imports/3dsspp?analyze=true", content=FILE, headers=headers)
    items = r.json()["items"]
    direct = client.post("/v1/analyses:batch", json={"items": body["tasks"]}).json()["items"]
    assert items == direct
    # CSV, English units
    r = client.post(
        "/v1/imports/3dsspp?units=english", content=FILE, headers={**headers, "accept": "text/csv"}
    )
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv")
    rows = list(csv.DictReader(io.StringIO(r.text)))
    assert len(rows) == 3
    l5 = direct[0]["result"]["low_back"]["l5s1"]["compression_n"]
    assert float(rows[0]["l5s1_compression_lb"]) == pytest.approx(l5 / K.N_PER_LBF, rel=1e-12)


def test_import_problems_over_http(client, problem) -> None:  # type: ignore[no-untyped-def]
    r = client.post("/v1/imports/3dsspp", content="JOA 1 #", headers={"content-type": "text/plain"})
    assert r.status_code == 422 and r.json()["type"] == "urn:ssp:problem:not-a-batch-file"
    assert r.headers["content-type"].startswith("application/problem+json")
    r = client.post("/v1/imports/3dsspp", json={"a": 1})
    assert r.status_code == 415
    r = client.post(
        "/v1/imports/3dsspp",
        content=b"3DSSPPBATCHFILE \xff",
        headers={"content-type": "text/plain"},
    )
    assert r.status_code == 400


def test_batch_csv_round_trip(client) -> None:  # type: ignore[no-untyped-def]
    tasks = threedsspp.parse(FILE).tasks
    items = [*tasks, {"subject": {"sex": "robot", "percentile": 50}}]
    r = client.post("/v1/analyses:batch", json={"items": items}, headers={"accept": "text/csv"})
    assert r.status_code == 200
    rows = list(csv.DictReader(io.StringIO(r.text)))
    assert [int(x["index"]) for x in rows] == [0, 1, 2, 3]
    assert list(rows[0]) == columns.header()
    assert "/subject/sex" in rows[3]["error"] and rows[3]["l5s1_compression_n"] == ""
    js = client.post("/v1/analyses:batch", json={"items": items}).json()["items"]
    for row, item in zip(rows[:3], js, strict=False):
        res = item["result"]
        assert row["error"] == ""
        assert float(row["l5s1_compression_n"]) == res["low_back"]["l5s1"]["compression_n"]
        assert row["balance"] == res["balance"]["status"]
        assert row["summary_status"] == res["summary"]["status"]
        assert float(row["left_load_share_pct"]) == pytest.approx(
            100 * res["balance"]["load_share"]["left"], abs=1e-12
        )
        assert float(row["friction_required"]) == res["balance"]["friction_required"]
        knee = [res["strength"][j]["percent_capable"] for j in ("right_knee", "left_knee")]
        assert float(row["knee_min_percent_capable"]) == min(knee)
    english = client.post(
        "/v1/analyses:batch?units=english", json={"items": items}, headers={"accept": "text/csv"}
    ).text
    erow = next(csv.DictReader(io.StringIO(english)))
    assert float(erow["stature_in"]) == pytest.approx(float(rows[0]["stature_m"]) / 0.0254)


# --- files as 3DSSPP users write them: quoted text, metric, typos ------------------------

#: a metric batch file with its description in quotes (spaces, commas, a "#")
METRIC = f"""3DSSPPBATCHFILE #
DES 1 "Box lift, pallet #2" "J. Smith, CPE" "two hands, from the floor" "ACME Tools Ltd" #
ANT 0 3 175 80 #
FRM 1 #
{JOA}
HAN 98.1 -90 90 98.1 -90 90 #
FRM 2 #
ANT 1 1 #
HAN 49 -90 90 49 -90 90 #
"""


def test_a_metric_file_with_quoted_text_is_read_in_its_units() -> None:
    r = threedsspp.parse(METRIC)
    assert r.problems == []
    t1, t2 = r.tasks
    assert t1["subject"] == {"sex": "male", "stature_m": pytest.approx(1.75), "mass_kg": 80.0}
    assert t1["hand_loads"]["right"]["magnitude_n"] == 98.1  # N, not lb
    assert t2["subject"] == {"sex": "female", "percentile": 50.0}
    assert t2["hand_loads"]["left"]["magnitude_n"] == 49.0
    for note in r.notes:  # the description in every task's note, exactly as written
        assert note["description"] == {
            "task_name": "Box lift, pallet #2",
            "analyst": "J. Smith, CPE",
            "comments": "two hands, from the floor",
            "company": "ACME Tools Ltd",
        }
        assert not any("English" in m for m in note["messages"])


def test_a_percentile_subject_in_a_metric_file_carries_newtons() -> None:
    """The issue's case: the loads were read as pounds and L5/S1 came out about twice."""
    r = threedsspp.parse(METRIC)
    task = r.tasks[1]
    down = {"magnitude_n": 49.0, "vertical_deg": -90.0, "horizontal_deg": 90.0}
    direct = {**task, "hand_loads": {"right": down, "left": down}}
    got = ssp_core.analyze(task).l5s1.compression_n[0]
    assert got == ssp_core.analyze(direct).l5s1.compression_n[0]
    in_pounds = {**direct, "hand_loads": {s: {**v, "magnitude_n": 49.0 * K.N_PER_LBF}
                                          for s, v in direct["hand_loads"].items()}}  # fmt: skip
    assert got < 0.8 * ssp_core.analyze(in_pounds).l5s1.compression_n[0]


def test_quoted_text_in_any_record_is_text() -> None:
    text = METRIC.replace("ANT 1 1 #", 'ANT 1 1 "second worker, # 7" #').replace("COM", "COM")
    text = text.replace("FRM 2 #", 'COM "a comment; with # and, commas" #\nFRM 2 #')
    r = threedsspp.parse(text)
    assert r.problems == [] and len(r.tasks) == 2
    assert r.notes[1]["text"] == ["ANT: second worker, # 7"]
    assert r.tasks[1]["subject"] == {"sex": "female", "percentile": 50.0}


def test_an_unreadable_units_code_is_never_guessed() -> None:
    r = threedsspp.parse(METRIC.replace("DES 1", "DES x"))
    # the frames whose measures are in the unknown units give no task; the problems name
    # the DES line
    assert r.tasks == []
    des = [p for p in r.problems if p["command"] == "DES"]
    assert des == [{"line": 2, "command": "DES", "message": des[0]["message"]}]
    assert "not read until a DES sets the units" in des[0]["message"]
    assert {p["command"] for p in r.problems} >= {"ANT", "HAN"}
    assert all("line 2" in p["message"] for p in r.problems if p["command"] in ("ANT", "HAN"))
    # angles need no units: a frame of a percentile subject and a posture is analysed
    only_angles = f'3DSSPPBATCHFILE #\nDES 9 "t" #\nANT 0 1 #\nFRM 1 #\n{JOA}\n'
    r = threedsspp.parse(only_angles)
    assert len(r.tasks) == 1 and [p["line"] for p in r.problems] == [2]
    # a file without any DES keeps the documented default, English, and says so
    english = METRIC.replace(METRIC.splitlines()[1] + "\n", "").replace("175 80", "69 176")
    r = threedsspp.parse(english)
    assert r.tasks[0]["subject"]["stature_m"] == pytest.approx(69 * 0.0254)
    assert any("English units" in m for m in r.notes[0]["messages"])


def test_an_unknown_command_in_a_frame_drops_the_frame() -> None:
    typo = METRIC.replace("HAN 49", "HAM 49")
    r = threedsspp.parse(typo)
    assert [n["frame"] for n in r.notes] == [1]  # frame 2 would have lost its load
    assert r.problems == [
        {"line": 11, "command": "HAM", "message": "unknown command 'HAM'; no task for frame 2"}
    ]


def test_a_bad_record_of_the_model_is_not_inherited_by_later_frames() -> None:
    text = METRIC.replace("ANT 0 3 175 80", "ANT 0 3 175") + "FRM 3 #\n"
    text = text.replace("FRM 2 #\nANT 1 1 #\n", "FRM 2 #\n")
    r = threedsspp.parse(text)
    # ANT could not be read: no frame is analysed with a guessed subject
    assert r.tasks == []
    assert any("ANT record on line 3" in p["message"] for p in r.problems)


def test_import_over_http_carries_the_description(client) -> None:  # type: ignore[no-untyped-def]
    r = client.post("/v1/imports/3dsspp", content=METRIC, headers={"content-type": "text/plain"})
    assert r.status_code == 200
    body = r.json()
    assert body["notes"][0]["description"]["company"] == "ACME Tools Ltd"
    assert body["tasks"][0]["subject"]["stature_m"] == pytest.approx(1.75)
    r = client.post(
        "/v1/imports/3dsspp",
        content=METRIC.replace("HAN 49", "HAM 49"),
        headers={"content-type": "text/plain"},
    )
    assert [p["line"] for p in r.json()["problems"]] == [11]


_PIECES = st.sampled_from(
    ['"', "#", " ", "\n", "DES", "ANT", "HAN", "HAM", "JOA", "FRM", "1", "0", "3", "-90",
     "175", '"a, b # c"', "x", "LOC", "SUP", "AUT"]
)  # fmt: skip


@settings(max_examples=150, deadline=None)
@given(body=st.lists(_PIECES, max_size=60).map("".join))
def test_any_text_after_the_magic_gives_valid_tasks_or_problems(body: str) -> None:
    """Quotes, hashes and keywords in any order: the reader answers tasks that each pass
    validation and problems with a line in the file, and raises nothing."""
    text = "3DSSPPBATCHFILE #\n" + body
    r = threedsspp.parse(text)
    lines = text.count("\n") + 1
    assert len(r.tasks) == len(r.notes)
    for task in r.tasks:
        ssp_core.Task.from_dict(task)
    for p in r.problems:
        assert 1 <= p["line"] <= lines and p["message"]


def test_des_task_name_names_the_tasks() -> None:
    # 3DSSPP writes DES <units> "task name" "analyst" "comments" "company": the units code
    # still counts, and the first quoted text names every later task (a "#" inside it
    # does not end the record)
    text = f'3DSSPPBATCHFILE # DES 1 "Pallet #3, bay 2" "A. Analyst" "" "Company" # ANT 0 1 # {JOA}'
    r = threedsspp.parse(text)
    assert not r.problems, r.problems
    assert r.tasks[0]["name"] == "Pallet #3, bay 2"
    assert "units" not in " ".join(r.notes[0].get("messages", []))
    long_name = "x" * 201
    r = threedsspp.parse(f'3DSSPPBATCHFILE # DES 1 "{long_name}" # ANT 0 1 # {JOA}')
    assert "name" not in r.tasks[0]
    assert [p["command"] for p in r.problems] == ["DES"]


def test_an_upload_that_begins_with_a_byte_order_mark_reads_as_without_it(client) -> None:  # type: ignore[no-untyped-def]
    headers = {"content-type": "text/plain; charset=utf-8"}
    want = client.post("/v1/imports/3dsspp", content=FILE, headers=headers)
    got = client.post(
        "/v1/imports/3dsspp", content=b"\xef\xbb\xbf" + FILE.encode(), headers=headers
    )
    assert got.status_code == want.status_code == 200, got.text
    assert got.json() == want.json()
