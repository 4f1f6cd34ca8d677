"""Localized fatigue (docs/model.md §19): the model's invariants, its hooks into the summary,
the maximum load and the CSV, and the problems for bad fatigue input over HTTP."""

from __future__ import annotations

import copy
import functools
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ssp_core
from ssp_core import fatigue
from ssp_core.analysis import WARM_UP_TASK
from ssp_core.strength import ENTRIES
from ssp_core.task import FatigueOptions, Task

from .worked_examples import FATIGUE, FATIGUE_MAX_LOAD

WE3 = FATIGUE["WE3_fatigue"]["task"]
PROPS = settings(max_examples=60, deadline=None)


def _with(task: dict[str, Any], **fatigue_options: Any) -> dict[str, Any]:
    t = copy.deepcopy(task)
    t.setdefault("options", {})["fatigue"] = fatigue_options
    return t


@functools.cache
def _strength(with_elbow_table: float | None = None) -> Any:
    """WE3's strength arrays (the fatigue stage's input), optionally with a caller table
    for elbow flexion of this mean (sd 10 N·m)."""
    t = copy.deepcopy(WE3)
    if with_elbow_table is not None:
        t["options"]["strength"] = {
            "tables": {"elbow_flexion": {"mean_nm": with_elbow_table, "sd_nm": 10.0}}
        }
    return ssp_core.analyze(t).strength


def _options(cycle_s: float, n: int, duration_s: float, workday_s: float) -> FatigueOptions:
    return FatigueOptions(
        cycle_time_s=cycle_s, exertions_per_cycle=n, exertion_duration_s=duration_s,
        workday_s=workday_s,
    )  # fmt: skip


# --- properties (§19.4–6) -------------------------------------------------------------------
cycles = st.floats(1.0, 3600.0)
workdays = st.floats(3600.0, 86400.0)


@PROPS
@given(
    cycle_s=cycles,
    share=st.floats(0.001, 1.0),
    more=st.floats(1.0, 4.0),
    n=st.integers(1, 50),
    extra=st.integers(0, 50),
    workday_s=workdays,
)
def test_more_or_longer_exertions_never_turn_an_exceeded_level_back(
    cycle_s: float, share: float, more: float, n: int, extra: int, workday_s: float
) -> None:
    # a fixed task (WE3's posture and load); the exertions of the first duty cycle, then
    # more of them and each longer, both still fitting in the cycle
    duration_s = share * cycle_s / (n + extra) / more
    base = _options(cycle_s, n, duration_s, workday_s)
    heavier = _options(cycle_s, n + extra, duration_s * more, workday_s)
    s = _strength()
    a, b = fatigue.assess(s, [base]), fatigue.assess(s, [heavier])
    assert not (a.exceeded & ~b.exceeded).any()
    assert b.verdict[0] >= a.verdict[0]


@PROPS
@given(mean_nm=st.floats(1.0, 300.0), delta_nm=st.floats(0.0, 300.0))
def test_a_larger_mean_never_raises_the_percent_of_maximum_nor_lowers_the_duty_cycle(
    mean_nm: float, delta_nm: float
) -> None:
    # the right elbow's flexion demand (WE3: the arm forward, 50 N in the hand) against a
    # caller table: a stronger population takes a smaller share, and may work more often
    opts = [_options(20.0, 2, 4.0, 28800.0)]
    k = ENTRIES.index("right_elbow")
    weak = fatigue.assess(_strength(mean_nm), opts)
    strong = fatigue.assess(_strength(mean_nm + delta_nm), opts)
    assert weak.population[0, k] and strong.population[0, k]
    assert (strong.percent_mvc[0, k] <= weak.percent_mvc[0, k]).all()
    assert (strong.max_duty_cycle_percent[0, k] >= weak.max_duty_cycle_percent[0, k]).all()


def test_the_curves_and_levels_of_section_19() -> None:
    s = _strength()
    f = fatigue.assess(s, [_options(20.0, 2, 4.0, 28800.0)])
    # S_p = mean + z_p sd, z_5 = -1.6448536270, z_25 = -0.6744897502, z_50 = 0
    z = np.array([-1.6448536270, -0.6744897502, 0.0])
    expect = np.maximum(s.mean_nm[0, :6, None] + z * s.sd_nm[0, :6, None], 0.0)
    np.testing.assert_allclose(f.strength_nm[0, :6], expect, rtol=1e-12)
    # the hip has no endurance curve of its own: the pooled one
    assert [fatigue.CURVES[c] for c in fatigue.ENTRY_CURVE[:3]] == ["general", "knee", "ankle"]
    assert fatigue.CURVES[fatigue.ENTRY_CURVE[ENTRIES.index("torso_sagittal")]] == "trunk"
    # entries without a population are not in the answer
    assert not f.population[0, 6:].any()


