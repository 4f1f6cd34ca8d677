"""Motion files and bodies where data enters (ssp_core.interop.frames, ``ssp motion``, a
text/csv body of POST /v1/motions): every value read exactly or refused once, in one
line naming the line, column or option, never a traceback nor a value changed."""

from __future__ import annotations

import copy
import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ssp_core
from app import cli, examples
from app.routes.motions import CSV_EXAMPLE
from ssp_core.errors import FormatError
from ssp_core.interop import frames
from ssp_core.landmarks import LANDMARKS

CSV = {"content-type": "text/csv"}
LM = examples.LANDMARK_MOTION  # 43 frames at 30 Hz, Y up, mm
LM_QUERY = "rate_hz=30&up=%2By&units=mm&sex=female"


def _lm_csv(scale: float = 1.0, cells: dict[tuple[int, str], str] | None = None) -> str:
    """LANDMARK_MOTION as landmark columns (mm times ``scale``); ``cells`` replaces
    the cell of (frame, column)."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow([*frames.LANDMARK_COLUMNS, *frames.HELD_MASS_COLUMNS])
    for k, f in enumerate(LM["frames"]):
        row = [repr(c * scale) for n in LANDMARKS for c in f["landmarks"][n]]
        row += [repr(f["held_mass_kg"]["right"]), repr(f["held_mass_kg"]["left"])]
        for (fk, col), v in (cells or {}).items():
            if fk == k:
                row[[*frames.LANDMARK_COLUMNS, *frames.HELD_MASS_COLUMNS].index(col)] = v
        w.writerow(row)
    return out.getvalue()


def _err(capsys: Any, code: int, want: int = 1) -> str:
    err = capsys.readouterr().err
    assert code == want, err
    assert "Traceback" not in err and "Warning" not in err, err
    assert err.startswith("ssp: ") and err.count("\n") == 1, err
    return err


def _write(tmp_path: Path, name: str, text: str | bytes) -> str:
    p = tmp_path / name
    p.write_bytes(text.encode() if isinstance(text, str) else text)
    return str(p)


# --- 2. gaps: only the empty coordinate is null; NaN is a gap -----------------------------


def test_one_empty_coordinate_nulls_that_coordinate_only(client) -> None:  # type: ignore[no-untyped-def]
    text = _lm_csv(cells={(20, "right_hand_y"): "", (21, "left_knee_x"): "NaN"})
    got, form = frames.csv_frames(text, "mm")
    assert form == "landmarks"
    x, _, z = LM["frames"][20]["landmarks"]["right_hand"]
    assert got[20]["landmarks"]["right_hand"] == [x, None, z]
    assert got[21]["landmarks"]["left_knee"][0] is None
    assert got[21]["landmarks"]["left_knee"][1:] == LM["frames"][21]["landmarks"]["left_knee"][1:]
    # all three empty (or nan, any case): the point is null
    text = _lm_csv(
        cells={(5, f"right_elbow_{a}"): c for a, c in zip("xyz", ("", "nan", "NAN"), strict=True)}
    )
    assert frames.csv_frames(text, "mm")[0][5]["landmarks"]["right_elbow"] is None
    # over HTTP: the gaps are filled and reported, the given coordinates as they were
    r = client.post(f"/v1/motions?{LM_QUERY}", content=_lm_csv(cells={(20, "right_hand_y"): ""}),
                    headers=CSV)  # fmt: skip
    assert r.status_code == 200, r.text
    assert [(g["landmark"], g["first_frame"]) for g in r.json()["gaps_filled"]] == [
        ("right_hand", 20)
    ]
    # "NA" is not a gap: refused, naming line and column (frame 3 is line 5)
    with pytest.raises(FormatError, match=r"^line 5, column right_hand_x: 'NA' is not a number"):
        frames.csv_frames(_lm_csv(cells={(3, "right_hand_x"): "NA"}), "mm")
    # the batch files' one rule of a number: no full-width digits, no 1_000 (float takes both)
    for odd in ("１２", "1_000"):
        with pytest.raises(FormatError, match=f"^line 5, column right_hand_x: '{odd}' is not a"):
            frames.csv_frames(_lm_csv(cells={(3, "right_hand_x"): odd}), "mm")


# --- 5, 9, 10: cells and rows ---------------------------------------------------------------


def _line(k: int, edit: Any) -> Any:
    """An edit of line ``k`` (1-based) of a text: ``edit(line)`` -> its new line(s)."""

    def apply(text: str) -> str:
        lines = text.split("\n")
        lines[k - 1] = edit(lines[k - 1])
        return "\n".join(lines)

    return apply


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        # an empty held mass is not "nothing held"
        (_line(7, lambda s: s[:-1]), "line 7, column held_mass_kg.left: empty; give 0 for nothing"),
        (_line(2, lambda s: s[s.index(",") :]), "line 2, column trunk_flexion_deg: empty"),
        (_line(3, lambda s: s + ",7"), "line 3: 18 cells, more than the header's 17 columns"),
        (_line(4, lambda s: s.rsplit(",", 2)[0]), "line 4: 15 cells, fewer than the header's 17"),
        (_line(5, lambda s: "," * 16 + "\n" + s), "line 5: every cell is empty"),
        (
            _line(1, lambda s: s.replace("trunk_axial_rotation_deg", "trunk_flexion_deg")),
            "the header names a column twice: trunk_flexion_deg in columns 1, 3",
        ),
        # blank lines count: the line number is the file's own
        (
            lambda t: _line(4, lambda s: "abc" + s[s.index(",") :])(t).replace("\n", "\n\n\n", 1),
            "line 6, column trunk_flexion_deg: 'abc' is not a number",
        ),
        (
            _line(3, lambda s: "nan" + s[s.index(",") :]),
            "line 3, column trunk_flexion_deg: 'nan' is",
        ),
        (_line(2, lambda s: "1e400" + s[s.index(",") :]), "'1e400' is too large to be a number"),
    ],
)
def test_a_bad_cell_or_row_is_named_by_its_line(edit: Any, message: str) -> None:
    with pytest.raises(FormatError) as exc:
        frames.csv_frames(edit(CSV_EXAMPLE))
    assert message in str(exc.value)


def test_zero_held_is_written_out_and_reads_as_zero() -> None:
    got, _ = frames.csv_frames(CSV_EXAMPLE.replace(",5,5\n", ",0,5\n"))
    assert got[0]["held_mass_kg"] == {"right": 0.0, "left": 5.0}


# --- 7, 8: the header ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda t: t.replace(",", ";"), "line 1 is separated by semicolons; ssp reads comma-"),
        (lambda t: t.replace(",", "\t"), "line 1 is separated by tabs"),
        (
            lambda t: t.replace("trunk_flexion_deg", "trunk_flexion_dg"),
            "lacks trunk_flexion_deg; unknown trunk_flexion_dg (did you mean trunk_flexion_deg?)",
        ),
        (
            lambda t: t.replace("held_mass_kg.right", "time_s"),
            "column time_s is not a known column; accepted: a column per posture angle",
        ),
        # the docs' plain held_mass_kg is no column: the two hands are
        (
            lambda t: t.replace("held_mass_kg.right,held_mass_kg.left", "held_mass_kg,x"),
            "columns held_mass_kg (did you mean held_mass_kg.left?), x are not known columns",
        ),
        (lambda t: t.upper(), "column names are lower case (right_hand_x, not RIGHT_HAND_X)"),
        (lambda t: "# exported by Vicon Nexus\n" + t, "the first line must be the header"),
        (lambda t: "", "the CSV is empty"),
        (lambda t: t.split("\n", 1)[0] + "\n", "the CSV has a header and no frames"),
    ],
)
def test_a_bad_header_says_what_is_missing_and_what_is_unknown(edit: Any, message: str) -> None:
    with pytest.raises(FormatError) as exc:
        frames.csv_frames(edit(CSV_EXAMPLE))
    assert message in str(exc.value)
    assert "left_ankle_x" not in str(exc.value)  # not the landmark columns of another form


def test_spaces_around_header_names_are_dropped() -> None:
    spaced = CSV_EXAMPLE.replace(",", " , ", 16)
    assert frames.csv_frames(spaced) == frames.csv_frames(CSV_EXAMPLE)


def test_an_unknown_column_is_one_error_not_one_per_frame(client, problem) -> None:  # type: ignore[no-untyped-def]
    text = CSV_EXAMPLE.replace("held_mass_kg.left\n", "held_mass_kg.left,time_s\n")
    text = text.replace(",5,5\n", ",5,5,0.1\n")
    body = problem(client.post("/v1/motions?rate_hz=30", content=text, headers=CSV), 422)
    assert len(body["errors"]) == 1 and "/frames/" not in json.dumps(body)
    assert body["detail"].startswith("column time_s is not a known column")


# --- 11: the coordinate limit in the file's units -----------------------------------------------


def test_a_far_coordinate_is_refused_in_the_files_units(client, problem) -> None:  # type: ignore[no-untyped-def]
    text = _lm_csv(0.001, {(2, "left_hip_z"): "1000000"})  # metres: 1000 km
    with pytest.raises(FormatError) as exc:
        frames.csv_frames(text, "m")
    assert "line 4, column left_hip_z: 1000000 m is more than 100 m from the lab origin" in str(
        exc.value
    )
    assert "100000" not in str(exc.value).replace("1000000", "")
    with pytest.raises(FormatError, match=r"more than 100000 mm"):
        frames.csv_frames(_lm_csv(cells={(2, "left_hip_z"): "1e6"}), "mm")
    body = problem(client.post("/v1/motions?rate_hz=30&up=%2By", content=text, headers=CSV), 422)
    assert "100 m" in body["detail"] and "-100000" not in body["detail"]


# --- 3, 6, 13: the query of a text/csv body -----------------------------------------------------


def test_a_csv_motion_sets_its_smoothing_in_the_query(client, problem) -> None:  # type: ignore[no-untyped-def]
    low = "/v1/motions?rate_hz=10"
    body = problem(client.post(low, content=CSV_EXAMPLE, headers=CSV), 422)
    assert [(e["pointer"], e["parameter"]) for e in body["errors"]] == [(None, "cutoff_hz")]
    assert "smoothing=none" in body["detail"] and "/smoothing" not in json.dumps(body)
    r = client.post(f"{low}&cutoff_hz=3", content=CSV_EXAMPLE, headers=CSV)
    assert r.status_code == 200, r.text
    assert r.json()["smoothing"] == {"method": "butterworth", "cutoff_hz": 3.0}
    r = client.post(f"{low}&smoothing=none", content=CSV_EXAMPLE, headers=CSV)
    assert r.status_code == 200, r.text
    assert r.json()["smoothing"]["method"] == "none"
    # the same as the JSON motion of its rows with that smoothing
    rows = frames.csv_request(CSV_EXAMPLE, 10.0, {"sex": "male", "percentile": 50.0})
    assert (
        r.json()
        == client.post("/v1/motions", json={**rows, "smoothing": {"method": "none"}}).json()
    )
    bad = [("cutoff_hz=5", "cutoff_hz"), ("cutoff_hz=1&smoothing=none", "cutoff_hz"),
           ("cutoff_hz=0", "cutoff_hz"), ("smoothing=gauss", "smoothing")]  # fmt: skip
    for query, name in bad:
        body = problem(client.post(f"{low}&{query}", content=CSV_EXAMPLE, headers=CSV), 422)
        assert [e["parameter"] for e in body["errors"]] == [name], query


def test_a_json_body_refuses_the_csv_query_parameters(client, problem) -> None:  # type: ignore[no-untyped-def]
    m = copy.deepcopy(LM)
    for path in ("/v1/motions", "/v1/figures/motion"):
        for query in ("rate_hz=50", "sex=female", "percentile=5", "up=%2Bz", "units=m",
                      "cutoff_hz=3", "smoothing=none"):  # fmt: skip
            body = problem(client.post(f"{path}?{query}", json=m), 422)
            (e,) = body["errors"]
            assert e["parameter"] == query.split("=")[0]
            assert "is for a text/csv body" in e["message"]
        assert client.post(path, json=m).status_code == 200


def test_an_unencoded_plus_in_up_is_named_with_its_fix(client, problem) -> None:  # type: ignore[no-untyped-def]
    url = "/v1/motions?rate_hz=30&units=mm&up=+y"  # a space arrives: ' y'
    (e,) = problem(client.post(url, content=_lm_csv(), headers=CSV), 422)["errors"]
    assert e["parameter"] == "up"
    assert e["message"].startswith("' y' is not one of") and "%2B" in e["message"]
    assert e["accepted"] == "one of '+z' or '+y'"


def test_up_and_units_are_refused_for_a_posture_csv(client, problem) -> None:  # type: ignore[no-untyped-def]
    body = problem(
        client.post("/v1/motions?rate_hz=30&units=mm", content=CSV_EXAMPLE, headers=CSV), 422
    )
    assert "units mm applies to landmark columns" in body["detail"]


# --- 12, 14: media type and encoding ------------------------------------------------------------


def test_the_415_names_csv_and_bad_utf8_is_a_400(client, problem) -> None:  # type: ignore[no-untyped-def]
    body = problem(
        client.post("/v1/motions", content=CSV_EXAMPLE, headers={"content-type": "text/plain"}), 415
    )
    assert "text/csv" in body["detail"] and "text/csv" in body["errors"][0]["accepted"]
    bad = CSV_EXAMPLE.encode().replace(b"90,0,0", b"90,\xff,0", 1)
    problem(
        client.post("/v1/motions?rate_hz=30", content=bad, headers=CSV), 400, "invalid-encoding"
    )


# --- the command line: 1, 3, 4, 6, 8, 15 --------------------------------------------------------


def test_cli_file_kinds(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    for name in ("m", "m.tsv"):
        path = _write(tmp_path, name, CSV_EXAMPLE)
        err = _err(capsys, cli.main(["motion", path]), want=cli.EXIT_USAGE)
        assert err.count(path) == 1 and ".json, .csv or .c3d" in err and "CSV motion" not in err
    err = _err(capsys, cli.main(["motion", str(tmp_path), "--rate-hz", "30"]))
    assert "is a directory" in err
    path = _write(tmp_path, "m.csv", CSV_EXAMPLE)
    assert "--rate-hz" in _err(capsys, cli.main(["motion", path]))
    bad = _write(tmp_path, "u.csv", CSV_EXAMPLE.encode("utf-16"))
    assert "not UTF-8" in _err(capsys, cli.main(["motion", bad, "--rate-hz", "30"]))


def test_cli_smoothing_and_units_for_a_csv(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    path = _write(tmp_path, "m.csv", CSV_EXAMPLE)
    err = _err(capsys, cli.main(["motion", path, "--rate-hz", "10"]))
    assert "default smoothing cut-off" in err and "--cutoff-hz" in err and "--no-smoothing" in err
    err = _err(capsys, cli.main(["motion", path, "--rate-hz", "10", "--cutoff-hz", "5"]))
    assert err.startswith(f"ssp: {path}: --cutoff-hz: 5 Hz is not below half the rate")
    for flags, want in ((["--cutoff-hz", "3"], {"method": "butterworth", "cutoff_hz": 3.0}),
                        (["--no-smoothing"], {"method": "none"})):  # fmt: skip
        assert cli.main(["motion", path, "--rate-hz", "10", "--print-request", *flags]) == 0
        assert json.loads(capsys.readouterr().out)["smoothing"] == want
        assert cli.main(["motion", path, "--rate-hz", "10", *flags]) == 0
        assert json.loads(capsys.readouterr().out)["smoothing"] == want
    # --units mm: the millimetre file is the metre file
    mm, m = _write(tmp_path, "mm.csv", _lm_csv()), _write(tmp_path, "m.csv", _lm_csv(0.001))
    outs = []
    for f, units in ((mm, "mm"), (m, "m")):
        argv = ["motion", f, "--rate-hz", "30", "--up", "+y", "--units", units]
        assert cli.main(argv) == 0, capsys.readouterr().err
        outs.append(json.loads(capsys.readouterr().out))
    peaks = [{k: v["value"] for k, v in o["static"]["peaks"].items()} for o in outs]
    assert peaks[0] == pytest.approx(peaks[1], rel=1e-9)
    assert cli.main(["motion", mm, "--rate-hz", "30", "--units", "mm", "--print-request"]) == 0
    assert json.loads(capsys.readouterr().out)["landmark_frame"] == {"up": "+z", "units": "mm"}
    err = _err(capsys, cli.main(["motion", mm, "--rate-hz", "30", "--up", "+y"]))
    assert "100 m" in err  # metres by default: the mm values are too far out, said in m


def test_cli_options_a_json_motion_gives_itself_are_refused(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    motion = _write(tmp_path, "m.json", json.dumps(LM))
    subject = _write(tmp_path, "s.json", json.dumps({"sex": "male", "percentile": 50}))
    for flags in (["--subject", subject], ["--up", "+z"], ["--units", "mm"],
                  ["--markers", subject], ["--cutoff-hz", "3"], ["--no-smoothing"]):  # fmt: skip
        err = _err(capsys, cli.main(["motion", motion, *flags]))
        assert f"{flags[0]} does not apply to a JSON file" in err
    err = _err(capsys, cli.main(["motion", motion, "--rate-hz", "60"]))
    assert "gives its own rate_hz (30.0); --rate-hz would replace it" in err
    # a motion without its rate takes it from the command line
    norate = _write(tmp_path, "n.json", json.dumps({k: v for k, v in LM.items() if k != "rate_hz"}))
    assert cli.main(["motion", norate, "--rate-hz", "30", "--print-request"]) == 0
    assert json.loads(capsys.readouterr().out) == LM
    with_gap = _write(tmp_path, "g.json", json.dumps({**LM, "max_gap_s": 0.2}))
    assert "--max-gap-s would replace it" in _err(
        capsys, cli.main(["motion", with_gap, "--max-gap-s", "0"])
    )
    path = _write(tmp_path, "c.csv", CSV_EXAMPLE)
    assert "--markers does not apply to a CSV" in _err(
        capsys, cli.main(["motion", path, "--rate-hz", "30", "--markers", subject])
    )


@pytest.mark.parametrize(
    ("body", "flags", "message"),
    [
        ([1, 2], ["--rate-hz", "50"], "a JSON motion is an object"),
        ("frames", ["--held-mass-kg", "5"], "a JSON motion is an object"),
        ({"frames": 5}, ["--held-mass-kg", "5"], "/frames: must be an array"),
    ],
)
def test_cli_a_json_motion_of_the_wrong_shape_is_one_line(
    tmp_path: Path, capsys, body, flags, message
) -> None:  # type: ignore[no-untyped-def]
    path = _write(tmp_path, "m.json", json.dumps(body))
    assert message in _err(capsys, cli.main(["motion", path, *flags]))


def test_cli_subject_and_option_values_are_checked_once(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    path = _write(
        tmp_path,
        "m.csv",
        CSV_EXAMPLE.replace(",5,5\n", "\n").replace(",held_mass_kg.right,held_mass_kg.left", ""),
    )
    subject = _write(tmp_path, "s.json", "[1]")
    err = _err(capsys, cli.main(["motion", path, "--rate-hz", "30", "--subject", subject]))
    assert (
        err
        == f"ssp: {subject}: the subject is a JSON object "
        + '({"sex": "female", "percentile": 50}), not list\n'
    )
    err = _err(capsys, cli.main(["motion", path, "--rate-hz", "30", "--held-mass-kg=-5"]))
    assert (
        err.startswith(f"ssp: {path}: --held-mass-kg -5: -5 is out of range") and "frame" not in err
    )
    err = _err(
        capsys, cli.main(["motion", path, "--rate-hz", "30", "--hand-load-n", "left=20,-100,0"])
    )
    assert "--hand-load-n left=20,-100,0: vertical_deg -100 is out of range" in err


def _c3d(tmp_path: Path, rate: float = 30.0) -> tuple[str, dict[str, str]]:
    ezc3d = pytest.importorskip("ezc3d")
    xyz = np.array([[f["landmarks"][n] for n in LANDMARKS] for f in LM["frames"]])  # mm
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c["parameters"]["POINT"]["LABELS"]["value"] = [n.upper() for n in LANDMARKS]
    points = np.ones((4, len(LANDMARKS), len(LM["frames"])))
    points[:3] = xyz.transpose(2, 1, 0)
    c["data"]["points"] = points
    c.add_parameter("POINT", "UNITS", ["mm"])
    path = tmp_path / "m.c3d"
    c.write(str(path))
    return str(path), {n: n.upper() for n in LANDMARKS}


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda m: {**m, "right_hand": 5}, "right_hand: 5 is not a marker label"),
        (lambda m: {**m, "right_hand": None}, "right_hand: null is not a marker label"),
        (lambda m: {**m, "right_hand": []}, "right_hand: [] is not a marker label"),
        (lambda m: {**m, "right_hand": ["RIGHT_HAND", 3]}, 'right_hand: ["RIGHT_HAND",3] is not'),
        (
            lambda m: {**m, "right_hnd": "X"},
            "right_hnd (did you mean right_hand?) is not a joint centre",
        ),
        (lambda m: [m], "the marker map is a JSON object"),
    ],
)
def test_cli_a_bad_marker_map_is_one_line_naming_the_map(
    tmp_path: Path, capsys, edit, message
) -> None:  # type: ignore[no-untyped-def]
    path, markers = _c3d(tmp_path)
    mfile = _write(tmp_path, "map.json", json.dumps(edit(markers)))
    err = _err(capsys, cli.main(["motion", path, "--markers", mfile]))
    assert err.startswith(f"ssp: {mfile}: ") and message in err


def test_cli_a_c3d_gives_its_own_rate_and_units(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    path, markers = _c3d(tmp_path)
    mfile = _write(tmp_path, "map.json", json.dumps(markers))
    base = ["motion", path, "--markers", mfile, "--up", "+y", "--print-request"]
    err = _err(capsys, cli.main([*base, "--rate-hz", "60"]))
    assert "--rate-hz 60 is not the C3D file's own point rate, 30 Hz" in err
    err = _err(capsys, cli.main([*base, "--units", "m"]))
    assert "--units m is not the C3D file's own point units, mm" in err
    assert cli.main([*base, "--rate-hz", "30", "--units", "mm", "--no-smoothing"]) == 0
    req = json.loads(capsys.readouterr().out)
    assert req["rate_hz"] == 30.0 and req["smoothing"] == {"method": "none"}
    # a list of markers is their mean; the analysis runs
    assert cli.main(["motion", path, "--markers", mfile, "--up", "+y"]) == 0
    assert json.loads(capsys.readouterr().out)["frames"] == len(LM["frames"])
    assert ssp_core  # the core analysed it (imported for the type of the answer)