def test_no_strength_for_a_demand_is_an_infinite_fraction() -> None:
    # a caller table whose 5th percentile is below 0: percent_mvc null, no duty cycle
    t = _with(WE3, cycle_time_s=20, exertions_per_cycle=2, exertion_duration_s=4)
    t["options"]["strength"] = {"tables": {"elbow_flexion": {"mean_nm": 5.0, "sd_nm": 10.0}}}
    body = ssp_core.encode.analysis(ssp_core.analyze(t))
    level5 = body["fatigue"]["entries"]["right_elbow"]["levels"][0]
    assert level5["strength_nm"] == 0.0 and level5["percent_mvc"] is None
    assert level5["max_duty_cycle_percent"] == 0.0 and level5["max_duration_s"] == 0.0
    assert level5["exceeded"] is True
    assert body["fatigue"]["entries"]["right_elbow"]["endurance_source"] == "elbow"


# --- the hooks -------------------------------------------------------------------------------
def test_without_the_option_there_is_no_fatigue_answer() -> None:
    body = ssp_core.encode.analysis(ssp_core.analyze(WARM_UP_TASK))
    assert "fatigue" not in body and body["summary"]["fatigue"] is None
    assert "name" not in body


def test_the_name_is_echoed() -> None:
    body = ssp_core.encode.analysis(ssp_core.analyze({**WARM_UP_TASK, "name": "Pallet, bay 3"}))
    assert body["name"] == "Pallet, bay 3"


def test_a_sustainable_task_keeps_the_status_of_the_other_criteria() -> None:
    we1 = FATIGUE["WE1_fatigue"]["task"]
    plain = {k: v for k, v in we1.items() if k != "options"}
    with_f = ssp_core.encode.analysis(ssp_core.analyze(we1))["summary"]
    without = ssp_core.encode.analysis(ssp_core.analyze(plain))["summary"]
    assert with_f["fatigue"] == "sustainable" and without["fatigue"] is None
    assert with_f["status"] == without["status"] and with_f["limiting"] == without["limiting"]


def test_batch_mixes_tasks_with_and_without_the_option() -> None:
    tasks = [Task.from_dict(WE3), Task.from_dict(WARM_UP_TASK), Task.from_dict(WE3)]
    out = ssp_core.encode.analyses(ssp_core.analyze_batch(tasks))
    single = ssp_core.encode.analysis(ssp_core.analyze(WE3))
    assert out[0]["fatigue"] == single["fatigue"] == out[2]["fatigue"]  # type: ignore[index]
    assert "fatigue" not in out[1]  # type: ignore[operator]
    f = ssp_core.analyze_batch(tasks).fatigue
    # only the tasks that ask are computed; the other's numbers are NaN and its verdict -1
    assert f.given.tolist() == [True, False, True] and f.verdict[1] == -1
    assert np.isnan(f.percent_mvc[1]).all() and not f.exceeded[1].any()
    assert not np.isnan(f.percent_mvc[0][f.population[0]]).any()


def test_csv_columns() -> None:
    from ssp_core.interop import columns

    a = ssp_core.analyze_batch([Task.from_dict(WE3), Task.from_dict(WARM_UP_TASK)])
    t = columns.table(a)
    assert t["fatigue_verdict"].tolist() == ["exceeds_for_average", ""]
    # the limiting joint (right ankle) at the 25th percentile
    assert t["fatigue_max_duty_cycle_pct"][0] == pytest.approx(0.2435116094, rel=1e-5)
    assert math.isnan(t["fatigue_max_duty_cycle_pct"][1])


# --- over HTTP ---------------------------------------------------------------------------
def test_http_answer_conforms(client, conforms) -> None:
    r = client.post("/v1/analyses", json=WE3)
    assert r.status_code == 200, r.text
    body = r.json()
    conforms("Analysis", body)
    assert body["summary"]["limiting"] == "fatigue" and body["summary"]["status"] == "unacceptable"
    assert body["fatigue"]["limiting_joint"] == "right_ankle"


@pytest.mark.parametrize(
    ("options", "pointer"),
    [
        ({"cycle_time_s": 10, "exertions_per_cycle": 3, "exertion_duration_s": 4},
         "/options/fatigue/exertion_duration_s"),
        ({"cycle_time_s": 0, "exertions_per_cycle": 1, "exertion_duration_s": 4},
         "/options/fatigue/cycle_time_s"),
        ({"cycle_time_s": 10, "exertions_per_cycle": 1.5, "exertion_duration_s": 4},
         "/options/fatigue/exertions_per_cycle"),
        ({"cycle_time_s": 10, "exertions_per_cycle": 1, "exertion_duration_s": 4,
          "workday_s": 100}, "/options/fatigue/workday_s"),
        ({"cycle_time_s": 10, "exertions_per_cycle": 1}, "/options/fatigue/exertion_duration_s"),
        ({"cycle_time_s": 3601, "exertions_per_cycle": 1, "exertion_duration_s": 4,
          "workday_s": 3600}, "/options/fatigue/cycle_time_s"),
    ],
)  # fmt: skip
def test_bad_fatigue_input_is_a_422_naming_the_field(
    client, problem, options: dict[str, Any], pointer: str
) -> None:
    body = problem(client.post("/v1/analyses", json=_with(WARM_UP_TASK, **options)), 422)
    assert [e["pointer"] for e in body["errors"]] == [pointer]


def test_an_integral_number_of_exertions_is_an_integer(client) -> None:
    # JSON Schema's integer: 2.0 is 2 (a fraction or a boolean is not)
    t = _with(WARM_UP_TASK, cycle_time_s=20, exertions_per_cycle=2.0, exertion_duration_s=4)
    r = client.post("/v1/analyses", json=t)
    assert r.status_code == 200 and r.json()["fatigue"]["duty_cycle_percent"] == 40.0
    t["options"]["fatigue"]["exertions_per_cycle"] = True
    assert client.post("/v1/analyses", json=t).status_code == 422


def test_exertions_that_just_fit_are_accepted(client) -> None:
    # 3 x (10/3) s is 10 s up to round-off: the 1e-9 tolerance of §19.1
    t = _with(WARM_UP_TASK, cycle_time_s=10, exertions_per_cycle=3, exertion_duration_s=10 / 3)
    r = client.post("/v1/analyses", json=t)
    assert r.status_code == 200 and r.json()["fatigue"]["duty_cycle_percent"] == pytest.approx(100)


def test_a_cycle_as_long_as_the_working_day_is_accepted(client) -> None:
    t = _with(WARM_UP_TASK, cycle_time_s=3600, exertions_per_cycle=1, exertion_duration_s=60)
    t["options"]["fatigue"]["workday_s"] = 3600
    r = client.post("/v1/analyses", json=t)
    assert r.status_code == 200 and r.json()["fatigue"]["duty_cycle_percent"] == pytest.approx(
        100 * 60 / 3600
    )


def test_batch_item_with_bad_fatigue(client) -> None:
    bad = _with(WARM_UP_TASK, cycle_time_s=10, exertions_per_cycle=3, exertion_duration_s=4)
    r = client.post("/v1/analyses:batch", json={"items": [WE3, bad]})
    assert r.status_code == 200
    items = r.json()["items"]
    assert items[0]["result"]["fatigue"]["verdict"] == "exceeds_for_average"
    pointers = [e["pointer"] for e in items[1]["error"]["errors"]]
    assert pointers == ["/items/1/options/fatigue/exertion_duration_s"]


def test_a_motion_takes_no_fatigue(client, problem) -> None:
    frame = {"posture": WARM_UP_TASK["posture"]}
    motion = {
        "subject": {"sex": "male", "percentile": 50},
        "options": {"fatigue": {"cycle_time_s": 10, "exertions_per_cycle": 1,
                                "exertion_duration_s": 2}},
        "rate_hz": 10,
        "frames": [frame] * 10,
    }  # fmt: skip
    body = problem(client.post("/v1/motions", json=motion), 422)
    assert [e["pointer"] for e in body["errors"]] == ["/options/fatigue"]


def test_the_fatigue_criterion_needs_the_option(client, problem) -> None:
    r = client.post("/v1/analyses:max-load", json={"task": WARM_UP_TASK, "criteria": ["fatigue"]})
    body = problem(r, 422)
    assert [e["pointer"] for e in body["errors"]] == ["/criteria"]
    with pytest.raises(ssp_core.InvalidInput) as info:
        ssp_core.max_load(WARM_UP_TASK, ["fatigue"])
    assert info.value.pointer == "/criteria"


def test_max_load_over_http_binds_on_fatigue(client, conforms) -> None:
    example = FATIGUE_MAX_LOAD["WE4_fatigue"]
    r = client.post("/v1/analyses:max-load", json={"task": example["task"]})
    assert r.status_code == 200, r.text
    body = r.json()
    conforms("MaxLoadResponse", body)
    assert body["binding"] == "fatigue"
    assert abs(body["max_total_n"] - example["values"]["max_total_n"]) <= 0.1
    assert body["analysis"]["fatigue"]["verdict"] == "sustainable"
